//! Parallel bonds: bond materials (parameters) and the bond list (state).
//!
//! Bonds are kept in a list sorted by `(a, b)` (ball indices, `a < b`) that never
//! reorders: a broken bond stays in the list, flagged, so its linear-contact reference
//! overlap (see [`BondList::linear_ref`]) survives, as PFC keeps a contact's reference
//! gap after its bond breaks.

use crate::contact::parallel_bond::BondForce;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Parallel-bond stress-corrosion parameters (Potyondy 2007): the bond diameter
/// shrinks at `β₁ exp(β₂ σ̄/σ̄_c)` while `σ̄ ≥ σ_a`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PscParams {
    /// β₁, m/s (rate of diameter loss at zero stress).
    pub beta1_m_s: f64,
    /// β₂, dimensionless.
    pub beta2: f64,
    /// Activation (micro-activation) stress σ_a, Pa.
    pub sigma_a_pa: f64,
}

/// A bond material.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BondMaterial {
    /// Name.
    pub name: String,
    /// Bond modulus Ē, Pa.
    pub emod: f64,
    /// Bond stiffness ratio κ̄ = k̄_n/k̄_s (0: no shear stiffness).
    pub kratio: f64,
    /// Radius multiplier λ̄.
    pub radius_multiplier: f64,
    /// Mean tensile strength σ̄_c, Pa.
    pub tensile_strength: f64,
    /// Standard deviation of σ̄_c, Pa (0: uniform).
    pub tensile_strength_sd: f64,
    /// Mean cohesion c̄, Pa.
    pub cohesion: f64,
    /// Standard deviation of c̄, Pa.
    pub cohesion_sd: f64,
    /// Friction angle φ̄, degrees.
    pub friction_angle_deg: f64,
    /// Stress corrosion, if any.
    pub psc: Option<PscParams>,
}

/// All bonds, struct-of-arrays, sorted by `(a, b)`.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct BondList {
    /// Lower ball index.
    pub a: Vec<u32>,
    /// Higher ball index.
    pub b: Vec<u32>,
    /// Bond material index.
    pub material: Vec<u32>,
    /// Current bond radius R̄, m.
    pub radius: Vec<f64>,
    /// `min(R_A, R_B)`, m (the radius multiplier is `radius / ball_radius`).
    pub ball_radius: Vec<f64>,
    /// Normal stiffness k̄_n, Pa/m.
    pub kn: Vec<f64>,
    /// Shear stiffness k̄_s, Pa/m.
    pub ks: Vec<f64>,
    /// Tensile strength σ̄_c of this bond, Pa.
    pub sigma_c: Vec<f64>,
    /// Cohesion c̄ of this bond, Pa.
    pub cohesion: Vec<f64>,
    /// tan φ̄.
    pub tan_phi: Vec<f64>,
    /// Force and moment carried.
    pub force: Vec<BondForce>,
    /// Normal at the last step (A to B).
    pub normal: Vec<DVec3>,
    /// Intact (not broken).
    pub intact: Vec<bool>,
    /// Reference overlap of the pair's linear contact (the overlap at bonding when the
    /// linear part is reset; 0 otherwise): the linear law uses `overlap − linear_ref`.
    pub linear_ref: Vec<f64>,
}

impl BondList {
    /// Number of bonds (intact or broken).
    pub fn len(&self) -> usize {
        self.a.len()
    }
    /// No bonds?
    pub fn is_empty(&self) -> bool {
        self.a.is_empty()
    }
    /// Number of intact bonds.
    pub fn intact_count(&self) -> usize {
        self.intact.iter().filter(|&&x| x).count()
    }
    /// Position of the bond of pair `(a, b)`, if any.
    pub fn find(&self, a: u32, b: u32) -> Option<usize> {
        let (lo, hi) = if a < b { (a, b) } else { (b, a) };
        let mut l = 0usize;
        let mut r = self.len();
        while l < r {
            let m = (l + r) / 2;
            match (self.a[m], self.b[m]).cmp(&(lo, hi)) {
                std::cmp::Ordering::Less => l = m + 1,
                std::cmp::Ordering::Greater => r = m,
                std::cmp::Ordering::Equal => return Some(m),
            }
        }
        None
    }
}
