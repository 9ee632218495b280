//! Oracle 4: oblique impact of a ball on a wall with friction, in full slip throughout.
//!
//! Derivation. Ball of mass m, radius R, inertia I = 2/5 m R², incoming velocity
//! (v_t, 0, −v_n), no spin; contact stiffness k_n (series of two 2e6 N/m springs),
//! k_s = k_n so that the first trial shear force already exceeds μ F_n: the contact
//! slips from the first step to the last. The normal motion is then that of a free
//! linear spring: δ(t) = (v_n/ω) sin ωt, ω = sqrt(k_n/m), for t in [0, π/ω], the
//! normal impulse is J_n = 2 m v_n and the ball leaves at +v_n. The friction force is
//! μ F_n against the slip direction (−x), so
//!
//! * outgoing tangential velocity: `v_t' = v_t − μ J_n / m = v_t − 2 μ v_n`;
//! * spin: the friction force acts at the contact point `x_C = x − (R − δ/2) n`
//!   (this solver's ball-wall lever arm is `R − δ/2`, as LIGGGHTS; LAMMPS uses R), so
//!   the moment about y is `μ F_n (R − δ/2)` and
//!   `ω_y' = (μ/I) [R J_n − ½ ∫ k_n δ² dt] = (μ/I) [2 m v_n R − k_n π v_n² / (4 ω³)]`.
//!
//! Full slip holds if the contact point still slides at the end:
//! `v_t' − ω_y' R > 0` (here 1.8 − 0.5 = 1.3 m/s). The step gives ω dt = 0.005, so the
//! leapfrog error is O(3e-5); the tolerance is 1e-4 relative.

mod common;
mod measured;

#[test]
fn outgoing_velocity_and_spin_match_full_slip_closed_form() {
    let mut s = common::example("oblique.toml");
    let w = &mut s.world;
    w.prepare().unwrap();
    let (m, r, i) = (w.balls.mass[0], w.balls.radius[0], w.balls.inertia[0]);
    let (vt, vn, mu) = (2.0, 1.0, 0.1);
    let kn = 1.0e6;
    let omega = (kn / m).sqrt();
    let mut was_in_contact = false;
    loop {
        w.cycle().unwrap();
        let active = !w.wall_contacts.is_empty() && w.wall_contacts.rec[0].active;
        if active {
            assert!(
                w.wall_contacts.rec[0].slipping,
                "contact stuck at step {}",
                w.step
            );
            was_in_contact = true;
        } else if was_in_contact {
            break;
        }
        assert!(w.step < 100_000);
    }
    w.run(3).unwrap();
    let v = w.balls.vel[0];
    let spin = w.balls.spin[0];
    let vt_expect = vt - 2.0 * mu * vn;
    let wy_expect =
        mu / i * (2.0 * m * vn * r - kn * std::f64::consts::PI * vn * vn / (4.0 * omega.powi(3)));
    let (e_vt, e_vn, e_w) = (
        (v.x - vt_expect).abs() / vt_expect,
        (v.z - vn).abs() / vn,
        (spin.y - wy_expect).abs() / wy_expect,
    );
    eprintln!("errors: v_t {e_vt:.3e}, v_n {e_vn:.3e}, spin {e_w:.3e}");
    measured::record("dem04_oblique.vt_err", e_vt);
    measured::record("dem04_oblique.vn_err", e_vn);
    measured::record("dem04_oblique.spin_err", e_w);
    assert!(e_vt < 1e-4, "v_t = {} vs {vt_expect}", v.x);
    assert!(e_vn < 1e-4, "v_n = {} vs {vn}", v.z);
    assert!(e_w < 1e-4, "w_y = {} vs {wy_expect}", spin.y);
    assert!(v.x - spin.y * r > 0.0, "not in full slip at the end");
}
