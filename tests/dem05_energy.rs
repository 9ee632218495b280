//! Oracle 5: energy.
//!
//! (a) An undamped box of 125 frictional balls with random velocities inside six walls:
//! kinetic + strain energy plus slip dissipation stays equal to the initial energy.
//! The leapfrog with the ledger's trapezoidal work conserves energy exactly while
//! springs act; what is lost happens in the steps where contacts start and end, and
//! scales as (ω dt)². With the automatic step at safety 0.1 (ω dt ≈ 0.11) the measured
//! drift over 10⁴ steps is 1.9e-4 of the initial energy; the tolerance is 5e-4, and a
//! second run at half the (fixed) step must cut the error at the same physical time by
//! at least 3 (the expected factor is 4).
//!
//! (b) A damped packing under gravity compressed by a moving wall: boundary work =
//! ΔE + slip + damping dissipation within 1e-3 of the boundary work.

mod common;
use backfill_creep::World;
use backfill_creep::world::TimeStep;

fn max_drift(w: &mut World, steps: u64) -> f64 {
    w.prepare().unwrap();
    let e0 = w.energy().total;
    let mut worst = 0.0f64;
    for _ in 0..steps {
        w.cycle().unwrap();
        if w.step % 50 == 0 {
            worst = worst.max(w.energy().balance_error.abs() / e0);
        }
    }
    worst
}

#[test]
fn undamped_box_conserves_energy() {
    let mut s = common::example("box.toml");
    let drift = max_drift(&mut s.world, 10_000);
    let e = s.world.energy();
    eprintln!(
        "box: max |balance error| / E0 = {drift:.3e}, slip dissipation {:.3e} J of E0 {:.3e} J",
        e.slip_dissipation, s.world.ledger.initial_total
    );
    assert!(
        e.slip_dissipation > 0.01 * s.world.ledger.initial_total,
        "friction acted"
    );
    assert!(drift < 5e-4, "energy drift {drift}");
}

#[test]
fn box_energy_error_shrinks_as_dt_squared() {
    let dt = 6e-7;
    let run = |dt: f64, steps: u64| {
        let mut s = common::example("box.toml");
        s.world.settings.timestep = TimeStep::Fixed(dt);
        s.world.prepare().unwrap();
        s.world.run(steps).unwrap();
        s.world.energy().balance_error.abs() / s.world.ledger.initial_total
    };
    let coarse = run(dt, 4000);
    let fine = run(dt / 2.0, 8000);
    eprintln!("box at t = 2.4 ms: error {coarse:.3e} (dt), {fine:.3e} (dt/2)");
    assert!(coarse / fine > 3.0, "ratio {}", coarse / fine);
}

#[test]
fn damped_compression_balances_its_ledger() {
    let mut s = common::example("compress.toml");
    let w = &mut s.world;
    w.prepare().unwrap();
    w.run(20_000).unwrap();
    let e = w.energy();
    let rel = e.balance_error.abs() / e.work_walls.abs();
    eprintln!(
        "compression: wall work {:.4e} J, damping {:.4e} J, slip {:.4e} J, strain {:.4e} J, \
         balance error / W = {rel:.3e}",
        e.work_walls, e.damping_dissipation, e.slip_dissipation, e.strain_contact
    );
    assert!(e.work_walls > 0.0 && e.damping_dissipation > 0.0 && e.slip_dissipation > 0.0);
    assert!(rel < 1e-3, "balance error {rel}");
}
