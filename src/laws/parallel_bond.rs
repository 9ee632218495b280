//! PFC parallel bond (Itasca PFC `linearpbond`, moment contribution factor 1; Potyondy &
//! Cundall 2004), with the failure rule of the paper's Formula (1).
//!
//! # Geometry and stiffness
//! `R̄ = λ̄ min(R_A, R_B)`, `Ā = π R̄²`, `Ī = π R̄⁴/4`, `J̄ = π R̄⁴/2`;
//! `k̄_n = Ē/(R_A + R_B)` (stress per displacement, PFC `pb_deformability`),
//! `k̄_s = k̄_n/κ̄` (`κ̄ = 0`: no shear stiffness).
//!
//! # Incremental update (PFC3D 3.0 Theory and Background, parallel bond; pfc-psc.md §1.4)
//! With the relative motion of B with respect to A in one step, split on the contact
//! normal n into `ΔU_n` (opening positive), `ΔU_s`, twist `Δθ_t = Δθ·n` and bending
//! `Δθ_b = Δθ − Δθ_t n` (`Δθ = (ω_B − ω_A) Δt`):
//!
//! ```text
//! F̄_n ← F̄_n − k̄_n Ā ΔU_n        (compression positive)
//! F̄_s ← F̄_s − k̄_s Ā ΔU_s        (stored vector turned into the current plane first)
//! M̄_t ← M̄_t − k̄_s J̄ Δθ_t        (twisting moment along n)
//! M̄_b ← M̄_b − k̄_n Ī Δθ_b        (bending moment, turned like F̄_s)
//! ```
//!
//! The bond acts on B with force `F̄_n n + F̄_s` at the contact point and moment
//! `M̄_t n + M̄_b` (and the opposite on A), in parallel with the linear contact.
//!
//! # Failure, Formula (1) of the paper
//! ```text
//! σ̄ = −F̄_n/Ā + |M̄_b| R̄/Ī,     τ̄ = |F̄_s|/Ā + |M̄_t| R̄/J̄
//! ```
//! Tension break if `σ̄ ≥ σ̄_c`; otherwise shear break if `τ̄ ≥ τ̄_c = c̄ − σ tan φ̄`, with
//! `σ = −F̄_n/Ā` the average normal stress (tension positive, so compression
//! strengthens; capped at σ̄_c as in PFC). φ̄ = 0 by default (PFC4's `τ̄_c = c̄`).
//!
//! # Energy
//! `E = F̄_n²/(2k̄_nĀ) + |F̄_s|²/(2k̄_sĀ) + M̄_t²/(2k̄_sJ̄) + |M̄_b|²/(2k̄_nĪ)`.

use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Bond cross-section area `π R̄²`.
#[inline]
pub fn area(r: f64) -> f64 {
    PI * r * r
}
/// Bond moment of inertia about a diameter, `π R̄⁴/4`.
#[inline]
pub fn inertia(r: f64) -> f64 {
    0.25 * PI * r * r * r * r
}
/// Bond polar moment of inertia, `π R̄⁴/2`.
#[inline]
pub fn polar(r: f64) -> f64 {
    0.5 * PI * r * r * r * r
}

/// The force and moment a bond carries.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BondForce {
    /// Normal force, N (compression positive).
    pub fn_: f64,
    /// Shear force on B, N.
    pub fs: DVec3,
    /// Twisting moment on B about n, N m.
    pub mt: f64,
    /// Bending moment on B, N m.
    pub mb: DVec3,
}

/// Relative motion of one step, in contact components.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Increment {
    /// Normal displacement, opening positive, m.
    pub dun: f64,
    /// Shear displacement of B relative to A, m.
    pub dus: DVec3,
    /// Twist rotation about n, rad.
    pub dtt: f64,
    /// Bending rotation (perpendicular to n), rad.
    pub dtb: DVec3,
}

/// How a bond failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureMode {
    /// `σ̄ ≥ σ̄_c`.
    Tension,
    /// `τ̄ ≥ τ̄_c`.
    Shear,
}

impl FailureMode {
    /// Name used in output files.
    pub fn name(self) -> &'static str {
        match self {
            FailureMode::Tension => "tension",
            FailureMode::Shear => "shear",
        }
    }
}

/// Apply one step's increment (the stored vectors already turned into the current
/// plane) with stiffnesses `kn`, `ks` (Pa/m) at bond radius `r`.
#[inline]
pub fn update(f: &mut BondForce, kn: f64, ks: f64, r: f64, inc: &Increment) {
    let (a, i, j) = (area(r), inertia(r), polar(r));
    f.fn_ -= kn * a * inc.dun;
    f.fs -= inc.dus * (ks * a);
    f.mt -= ks * j * inc.dtt;
    f.mb -= inc.dtb * (kn * i);
}

/// Peripheral stresses `(σ̄, τ̄)` of Formula (1).
#[inline]
pub fn stresses(f: &BondForce, r: f64) -> (f64, f64) {
    let (a, i, j) = (area(r), inertia(r), polar(r));
    (
        -f.fn_ / a + f.mb.length() * r / i,
        f.fs.length() / a + f.mt.abs() * r / j,
    )
}

/// Failure check: tension first, then shear with `τ̄_c = c̄ − σ tan φ̄`.
#[inline]
pub fn failure(
    f: &BondForce,
    r: f64,
    sigma_c: f64,
    cohesion: f64,
    tan_phi: f64,
) -> Option<FailureMode> {
    let (sigma, tau) = stresses(f, r);
    if sigma >= sigma_c {
        return Some(FailureMode::Tension);
    }
    let mean = (-f.fn_ / area(r)).min(sigma_c);
    if tau >= cohesion - mean * tan_phi {
        return Some(FailureMode::Shear);
    }
    None
}

/// Strain energy of a bond, J.
#[inline]
pub fn strain_energy(f: &BondForce, kn: f64, ks: f64, r: f64) -> f64 {
    let (a, i, j) = (area(r), inertia(r), polar(r));
    let mut e = f.fn_ * f.fn_ / (2.0 * kn * a) + f.mb.length_squared() / (2.0 * kn * i);
    if ks > 0.0 {
        e += f.fs.length_squared() / (2.0 * ks * a) + f.mt * f.mt / (2.0 * ks * j);
    }
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pure_tension_breaks_at_sigma_c_area() {
        let r = 0.001;
        let sc = 1e6;
        let p = sc * area(r);
        let f = BondForce {
            fn_: -p * (1.0 - 1e-9),
            ..Default::default()
        };
        assert_eq!(failure(&f, r, sc, 1e9, 0.0), None);
        let f = BondForce {
            fn_: -p * (1.0 + 1e-12),
            ..Default::default()
        };
        assert_eq!(failure(&f, r, sc, 1e9, 0.0), Some(FailureMode::Tension));
    }

    #[test]
    fn compression_strengthens_in_shear() {
        let r = 0.001;
        let a = area(r);
        let f = BondForce {
            fn_: 1e6 * a,
            fs: DVec3::X * (1.2e6 * a),
            ..Default::default()
        };
        assert_eq!(failure(&f, r, 1e9, 1e6, 0.0), Some(FailureMode::Shear));
        // tan(phi) = 0.5: strength 1e6 + 0.5e6 > 1.2e6
        assert_eq!(failure(&f, r, 1e9, 1e6, 0.5), None);
    }
}
