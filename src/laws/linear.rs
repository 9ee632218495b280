//! PFC linear contact model with Coulomb slip (Itasca PFC *Linear Model*;
//! `shared/reference/pfc-psc.md` §1.2).
//!
//! * Normal force (absolute, compression positive, no tension):
//!   `F_n = k_n δ` for overlap `δ > 0`, else the contact is inactive and carries nothing.
//! * Shear force (incremental): trial `F_s* = F_s,rot − k_s ΔU_s`, where `F_s,rot` is the
//!   stored shear force turned into the current contact plane
//!   ([`super::geometry::rotate_into_plane`]) and `ΔU_s` the shear part of the relative
//!   displacement increment of B with respect to A at the contact point.
//! * Coulomb: if `|F_s*| > μ F_n` the contact slips and `F_s = μ F_n F_s*/|F_s*|`.
//! * The force exerted by A on B is `F = F_n n + F_s`.
//!
//! Energy (per step, trapezoidal in the increment so that it balances the leapfrog
//! kinetic energy exactly for linear springs): strain energy `E = F_n²/2k_n + |F_s|²/2k_s`
//! (the shear term is absent when `k_s = 0`); the slip dissipation of a step is the shear
//! work put in minus the change of shear strain energy,
//! `ΔD = −½ (F_s,rot + F_s)·ΔU_s − (|F_s|² − |F_s,rot|²)/2k_s`, which is zero for an
//! elastic step and `μ F_n |ΔU_s|` for steady sliding.

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Linear contact parameters of one contact.
#[derive(Default, Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LinearParams {
    /// Normal stiffness, N/m.
    pub kn: f64,
    /// Shear stiffness, N/m.
    pub ks: f64,
    /// Friction coefficient.
    pub mu: f64,
}

/// Result of the linear law at one contact and step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearOut {
    /// Normal force, N (compression positive).
    pub fn_: f64,
    /// Shear force exerted by A on B, N (in the contact plane).
    pub fs: DVec3,
    /// Did the contact slip in this step?
    pub slipping: bool,
    /// Friction dissipation in this step, J.
    pub slip_dissipation: f64,
}

/// Evaluate the linear law: overlap `overlap > 0`, shear displacement increment `dus`
/// (B relative to A), stored shear force already rotated into the current plane.
#[inline]
pub fn linear_force(p: &LinearParams, overlap: f64, dus: DVec3, fs_rot: DVec3) -> LinearOut {
    let fn_ = p.kn * overlap;
    if p.ks == 0.0 {
        return LinearOut {
            fn_,
            fs: DVec3::ZERO,
            slipping: false,
            slip_dissipation: 0.0,
        };
    }
    let trial = fs_rot - p.ks * dus;
    let (fs, slipping) = coulomb_cap(trial, p.mu * fn_);
    let slip_dissipation = if slipping {
        -0.5 * (fs_rot + fs).dot(dus)
            - (fs.length_squared() - fs_rot.length_squared()) / (2.0 * p.ks)
    } else {
        0.0
    };
    LinearOut {
        fn_,
        fs,
        slipping,
        slip_dissipation,
    }
}

/// The linear law as a return mapping from a start state (the implicit solve's iterates,
/// [`crate::dem::implicit`]): the elastic trial `T` is carried instead of the capped force,
/// `T ← T_rot − k_s ΔU_s` (both turned into the current plane by the caller), and the
/// force is its projection on the Coulomb cone, `F_s = T` if `|T| ≤ μ F_n`, else
/// `μ F_n T/|T|` (backward Euler over the whole solve; e.g. Simo & Hughes 1998,
/// *Computational Inelasticity*, §2.2, the radial return). So the force is a function
/// of the total shear displacement since the start, not of the path the iterates took:
/// an iterate that overshoots and comes back leaves no slip behind. Returns the law's
/// output with the slip dissipation *of the whole solve so far*,
/// [`return_map_dissipation`], and the new trial.
#[inline]
pub fn linear_force_return_map(
    p: &LinearParams,
    overlap: f64,
    dus: DVec3,
    trial_rot: DVec3,
    start_rot: DVec3,
) -> (LinearOut, DVec3) {
    let fn_ = p.kn * overlap;
    if p.ks == 0.0 {
        let out = LinearOut {
            fn_,
            fs: DVec3::ZERO,
            slipping: false,
            slip_dissipation: 0.0,
        };
        return (out, DVec3::ZERO);
    }
    let trial = trial_rot - p.ks * dus;
    let (fs, slipping) = coulomb_cap(trial, p.mu * fn_);
    let out = LinearOut {
        fn_,
        fs,
        slipping,
        slip_dissipation: return_map_dissipation(p.ks, start_rot, trial, fs),
    };
    (out, trial)
}

