//! Set-up shared by the PSC oracle tests (tests/psc*.rs): the cement-tailings-like ball
//! material, the PSC bond material with the tests' rate-law parameters, the world
//! settings, and the quasi-static ramp of the applied loads.
#![allow(dead_code)]

use backfill_creep::World;
use backfill_creep::dem::world::bond::{BondMaterial, PscParams};
use backfill_creep::dem::world::material::{Material, Stiffness};
use backfill_creep::dem::world::{Settings, TimeStep};

/// Ball radius, m.
pub const R: f64 = 0.001;
/// Rate-law constant β₁, m/s.
pub const BETA1: f64 = 1.0e-10;
/// Rate-law exponent factor β₂.
pub const BETA2: f64 = 8.0;
/// Activation stress as a fraction of the tensile strength.
pub const SIGMA_A_RATIO: f64 = 0.2;

/// An empty world (auto step, safety 0.8, damping 0.7, skin 0.2 R) holding material 0,
/// "cement" (2000 kg/m³, μ = 0.4, effective modulus 7 GPa, kratio 1.25), and bond
/// material 0, `bond`.
pub fn world(bond: BondMaterial) -> World {
    let mut w = World::new(Settings {
        timestep: TimeStep::Auto { safety: 0.8 },
        damping: 0.7,
        skin: 0.2 * R,
        ..Settings::default()
    });
    w.materials.push(Material {
        name: "cement".into(),
        density: 2000.0,
        friction: 0.4,
        stiffness: Stiffness::EffectiveModulus {
            emod_pa: 7.0e9,
            kratio: 1.25,
        },
    });
    w.bond_materials.push(bond);
    w
}

/// Bond material "b" (7 GPa, kratio 1.25, radius multiplier 1, φ̄ = 0) of mean tensile
/// strength `sigma_c` and cohesion `cohesion` with standard deviations `sd`, and PSC
/// parameters β₁, β₂, σ_a = SIGMA_A_RATIO σ_c.
pub fn bond_material(sigma_c: f64, cohesion: f64, sd: (f64, f64)) -> BondMaterial {
    BondMaterial {
        name: "b".into(),
        emod: 7.0e9,
        kratio: 1.25,
        radius_multiplier: 1.0,
        tensile_strength: sigma_c,
        tensile_strength_sd: sd.0,
        cohesion,
        cohesion_sd: sd.1,
        friction_angle_deg: 0.0,
        psc: Some(PscParams {
            beta1_m_s: BETA1,
            beta2: BETA2,
            sigma_a_pa: SIGMA_A_RATIO * sigma_c,
        }),
    }
}

/// Prepare `w` and cycle it until `ramp` s, the loads' ramp time (a sudden load would
/// overshoot to twice its value).
pub fn ramp_in(mut w: World, ramp: f64) -> World {
    w.prepare().unwrap();
    while w.time < ramp {
        w.cycle().unwrap();
    }
    w
}

/// Time to failure of one bond of radius `r0` under a constant tensile force `p` (no
/// moment), from the rate law `dR/dt = −½ β₁ exp(β₂ P/(π R² σ_c))` integrated to the
/// failure radius `R_f = sqrt(P/(π σ_c))`:
/// `t_f = ∫_{R_f}^{R_0} 2 dR / (β₁ exp(β₂ P/(π R² σ_c)))`, by composite Simpson
/// quadrature with 2·10⁴ panels (relative error < 1e-10 for these smooth integrands).
pub fn quadrature_time_to_failure(p: f64, r0: f64, sigma_c: f64, beta1: f64, beta2: f64) -> f64 {
    use std::f64::consts::PI;
    let rf = (p / (PI * sigma_c)).sqrt();
    let f = |r: f64| 2.0 / (beta1 * (beta2 * p / (PI * r * r * sigma_c)).exp());
    let n = 20_000;
    let h = (r0 - rf) / n as f64;
    let mut s = f(rf) + f(r0);
    for k in 1..n {
        s += f(rf + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}
