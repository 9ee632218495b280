//! Wall servo: a top wall servo-controlled to a target compressive force on a column of
//! three balls standing on a fixed bottom wall (damped, no gravity). At equilibrium the
//! servo wall carries the target force, the bottom wall the same force (statics of the
//! column), and each contact's overlap is F/k_n (direct stiffnesses, so k_n is the
//! series value). Tolerance 1e-6 relative: the servo's residual error decays
//! geometrically; 20 000 steps leave it far below that.

mod measured;
use backfill_creep::io::input::scenario;

const TEXT: &str = include_str!("../examples/servo_column.toml");

#[test]
fn servo_wall_holds_the_target_force() {
    let mut s = scenario::parse(TEXT, "servo.toml").unwrap();
    let w = &mut s.world;
    w.run(20_000).unwrap();
    let (top, bottom) = (w.wall_compression(1), w.wall_compression(0));
    let kn = 1.0e6; // two 2e6 N/m springs in series
    let overlap = 0.01 - (w.balls.pos[1] - w.balls.pos[0]).length();
    let (e_top, e_bot, e_ov) = (
        (top - 50.0).abs() / 50.0,
        (bottom - 50.0).abs() / 50.0,
        (overlap - 50.0 / kn).abs() / (50.0 / kn),
    );
    eprintln!("servo: top {e_top:.3e}, bottom {e_bot:.3e}, overlap {e_ov:.3e}");
    measured::record("servo01_target_force.top", e_top);
    measured::record("servo01_target_force.bottom", e_bot);
    measured::record("servo01_target_force.overlap", e_ov);
    assert!(e_top < 1e-6 && e_bot < 1e-6 && e_ov < 1e-6);
}