/// The slip dissipation of a return-mapped step from the start force `F₀` to the force
/// `F` with the elastic trial `T` (all in one plane): the total shear displacement is
/// `ΔU_s = (F₀ − T)/k_s`, and, as in [`linear_force`], the dissipation is the shear
/// work (trapezoid) less the change of shear strain energy,
/// `D = −½ (F₀ + F)·ΔU_s − (|F|² − |F₀|²)/2k_s`, which is zero when `F = T` (no slip).
#[inline]
pub fn return_map_dissipation(ks: f64, start: DVec3, trial: DVec3, fs: DVec3) -> f64 {
    if fs == trial {
        return 0.0;
    }
    -0.5 * (start + fs).dot(start - trial) / ks
        - (fs.length_squared() - start.length_squared()) / (2.0 * ks)
}

/// The Coulomb cap: the trial shear force if `|T| ≤ limit`, else `limit T/|T|`, and
/// whether it slips.
#[inline]
fn coulomb_cap(trial: DVec3, limit: f64) -> (DVec3, bool) {
    let t2 = trial.length_squared();
    if t2 > limit * limit {
        (trial * (limit / libm::sqrt(t2)), true)
    } else {
        (trial, false)
    }
}

/// Strain energy stored in a linear contact, J.
#[inline]
pub fn strain_energy(p: &LinearParams, fn_: f64, fs: DVec3) -> f64 {
    let mut e = if p.kn > 0.0 {
        fn_ * fn_ / (2.0 * p.kn)
    } else {
        0.0
    };
    if p.ks > 0.0 {
        e += fs.length_squared() / (2.0 * p.ks);
    }
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steady_sliding_dissipates_mu_fn_ds() {
        let p = LinearParams {
            kn: 1e6,
            ks: 1e6,
            mu: 0.5,
        };
        let fs_rot = DVec3::new(-0.5 * 1e6 * 1e-3, 0.0, 0.0); // at the limit, opposing +x
        let out = linear_force(&p, 1e-3, DVec3::new(1e-4, 0.0, 0.0), fs_rot);
        assert!(out.slipping);
        let expect = 0.5 * 1e3 * 1e-4;
        assert!((out.slip_dissipation - expect).abs() < 1e-12 * expect);
    }

    /// The return mapping depends on the total shear displacement, not on the iterates'
    /// path: an overshoot that comes back gives the force and the booked dissipation of
    /// the single step (oracle: the single step; 1e-12 relative, the round-off of the
    /// sums), and a contact that slides throughout dissipates `μ F_n |ΔU_s|` (closed form).
    #[test]
    fn return_map_is_path_independent_and_dissipates_mu_fn_ds() {
        let p = LinearParams {
            kn: 1e6,
            ks: 1e6,
            mu: 0.5,
        };
        let f0 = DVec3::new(-400.0, 0.0, 0.0);
        let (one, t_one) = linear_force_return_map(&p, 1e-3, DVec3::new(1e-3, 0.0, 0.0), f0, f0);
        let (a, t_a) = linear_force_return_map(&p, 1e-3, DVec3::new(3e-3, 0.0, 0.0), f0, f0);
        let (b, t_b) = linear_force_return_map(&p, 1e-3, DVec3::new(-2e-3, 0.0, 0.0), t_a, f0);
        assert!(one.slipping && a.slipping && b.slipping);
        assert!((t_b - t_one).length() <= 1e-12 * t_one.length());
        assert!((b.fs - one.fs).length() <= 1e-12 * one.fs.length());
        // booked per iterate: the change of the solve's dissipation, which telescopes
        let booked = a.slip_dissipation + (b.slip_dissipation - a.slip_dissipation);
        assert!((booked - one.slip_dissipation).abs() <= 1e-12 * one.slip_dissipation);
        let at_cone = DVec3::new(-500.0, 0.0, 0.0);
        let (s, _) =
            linear_force_return_map(&p, 1e-3, DVec3::new(1e-3, 0.0, 0.0), at_cone, at_cone);
        let expect = 0.5 * 1e3 * 1e-3;
        assert!((s.slip_dissipation - expect).abs() <= 1e-12 * expect);
        // an elastic step dissipates nothing
        let (e, _) = linear_force_return_map(&p, 1e-3, DVec3::new(5e-5, 0.0, 0.0), f0, f0);
        assert!(!e.slipping && e.slip_dissipation == 0.0);
    }
}
