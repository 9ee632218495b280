//! Bond oracle 4: objectivity of the bond under a rigid rotation of the pair.
//!
//! What it proves: a preloaded bond (stretched, sheared, bent and twisted by prescribed
//! motion for 1000 steps) carried through a prescribed rigid rotation of the pair about
//! z (both balls spin at Ω ẑ; their centres are moved exactly along the rotation, the
//! velocity of each step being the chord (c + R_z(ΩΔt)(x − c) − x)/Δt) keeps the
//! magnitudes of its loads, and the stored vectors F̄_s, M̄_b turn with the pair.
//!
//! Closed forms and tolerances:
//! * |F̄_s|, |M̄_t|, |M̄_b| are invariant under a rigid rotation; the update turns the
//!   stored vectors into the new contact plane (rotate_into_plane, length-preserving),
//!   Δθ = (ω_b − ω_a)Δt = 0, and the chord leaves a tangential relative displacement of
//!   O(φ³ d) per step (φ = ΩΔt), (sin φ − φ)d summed: O(φ² d) per turn, i.e. second
//!   order in Δt. |M̄_t| and |M̄_b| must be kept to 1e-9 (round-off); |F̄_s| and the
//!   direction of F̄_s after a quarter turn to 1e-2 at φ = 2π/20000, and their errors
//!   must fall by more than 3 (second order predicts 4) when Δt is halved.
//! * F̄_n: the incremental update uses ΔU_n = (chord)·n_new = d(1 − cos φ) per step
//!   (the chord projected on the new normal, while |x_b − x_a| does not change), so
//!   after N steps F̄_n = F̄_n,0 − k̄_nĀ N d (1 − cos φ) ≈ F̄_n,0 − k̄_nĀ π φ d per turn:
//!   first order in Δt (this is the scheme's, and PFC's, incremental normal update,
//!   not an objectivity defect of the stored vectors). Checked: the drift equals that
//!   closed form to 1e-6 relative, and it halves when Δt is halved (ratio 2 ± 1e-3).
//! * After a quarter turn M̄_b equals R_z(90°) M̄_b,0 within 1e-9 relative (the stored
//!   vector turns by exactly the normal's rotation about z, since n ⊥ z); F̄_s likewise
//!   up to the chord's tangential error above.

mod bondkit;
mod measured;
use approx::assert_abs_diff_eq;
use backfill_creep::World;
use backfill_creep::laws::parallel_bond::BondForce;
use bondkit::{PairSpec, prescribe};
use glam::{DMat3, DVec3};
use std::f64::consts::PI;

fn preloaded(dt: f64) -> (World, PairSpec) {
    let s = PairSpec {
        dt,
        ..PairSpec::default()
    };
    let mut w = s.build();
    w.settings.runaway_factor = f64::INFINITY;
    // Preload: 1000 steps of 1e-6 s (whatever dt is: steps scaled).
    let n = (1e-3 / dt).round() as u64;
    let wb = DVec3::new(3e-2, 4e-2, -2e-2); // twist (x) and bending (y, z)
    prescribe(
        &mut w,
        DVec3::ZERO,
        -wb,
        DVec3::new(1e-4, 0.6e-4, 0.0), // stretch and shear (in the xy plane)
        wb,
    );
    w.prepare().unwrap();
    w.run(n).unwrap();
    (w, s)
}

/// Rotate rigidly about z through the pair's centre for `n` steps of angle `phi`.
fn rotate(w: &mut World, phi: f64, n: u64) {
    let dt = w.dt;
    let rot = DMat3::from_rotation_z(phi);
    for _ in 0..n {
        let c = 0.5 * (w.balls.pos[0] + w.balls.pos[1]);
        for i in 0..2 {
            let x = w.balls.pos[i];
            w.balls.vel[i] = (c + rot * (x - c) - x) / dt;
            w.balls.spin[i] = DVec3::Z * (phi / dt);
        }
        w.cycle().unwrap();
    }
}

struct Out {
    f0: BondForce,
    quarter: BondForce,
    full: BondForce,
    drift_closed: f64,
}

