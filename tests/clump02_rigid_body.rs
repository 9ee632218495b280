//! Oracle 2 of issue 4: torque-free rigid bodies (`src/world/clump.rs`).
//!
//! 1. A symmetric top (`I₁ = I₂ ≠ I₃`) spinning freely: its symmetry axis precesses
//!    about the fixed angular momentum `L` at `Ω = |L| / I₁` (Landau & Lifshitz,
//!    *Mechanics* §33; the body-cone angle stays constant). The integrator's midpoint
//!    rotation has a phase error `O((Ω Δt)²)`: at `Ω Δt = 0.01` the rate is held to
//!    1e-4 relative, and halving `Δt` must cut the error by more than 3 (second order).
//! 2. An asymmetric body (`I₁ < I₂ < I₃`) tumbling near its unstable middle axis for
//!    10⁵ steps: `L` is conserved to round-off (the angular-momentum form updates it by
//!    the torque only), and the energy `½ ω·L` to 1e-4 relative (the midpoint rule's
//!    `O((ω Δt)²)` error at `ω Δt ≈ 0.01` does not accumulate secularly: it is a
//!    time-reversible rule).

mod measured;
use approx::assert_abs_diff_eq;
use backfill_creep::dem::world::ball::Fixity;
use backfill_creep::dem::world::material::{Material, Stiffness};
use backfill_creep::dem::world::{Settings, TimeStep, World};
use glam::{DQuat, DVec3};

/// A world holding one clump of three pebbles along the body z axis, with the given
/// principal moments and initial orientation.
fn body(moments: DVec3, orient: DQuat, dt: f64) -> World {
    let mut w = World::new(Settings {
        timestep: TimeStep::Fixed(dt),
        damping: 0.0,
        ..Settings::default()
    });
    w.materials.push(Material {
        name: "m".into(),
        density: 1000.0,
        friction: 0.0,
        stiffness: Stiffness::Direct {
            kn_n_m: 1e6,
            ks_n_m: 1e6,
        },
    });
    let r = 0.01;
    for k in 0..3 {
        let x = orient * DVec3::new(0.0, 0.0, (k as f64 - 1.0) * r);
        w.balls
            .push(k, x, DVec3::ZERO, DVec3::ZERO, r, 1000.0, 0, Fixity::FREE);
    }
    w.add_clump(1, vec![0, 1, 2], 1.0, DVec3::ZERO, moments, orient);
    w
}

/// Precession-rate error of a symmetric top at step `dt`.
fn precession_error(dt: f64) -> f64 {
    let moments = DVec3::new(2.0, 2.0, 1.0);
    let tilt = DQuat::from_rotation_x(0.4);
    let mut w = body(moments, tilt, dt);
    // ω with components along the symmetry axis and across it.
    let axis = tilt * DVec3::Z;
    let across = tilt * DVec3::X;
    w.clumps[0].set_spin(axis * 3.0 + across * 1.5);
    w.prepare().unwrap();
    let l = w.clumps[0].ang_mom;
    let omega_p = l.length() / moments.x;
    // Track the azimuth of the symmetry axis about L over one precession period.
    let lh = l.normalize();
    let e1 = lh.any_orthonormal_vector();
    let e2 = lh.cross(e1);
    let azimuth = |w: &World| {
        let a = w.clumps[0].orient * DVec3::Z;
        libm::atan2(a.dot(e2), a.dot(e1))
    };
    let period = 2.0 * std::f64::consts::PI / omega_p;
    let steps = (period / dt).round() as u64;
    let mut unwrapped = 0.0;
    let mut prev = azimuth(&w);
    for _ in 0..steps {
        w.cycle().unwrap();
        let a = azimuth(&w);
        let mut d = a - prev;
        if d > std::f64::consts::PI {
            d -= 2.0 * std::f64::consts::PI;
        }
        if d < -std::f64::consts::PI {
            d += 2.0 * std::f64::consts::PI;
        }
        unwrapped += d;
        prev = a;
    }
    let rate = unwrapped / (steps as f64 * dt);
    // The cone angle between the axis and L stays fixed.
    let cone0 = (tilt * DVec3::Z).dot(lh);
    let cone1 = (w.clumps[0].orient * DVec3::Z).dot(lh);
    assert_abs_diff_eq!(cone0, cone1, epsilon = 1e-6); // the cone angle must not drift
    assert!((w.clumps[0].ang_mom - l).length() < 1e-12 * l.length());
    (rate - omega_p) / omega_p
}

#[test]
fn symmetric_top_precesses_at_l_over_i1() {
    // |L| / I1 ≈ 1.7 rad/s for this top: Ω dt = 0.01 at dt = 6e-3.
    let e1 = precession_error(6e-3);
    let e2 = precession_error(3e-3);
    eprintln!(
        "precession rate error {e1:.3e} at dt, {e2:.3e} at dt/2, ratio {:.2}",
        e1 / e2
    );
    measured::record("clump02_rigid_body.precession_dt", e1);
    measured::record("clump02_rigid_body.precession_half", e2);
    measured::record("clump02_rigid_body.precession_ratio", e1 / e2);
    assert!(e1.abs() < 1e-4, "precession rate error {e1:e}");
    assert!(
        e1.abs() / e2.abs() > 3.0,
        "not second order: {e1:e} vs {e2:e}"
    );
}

#[test]
fn asymmetric_body_keeps_energy_and_angular_momentum() {
    let moments = DVec3::new(1.0, 2.0, 3.0);
    let orient = DQuat::from_euler(glam::EulerRot::ZYX, 0.3, -0.7, 1.1);
    let dt = 2e-3;
    let mut w = body(moments, orient, dt);
    // Mostly about the middle axis with a small perturbation: a tumbling motion.
    let w0 = orient * DVec3::new(0.2, 4.0, 0.3);
    w.clumps[0].set_spin(w0);
    w.prepare().unwrap();
    let l0 = w.clumps[0].ang_mom;
    let e0 = w.energy().kinetic_rotational;
    let mut max_e = 0.0f64;
    let mut min_dot = f64::INFINITY;
    for _ in 0..100_000 {
        w.cycle().unwrap();
        let e = w.energy().kinetic_rotational;
        max_e = max_e.max((e - e0).abs() / e0);
        // The body must really tumble: the middle axis flips against L.
        min_dot = min_dot.min((w.clumps[0].orient * DVec3::Y).dot(l0.normalize()));
    }
    let dl = (w.clumps[0].ang_mom - l0).length() / l0.length();
    eprintln!("energy error max {max_e:.3e}, |ΔL|/|L| {dl:.3e}, min axis·L {min_dot:.3}");
    measured::record("clump02_rigid_body.energy", max_e);
    measured::record("clump02_rigid_body.ang_mom", dl);
    measured::record("clump02_rigid_body.min_dot", min_dot);
    assert!(min_dot < 0.0, "the body did not tumble");
    assert!(dl < 1e-13, "angular momentum drifted {dl:e}");
    assert!(max_e < 1e-4, "energy error {max_e:e}");
}
