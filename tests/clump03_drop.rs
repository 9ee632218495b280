//! Oracle 3 of issue 4: a rigid clump of two touching pebbles dropped flat onto a
//! frictionless wall under gravity, no damping.
//!
//! Closed forms (linear contact, both pebbles strike together, total stiffness
//! `2 k_n`, clump mass `M`, `ω = sqrt(2 k_n / M)`, static overlap `δ_s = M g / (2 k_n)`):
//! free fall from gap `h` lasts `t_f = sqrt(2 h / g)` and ends at `v₀ = g t_f`; in contact
//! `δ(t) = δ_s (1 − cos ωt) + (v₀/ω) sin ωt`, which returns to zero after
//! `t_c = (π + 2 atan(δ_s ω / v₀)) / ω`; the rebound speed equals `v₀` (restitution 1).
//! Tolerances: times to one step `Δt` (contact onset and release are seen at step
//! resolution, ω Δt = 0.02, so `Δt/t_c ≈ 6e-3`, plus interpolation); restitution to
//! `(ω Δt)²`, the leapfrog's onset error (as oracle 1b of the DEM core).
//! A tilted drop is checked for the clump's own consistency: the pebble that lands
//! first makes the clump rotate, and the ledger closes (energy conserved to 1e-4 of the
//! drop energy `M g h`; measured 1.3e-5).

mod measured;
use backfill_creep::dem::world::ball::Fixity;
use backfill_creep::dem::world::material::{Material, Stiffness};
use backfill_creep::dem::world::wall::Wall;
use backfill_creep::dem::world::{Settings, TimeStep, World};
use glam::{DQuat, DVec3};

const R: f64 = 0.005;
const RHO: f64 = 2700.0;
const KN: f64 = 1e5;
const G: f64 = 9.81;

fn drop_world(height_gap: f64, tilt: f64, dt: f64) -> World {
    let mut w = World::new(Settings {
        timestep: TimeStep::Fixed(dt),
        damping: 0.0,
        gravity: DVec3::new(0.0, 0.0, -G),
        ..Settings::default()
    });
    w.materials.push(Material {
        name: "rock".into(),
        density: RHO,
        friction: 0.0,
        stiffness: Stiffness::Direct {
            kn_n_m: 2.0 * KN,
            ks_n_m: 2.0 * KN,
        },
    });
    // Wall springs in series with the ball's half spring 2 kn: kn overall.
    w.materials.push(Material {
        name: "wall".into(),
        density: 0.0,
        friction: 0.0,
        stiffness: Stiffness::Direct {
            kn_n_m: 2.0 * KN,
            ks_n_m: 2.0 * KN,
        },
    });
    let q = DQuat::from_rotation_y(tilt);
    let c = DVec3::new(0.0, 0.0, R + height_gap + R * tilt.sin().abs());
    for k in 0..2 {
        let x = c + q * DVec3::new((2.0 * k as f64 - 1.0) * R, 0.0, 0.0);
        w.balls
            .push(k, x, DVec3::ZERO, DVec3::ZERO, R, RHO, 0, Fixity::FREE);
    }
    let m = 4.0 / 3.0 * std::f64::consts::PI * R.powi(3) * RHO;
    let i_axis = 2.0 * 0.4 * m * R * R;
    let i_across = 2.0 * (0.4 * m * R * R + m * R * R);
    w.add_clump(
        1,
        vec![0, 1],
        2.0 * m,
        c,
        DVec3::new(i_axis, i_across, i_across),
        q,
    );
    w.walls
        .push(Wall::new(1, DVec3::ZERO, DVec3::Z, DVec3::ZERO, 1));
    w
}

#[test]
fn flat_drop_matches_free_fall_contact_time_and_restitution() {
    let m = 2.0 * 4.0 / 3.0 * std::f64::consts::PI * R.powi(3) * RHO;
    let omega = (2.0 * KN / m).sqrt();
    let dt = 0.02 / omega;
    let h = 2e-3;
    let mut w = drop_world(h, 0.0, dt);
    w.prepare().unwrap();
    let (mut t_touch, mut t_release) = (None, None);
    let mut prev_gap = h;
    while t_release.is_none() {
        w.cycle().unwrap();
        let gap = w.clumps[0].pos.z - R;
        if t_touch.is_none() && gap <= 0.0 {
            // Linear interpolation of the crossing within the step.
            t_touch = Some(w.time - dt * gap / (gap - prev_gap));
        } else if t_touch.is_some() && gap > 0.0 {
            t_release = Some(w.time - dt * gap / (gap - prev_gap));
        }
        prev_gap = gap;
        assert!(w.time < 1.0, "never released");
    }
    let (t1, t2) = (t_touch.unwrap(), t_release.unwrap());
    let tf = (2.0 * h / G).sqrt();
    let v0 = G * tf;
    let ds = m * G / (2.0 * KN);
    let tc = (std::f64::consts::PI + 2.0 * (ds * omega / v0).atan()) / omega;
    // Rebound speed: run one more step so the velocity is free-flight.
    w.cycle().unwrap();
    let v_out = w.clumps[0].vel.z + G * 0.5 * dt;
    let e = v_out / v0;
    let (ef, ec) = ((t1 - tf) / tf, (t2 - t1 - tc) / tc);
    eprintln!(
        "free fall {ef:.3e}, contact {ec:.3e} (dt/tc {:.1e}), restitution-1 {:.3e}",
        dt / tc,
        e - 1.0
    );
    measured::record("clump03_drop.free_fall", ef);
    measured::record("clump03_drop.contact", ec);
    measured::record("clump03_drop.dt_over_tc", dt / tc);
    measured::record("clump03_drop.restitution", e - 1.0);
    assert!(ef.abs() < dt / tf, "free-fall time error {ef:e}");
    assert!(ec.abs() < 2.0 * dt / tc, "contact duration error {ec:e}");
    assert!((e - 1.0).abs() < (omega * dt).powi(2), "restitution {e}");
    assert!(
        w.clumps[0].spin.length() < 1e-9,
        "a flat drop must not spin"
    );
}

#[test]
fn tilted_drop_rotates_and_conserves_energy() {
    let m = 2.0 * 4.0 / 3.0 * std::f64::consts::PI * R.powi(3) * RHO;
    let dt = 0.01 / (2.0 * KN / m).sqrt();
    let mut w = drop_world(2e-3, 0.3, dt);
    w.prepare().unwrap();
    let e0 = w.energy().total;
    let mut max_err = 0.0f64;
    let mut max_spin = 0.0f64;
    for _ in 0..40_000 {
        w.cycle().unwrap();
        let e = w.energy();
        max_err = max_err.max((e.total - e0).abs());
        max_spin = max_spin.max(w.clumps[0].spin.y.abs());
    }
    let scale = (m * G * 2e-3).abs();
    eprintln!(
        "tilted drop: energy error {:.3e} of the drop energy, max spin {max_spin:.3}",
        max_err / scale
    );
    measured::record("clump03_drop.tilted_energy", max_err / scale);
    measured::record("clump03_drop.peak_spin", max_spin);
    assert!(
        max_spin > 1.0,
        "the impact of one pebble must spin the clump"
    );
    assert!(max_err < 1e-4 * scale, "energy error {max_err:e}");
}
