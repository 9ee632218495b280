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
    let limit = p.mu * fn_;
    let t2 = trial.length_squared();
    let (fs, slipping) = if t2 > limit * limit {
        (trial * (limit / libm::sqrt(t2)), true)
    } else {
        (trial, false)
    };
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
}
