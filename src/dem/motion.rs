//! Law of motion: PFC's leapfrog (velocity-Verlet with velocities half a step out of
//! phase) with local non-viscous damping, for translation and rotation of spheres.
//!
//! Per degree of freedom (Itasca PFC *Law of Motion*; Cundall's local damping,
//! `shared/reference/pfc-psc.md` §2.1-2.2):
//!
//! ```text
//! F_d      = −α |F| sign(v^{t−Δt/2})            (sign 0 = 0)
//! v^{t+Δt/2} = v^{t−Δt/2} + (F^t + F_d) / m · Δt
//! x^{t+Δt}   = x^t + v^{t+Δt/2} Δt
//! ```
//!
//! with `F = F_contact + m g + F_applied` (spins: `M / I`, `I = 2/5 m R²`). A fixed
//! degree of freedom keeps its velocity; the force that holds it does work, which the
//! ledger books as fixity work.
//!
//! Energy bookkeeping: every force `F^t` contributes `½ F^t·(Δx^{t−½} + Δx^{t+½})` to the
//! work of its channel, i.e. each step's work is the trapezoid `½ (F^t + F^{t+1})·Δx`.
//! With the kinetic energy taken as `½ m v^{t−½}·v^{t+½}` the leapfrog then balances
//! energy exactly for linear springs (the modified energy that Störmer-Verlet conserves).
//! [`ball_step`] returns the before-half (`pending`) and after-half (`lead`) of each
//! channel so that the solver and the energy report share one arithmetic.

use crate::dem::world::ball::Balls;
use glam::DVec3;

/// One degree of freedom: returns `(v^{t+½}, F_d)`.
#[inline]
pub fn advance(v: f64, f: f64, inv_m: f64, alpha: f64, dt: f64) -> (f64, f64) {
    let fd = if alpha > 0.0 && v != 0.0 {
        -alpha * f.abs() * v.signum()
    } else {
        0.0
    };
    (v + (f + fd) * inv_m * dt, fd)
}

/// The outcome of one ball's motion step, before it is committed.
#[derive(Clone, Copy, Debug, Default)]
pub struct BallStep {
    /// Velocity at `t + ½Δt`.
    pub vel: DVec3,
    /// Spin at `t + ½Δt`.
    pub spin: DVec3,
    /// `½ m v⁻·v⁺`.
    pub ke_trans: f64,
    /// `½ I ω⁻·ω⁺`.
    pub ke_rot: f64,
    /// `½ m |v⁺|² + ½ I |ω⁺|²`, for the runaway check.
    pub ke_half: f64,
    /// Damping work, before-half and after-half.
    pub damp: (f64, f64),
    /// Applied-load work, before-half and after-half.
    pub load: (f64, f64),
    /// Fixity work, before-half and after-half.
    pub fix: (f64, f64),
}

/// Compute ball `i`'s motion step under total applied load (`lf`, `lm`), gravity `g`,
/// damping `alpha`, step `dt` (and `dt_prev`, the previous step, for the before-halves).
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn ball_step(
    b: &Balls,
    i: usize,
    lf: DVec3,
    lm: DVec3,
    g: DVec3,
    alpha: f64,
    dt: f64,
    dt_prev: f64,
) -> BallStep {
    let scale = b.mass_scale[i];
    let m = b.mass[i] * scale;
    let inertia = b.inertia[i] * scale;
    let fix = b.fixity[i];
    let f = b.force[i] + g * b.mass[i] + lf;
    let mo = b.moment[i] + lm;
    let (v0, w0) = (b.vel[i], b.spin[i]);
    let mut out = BallStep::default();
    let mut v1 = v0;
    let mut w1 = w0;
    let (inv_m, inv_i) = (1.0 / m, 1.0 / inertia);
    for c in 0..3 {
        if fix.translation(c) {
            out.fix.0 -= 0.5 * f[c] * v0[c] * dt_prev;
            out.fix.1 -= 0.5 * f[c] * v0[c] * dt;
        } else {
            let (v, fd) = advance(v0[c], f[c], inv_m, alpha, dt);
            v1[c] = v;
            out.damp.0 += 0.5 * fd * v0[c] * dt_prev;
            out.damp.1 += 0.5 * fd * v * dt;
        }
        if fix.rotation(c) {
            out.fix.0 -= 0.5 * mo[c] * w0[c] * dt_prev;
            out.fix.1 -= 0.5 * mo[c] * w0[c] * dt;
        } else {
            let (w, md) = advance(w0[c], mo[c], inv_i, alpha, dt);
            w1[c] = w;
            out.damp.0 += 0.5 * md * w0[c] * dt_prev;
            out.damp.1 += 0.5 * md * w * dt;
        }
    }
    out.load.0 = 0.5 * (lf.dot(v0) + lm.dot(w0)) * dt_prev;
    out.load.1 = 0.5 * (lf.dot(v1) + lm.dot(w1)) * dt;
    out.ke_trans = 0.5 * m * v0.dot(v1);
    out.ke_rot = 0.5 * inertia * w0.dot(w1);
    out.ke_half = 0.5 * m * v1.length_squared() + 0.5 * inertia * w1.length_squared();
    out.vel = v1;
    out.spin = w1;
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn damping_opposes_velocity() {
        let (v, fd) = advance(1.0, 2.0, 1.0, 0.7, 0.1);
        assert_eq!(fd, -1.4);
        assert!((v - (1.0 + 0.6 * 0.1)).abs() < 1e-15);
        let (_, fd0) = advance(0.0, 2.0, 1.0, 0.7, 0.1);
        assert_eq!(fd0, 0.0);
    }
}
