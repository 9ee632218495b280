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
mod measured;
use backfill_creep::World;
use backfill_creep::dem::world::TimeStep;

/// Kinetic and strain energy computed here from the state, not from the ledger: for
/// every ball `½ m v₋·v₊ + ½ I ω₋·ω₊`, the leapfrog's kinetic energy at the current time
/// (v₋ the stored half-step velocity, `v₊ = v₋ + Δt F/m` the next one; no damping, no
/// gravity, no loads, as in the box), and for every active contact `½F_n²/k_n +
/// ½|F_s|²/k_s` (linear springs, PFC manual: strain energy of the linear model).
fn state_energy(w: &World) -> (f64, f64) {
    let b = &w.balls;
    let mut kinetic = 0.0;
    for i in 0..b.len() {
        let m = b.mass[i] * b.mass_scale[i];
        let i_m = b.inertia[i] * b.mass_scale[i];
        let v_next = b.vel[i] + w.dt * b.force[i] / m;
        let w_next = b.spin[i] + w.dt * b.moment[i] / i_m;
        kinetic += 0.5 * m * b.vel[i].dot(v_next) + 0.5 * i_m * b.spin[i].dot(w_next);
    }
    let mut strain = 0.0;
    for list in [&w.contacts, &w.wall_contacts] {
        for k in 0..list.len() {
            if list.rec[k].active {
                let p = &list.rec[k].params;
                strain += list.rec[k].fn_.powi(2) / (2.0 * p.kn)
                    + list.rec[k].fs.length_squared() / (2.0 * p.ks);
            }
        }
    }
    (kinetic, strain)
}

/// Largest balance error over E0, and the largest difference between the ledger's
/// kinetic + strain energy and `state_energy`, over E0.
fn max_drift(w: &mut World, steps: u64) -> (f64, f64) {
    w.prepare().unwrap();
    let e0 = w.energy().total;
    let mut worst = 0.0f64;
    let mut worst_state = 0.0f64;
    for _ in 0..steps {
        w.cycle().unwrap();
        if w.step % 50 == 0 {
            let e = w.energy();
            worst = worst.max(e.balance_error.abs() / e0);
            let (k, s) = state_energy(w);
            let ledger = e.kinetic_translational + e.kinetic_rotational + e.strain_contact;
            worst_state = worst_state.max((k + s - ledger).abs() / e0);
        }
    }
    (worst, worst_state)
}

#[test]
fn undamped_box_conserves_energy() {
    let mut s = common::example("box.toml");
    let (drift, state_diff) = max_drift(&mut s.world, 10_000);
    let e = s.world.energy();
    let slip_share = e.slip_dissipation / s.world.ledger.initial_total;
    eprintln!("box: ledger energy vs state energy: max difference / E0 = {state_diff:.3e}");
    measured::record("dem05_energy.box_max", drift);
    measured::record("dem05_energy.slip_percent", 100.0 * slip_share);
    measured::record("dem05_energy.box_state_diff", state_diff);
    // The ledger's kinetic and strain energy are sums of the same terms: round-off only.
    assert!(state_diff < 1e-12, "ledger vs state energy {state_diff}");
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
    measured::record("dem05_energy.dt_coarse", coarse);
    measured::record("dem05_energy.dt_fine", fine);
    measured::record("dem05_energy.dt_ratio", coarse / fine);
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
    measured::record("dem05_energy.compress_balance", rel);
    // Independent of the ledger: the strain energy from the contact forces and the
    // gravity potential −Σ m g·x from the positions (the kinetic part needs the damped
    // half-step update; the packing is quasi-static here, so it is bounded instead).
    let mut strain = 0.0;
    for list in [&w.contacts, &w.wall_contacts] {
        for k in 0..list.len() {
            if list.rec[k].active {
                let p = &list.rec[k].params;
                strain += list.rec[k].fn_.powi(2) / (2.0 * p.kn)
                    + list.rec[k].fs.length_squared() / (2.0 * p.ks);
            }
        }
    }
    let g = w.settings.gravity;
    let potential: f64 = (0..w.balls.len())
        .map(|i| -w.balls.mass[i] * g.dot(w.balls.pos[i]))
        .sum();
    let kinetic: f64 = (0..w.balls.len())
        .map(|i| {
            0.5 * w.balls.mass[i] * w.balls.vel[i].length_squared()
                + 0.5 * w.balls.inertia[i] * w.balls.spin[i].length_squared()
        })
        .sum();
    let scale = e.work_walls.abs();
    let (d_strain, d_pot) = (
        (strain - e.strain_contact).abs() / scale,
        (potential - e.gravity_potential).abs() / scale,
    );
    let d_kin = (kinetic - e.kinetic_translational - e.kinetic_rotational).abs() / scale;
    eprintln!(
        "compression: state vs ledger / W: strain {d_strain:.3e}, potential {d_pot:.3e}, kinetic {d_kin:.3e}"
    );
    measured::record("dem05_energy.compress_state_diff", d_strain.max(d_pot));
    assert!(
        d_strain < 1e-12 && d_pot < 1e-12,
        "strain {d_strain}, potential {d_pot}"
    );
    // ½mv₋² and the ledger's ½m v₋·v₊ differ by O(Δt a v); quasi-static, so far below 1e-3 W.
    assert!(d_kin < 1e-3, "kinetic {d_kin}");
}
