//! Oracle 3: a ball pressed onto a wall by an applied force F = 10 N and dragged along
//! it at a fixed velocity v (x translation and all rotations fixed, so the contact
//! point moves exactly as the ball centre).
//!
//! Closed form: the contact stiffnesses are the series values k_n = k_s·2 = 1e6 N/m,
//! k_s = 5e5 N/m (two direct springs of 2e6 and 1e6 N/m). The ball starts at its
//! equilibrium overlap F/k_n, so F_n = F throughout. The shear force is
//! `|F_s| = k_s x` for `x < μ F_n / k_s`, then exactly `μ F_n`; the slip dissipation is
//! `μ F_n (x − μ F_n/k_s)`. The displacement increments are exact in floating point
//! up to the sum of the steps, so the tolerance is 1e-9 relative (a thousand times the
//! round-off of summing 4000 increments).

mod common;
mod measured;
use approx::assert_relative_eq;
use backfill_creep::World;

fn setup() -> World {
    let mut s = common::example_with(
        "drag.toml",
        "position_m = [0.0, 0.0, 0.005]",
        "position_m = [0.0, 0.0, 0.00499]",
    );
    s.world.prepare().unwrap();
    s.world
}

#[test]
fn shear_grows_elastically_then_slips_at_mu_fn() {
    let mut w = setup();
    let (ks, mu, fn_) = (5.0e5, 0.4, 10.0);
    let x_slip = mu * fn_ / ks;
    let mut saw_elastic = 0;
    let mut saw_slip = 0;
    for _ in 0..4000 {
        w.cycle().unwrap();
        let c = &w.wall_contacts;
        assert!(c.rec[0].active);
        assert_relative_eq!(c.rec[0].fn_, fn_, max_relative = 1e-9);
        let x = w.balls.disp[0].x;
        let fs = c.rec[0].fs.length();
        assert!(c.rec[0].fs.x <= 0.0, "shear force must oppose the drag");
        if x < x_slip * (1.0 - 1e-6) {
            assert_relative_eq!(fs, ks * x, max_relative = 1e-9); // elastic
            assert!(!c.rec[0].slipping);
            saw_elastic += 1;
        } else if x > x_slip * (1.0 + 1e-6) {
            assert_relative_eq!(fs, mu * fn_, max_relative = 1e-12); // slip
            assert!(c.rec[0].slipping);
            saw_slip += 1;
        }
    }
    assert!(saw_elastic > 100 && saw_slip > 100);
}

#[test]
fn slip_dissipation_is_mu_fn_times_slip_distance() {
    let mut w = setup();
    w.run(4000).unwrap();
    let (ks, mu, fn_) = (5.0e5, 0.4, 10.0);
    let slip = w.balls.disp[0].x - mu * fn_ / ks;
    let expect = mu * fn_ * slip;
    let e = w.energy();
    let err = (e.slip_dissipation - expect).abs() / expect;
    eprintln!(
        "slip dissipation error {err:.3e}; ledger balance {:.3e}",
        e.balance_error_relative
    );
    measured::record("dem03_sliding.slip_err", err);
    measured::record("dem03_sliding.balance", e.balance_error_relative.abs());
    assert!(err < 1e-9, "{} vs {expect}", e.slip_dissipation);
    // The agent that drags the ball supplies exactly what is stored and dissipated.
    assert!(e.balance_error_relative.abs() < 1e-9);
}