fn turn(dt: f64, steps_per_turn: u64) -> Out {
    let (mut w, s) = preloaded(dt);
    let c = s.consts();
    let f0 = w.bonds.rec[0].force;
    let d = (w.balls.pos[1] - w.balls.pos[0]).length();
    let phi = 2.0 * PI / steps_per_turn as f64;
    rotate(&mut w, phi, steps_per_turn / 4);
    let quarter = w.bonds.rec[0].force;
    rotate(&mut w, phi, steps_per_turn - steps_per_turn / 4);
    assert!(w.bonds.rec[0].intact);
    let full = w.bonds.rec[0].force;
    let drift_closed = -c.kn * c.a * steps_per_turn as f64 * d * (1.0 - phi.cos());
    Out {
        f0,
        quarter,
        full,
        drift_closed,
    }
}

#[test]
fn bond_loads_are_objective_under_rigid_rotation() {
    let n1 = 20_000;
    let runs = [turn(1e-6, n1), turn(0.5e-6, 2 * n1)];
    let mut drift = [0.0; 2];
    let mut shear_err = [0.0; 2];
    let mut shear_dir = [0.0; 2];
    let mut moments = 0.0f64;
    let mut drift_err = 0.0f64;
    for (k, o) in runs.iter().enumerate() {
        let (f0, f) = (o.f0, o.full);
        let es = (f.fs.length() / f0.fs.length() - 1.0).abs();
        let et = (f.mt.abs() / f0.mt.abs() - 1.0).abs();
        let eb = (f.mb.length() / f0.mb.length() - 1.0).abs();
        drift[k] = f.fn_ - f0.fn_;
        let en = ((drift[k] - o.drift_closed) / o.drift_closed).abs();
        let r = DMat3::from_rotation_z(PI / 2.0);
        let q = o.quarter;
        let qs = (q.fs - r * f0.fs).length() / f0.fs.length();
        let qb = (q.mb - r * f0.mb).length() / f0.mb.length();
        eprintln!(
            "run {k}: full turn |Fs| {es:.3e}, |Mt| {et:.3e}, |Mb| {eb:.3e}; Fn drift \
             {:.4e} N ({:.3e} of Fn0) vs closed form: rel err {en:.3e}; quarter turn \
             Fs direction {qs:.3e}, Mb direction {qb:.3e}",
            drift[k],
            (drift[k] / f0.fn_).abs()
        );
        shear_err[k] = es;
        shear_dir[k] = qs;
        moments = moments.max(et).max(eb).max(qb);
        drift_err = drift_err.max(en);
        assert!(et < 1e-9 && eb < 1e-9, "run {k}");
        assert!(es < 1e-2 && qs < 1e-2, "run {k}: shear");
        assert!(
            en < 1e-6,
            "run {k}: Fn drift {} vs {}",
            drift[k],
            o.drift_closed
        );
        assert!(qb < 1e-9, "run {k}: quarter turn");
    }
    let ratio = drift[0] / drift[1];
    let shear_ratio = shear_err[0] / shear_err[1];
    eprintln!("Fn drift ratio dt / (dt/2) = {ratio:.6}; shear error ratio {shear_ratio:.3}");
    measured::record("bond04_objectivity.moments", moments);
    measured::record("bond04_objectivity.shear_dt", shear_err[0]);
    measured::record("bond04_objectivity.shear_half", shear_err[1]);
    measured::record("bond04_objectivity.shear_ratio", shear_ratio);
    measured::record("bond04_objectivity.dir_dt", shear_dir[0]);
    measured::record("bond04_objectivity.dir_half", shear_dir[1]);
    measured::record("bond04_objectivity.drift_err", drift_err);
    measured::record("bond04_objectivity.drift_ratio", ratio);
    // VALIDATION B4: the shear error is second order in Δt (4 expected, 3 required).
    assert!(
        shear_ratio > 3.0,
        "shear error is not second order: ratio {shear_ratio}"
    );
    // The drift must shrink as dt.
    assert_abs_diff_eq!(ratio, 2.0, epsilon = 1e-3);
}
