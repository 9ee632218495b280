//! Material parameters (no state): density, friction, and the linear contact stiffness.
//!
//! # Stiffness conventions (PFC)
//! A material states its stiffness in one of three conventions; a contact's stiffnesses
//! follow from the materials of its two sides.
//!
//! * [`Stiffness::EffectiveModulus`] (PFC5+ `deformability emod E* kratio κ`): for two
//!   balls of one material, `kn = π r² E* / (R_A + R_B)`, `r = min(R_A, R_B)`
//!   (Itasca, PFC 6 *Linear Model*, `deformability` method; see
//!   `shared/reference/pfc-psc.md` §1.2).
//! * [`Stiffness::BallModulus`] (PFC4, Potyondy & Cundall 2004): each ball carries
//!   `kn = 4 R E_c` (3D); a contact's stiffness is the series value of the two balls'.
//!   For equal radii this gives `kn = 2 R E_c`.
//! * [`Stiffness::Direct`]: the ball (or wall) carries `kn`, `ks` directly (PFC4 ball and
//!   wall stiffness), combined in series.
//!
//! In every convention `ks = kn / kratio`, except that `kratio = 0` means `ks = 0`
//! (no shear stiffness, as for PFC's frictionless vessel walls).
//!
//! # Mixed materials
//! A ball-ball contact is two half-springs in series, one per ball:
//! `kn = kn_A kn_B / (kn_A + kn_B)` and likewise `ks` (zero if either is zero), where a
//! ball's half-spring is `π r² E*/R_i` (effective modulus, so that one material gives
//! exactly PFC5's `π r² E*/(R_A + R_B)`), `4 R_i E_c` (ball modulus, PFC4 exactly) or the
//! direct value. A ball-wall contact takes its stiffness from the **wall's** material:
//! effective modulus gives PFC5's ball-facet rule `kn = π R² E*/R = π R E*`
//! (`r = L = R_ball`); a direct wall stiffness is put in series with the ball's
//! half-spring (PFC4's ball-wall rule, with `r = R_ball`). Walls cannot use the ball
//! modulus convention. Friction of any pair is the smaller of the two coefficients.

use crate::laws::linear::LinearParams;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// How a material's linear contact stiffness is stated.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "convention", rename_all = "snake_case", deny_unknown_fields)]
pub enum Stiffness {
    /// PFC5 `deformability`: effective modulus `emod_pa` (Pa) and `kratio = kn/ks`.
    EffectiveModulus {
        /// Effective modulus E*, Pa.
        emod_pa: f64,
        /// Normal-to-shear stiffness ratio (0 means no shear stiffness).
        kratio: f64,
    },
    /// PFC4 ball modulus: ball `kn = 4 R E_c`, contacts in series.
    BallModulus {
        /// Ball modulus E_c, Pa.
        emod_pa: f64,
        /// Normal-to-shear stiffness ratio (0 means no shear stiffness).
        kratio: f64,
    },
    /// Direct normal and shear stiffness of the ball or wall, N/m.
    Direct {
        /// Normal stiffness, N/m.
        kn_n_m: f64,
        /// Shear stiffness, N/m.
        ks_n_m: f64,
    },
}

/// A material: density, friction and linear stiffness.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Name used by the scenario to refer to it.
    pub name: String,
    /// Density, kg/m³ (unused for walls).
    pub density: f64,
    /// Coulomb friction coefficient.
    pub friction: f64,
    /// Linear contact stiffness.
    pub stiffness: Stiffness,
}

fn shear_from_ratio(kn: f64, kratio: f64) -> f64 {
    if kratio == 0.0 { 0.0 } else { kn / kratio }
}

/// Two springs in series; a zero (absent) spring makes the pair zero.
pub fn series(a: f64, b: f64) -> f64 {
    if a == 0.0 || b == 0.0 {
        0.0
    } else {
        a * b / (a + b)
    }
}

impl Material {
    /// The half-spring `(kn_i, ks_i)` of a ball of radius `radius` of this material at a
    /// contact whose cross-section radius is `r` (see the module doc).
    pub fn ball_half_spring(&self, radius: f64, r: f64) -> (f64, f64) {
        match self.stiffness {
            Stiffness::EffectiveModulus { emod_pa, kratio } => {
                let kn = PI * r * r * emod_pa / radius;
                (kn, shear_from_ratio(kn, kratio))
            }
            Stiffness::BallModulus { emod_pa, kratio } => {
                let kn = 4.0 * radius * emod_pa;
                (kn, shear_from_ratio(kn, kratio))
            }
            Stiffness::Direct { kn_n_m, ks_n_m } => (kn_n_m, ks_n_m),
        }
    }
}

/// Linear parameters of a ball-ball contact (module doc: series half-springs).
pub fn ball_ball_params(ma: &Material, ra: f64, mb: &Material, rb: f64) -> LinearParams {
    let r = ra.min(rb);
    let (kna, ksa) = ma.ball_half_spring(ra, r);
    let (knb, ksb) = mb.ball_half_spring(rb, r);
    LinearParams {
        kn: series(kna, knb),
        ks: series(ksa, ksb),
        mu: ma.friction.min(mb.friction),
    }
}

/// Linear parameters of a ball-wall contact (module doc: the wall's material decides).
pub fn ball_wall_params(ball: &Material, radius: f64, wall: &Material) -> LinearParams {
    let mu = ball.friction.min(wall.friction);
    match wall.stiffness {
        Stiffness::EffectiveModulus { emod_pa, kratio } => {
            let kn = PI * radius * emod_pa;
            LinearParams {
                kn,
                ks: shear_from_ratio(kn, kratio),
                mu,
            }
        }
        Stiffness::Direct { kn_n_m, ks_n_m } => {
            let (knb, ksb) = ball.ball_half_spring(radius, radius);
            LinearParams {
                kn: series(knb, kn_n_m),
                ks: series(ksb, ks_n_m),
                mu,
            }
        }
        // Rejected by scenario validation; treat as the PFC4 wall rule with 4 R E.
        Stiffness::BallModulus { emod_pa, kratio } => {
            let knw = 4.0 * radius * emod_pa;
            let (knb, ksb) = ball.ball_half_spring(radius, radius);
            LinearParams {
                kn: series(knb, knw),
                ks: series(ksb, shear_from_ratio(knw, kratio)),
                mu,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mat(s: Stiffness) -> Material {
        Material {
            name: "m".into(),
            density: 1000.0,
            friction: 0.5,
            stiffness: s,
        }
    }

    #[test]
    fn effective_modulus_same_material_is_pfc5_rule() {
        let m = mat(Stiffness::EffectiveModulus {
            emod_pa: 1e9,
            kratio: 2.0,
        });
        let p = ball_ball_params(&m, 0.001, &m, 0.002);
        let expect = PI * 0.001f64.powi(2) * 1e9 / 0.003;
        assert!((p.kn - expect).abs() <= 1e-12 * expect);
        assert!((p.ks - expect / 2.0).abs() <= 1e-12 * expect);
    }

    #[test]
    fn ball_modulus_equal_radii_is_2re() {
        let m = mat(Stiffness::BallModulus {
            emod_pa: 1e9,
            kratio: 0.0,
        });
        let p = ball_ball_params(&m, 0.001, &m, 0.001);
        assert!((p.kn - 2.0 * 0.001 * 1e9).abs() <= 1e-6);
        assert_eq!(p.ks, 0.0);
    }
}
