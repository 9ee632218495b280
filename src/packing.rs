//! Reproducible test packings for benchmarks and cross-checks.
//!
//! [`dense_packing`] puts balls of radii uniform in `[0.9, 1.1] R` on a simple cubic
//! lattice of spacing `2 R`, jitters each centre by up to ±2 % of the spacing, and
//! closes the box with six walls. Neighbours overlap or nearly touch, giving about
//! three active contacts per ball, the load a dense packing puts on the force loop.
//! The same seed gives the same packing on every machine ([`crate::rng`]), so it can
//! be written out and run in another code.

use crate::dem::world::ball::Fixity;
use crate::dem::world::bond::{BondInstall, BondMaterial, LinearAtBonding, PscParams};
use crate::dem::world::material::{Material, Stiffness};
use crate::dem::world::wall::Wall;
use crate::dem::world::{Settings, TimeStep, World};
use crate::rng::Rng;
use glam::DVec3;

/// A dense packing of about `n` balls (the next cube of a whole number), mean radius
/// `radius`, linear contacts (effective modulus 1e8 Pa, kratio 1.5, friction 0.5),
/// local damping 0.7, automatic time step.
pub fn dense_packing(n: usize, radius: f64, seed: u64) -> World {
    let side = (n as f64).cbrt().ceil() as usize;
    let a = 2.0 * radius;
    let mut w = World::new(Settings {
        timestep: TimeStep::Auto { safety: 0.8 },
        damping: 0.7,
        skin: 0.2 * radius,
        ..Settings::default()
    });
    let stiffness = Stiffness::EffectiveModulus {
        emod_pa: 1e8,
        kratio: 1.5,
    };
    w.materials.push(Material {
        name: "grain".into(),
        density: 2650.0,
        friction: 0.5,
        stiffness: stiffness.clone(),
    });
    let mut rng = Rng::new(seed);
    let mut id = 1;
    for iz in 0..side {
        for iy in 0..side {
            for ix in 0..side {
                let c = DVec3::new(ix as f64 + 0.5, iy as f64 + 0.5, iz as f64 + 0.5) * a;
                let j = DVec3::new(
                    rng.uniform_in(-0.02, 0.02),
                    rng.uniform_in(-0.02, 0.02),
                    rng.uniform_in(-0.02, 0.02),
                ) * a;
                let r = radius * rng.uniform_in(0.9, 1.1);
                w.balls.push(
                    id,
                    c + j,
                    DVec3::ZERO,
                    DVec3::ZERO,
                    r,
                    2650.0,
                    0,
                    Fixity::FREE,
                );
                id += 1;
            }
        }
    }
    let l = side as f64 * a;
    for (k, (p, nrm)) in [
        (DVec3::ZERO, DVec3::X),
        (DVec3::ZERO, DVec3::Y),
        (DVec3::ZERO, DVec3::Z),
        (DVec3::splat(l), -DVec3::X),
        (DVec3::splat(l), -DVec3::Y),
        (DVec3::splat(l), -DVec3::Z),
    ]
    .into_iter()
    .enumerate()
    {
        w.walls
            .push(Wall::new(k as u64 + 1, p, nrm, DVec3::ZERO, 0));
    }
    w
}

/// The benches' bond material: bonds that never break (strengths 1e30 Pa), effective
/// modulus 1e8 Pa, kratio 1.5; `psc` makes them corrode.
pub fn unbreakable_bond_material(psc: Option<PscParams>) -> BondMaterial {
    BondMaterial {
        name: "b".into(),
        emod: 1e8,
        kratio: 1.5,
        radius_multiplier: 1.0,
        tensile_strength: 1e30,
        tensile_strength_sd: 0.0,
        cohesion: 1e30,
        cohesion_sd: 0.0,
        friction_angle_deg: 0.0,
        psc,
    }
}

/// The benches' bonding rule: bond material 0 between every pair within 0.1 mm.
pub const BENCH_BONDING: BondInstall = BondInstall {
    material: 0,
    gap: 0.1e-3,
    between: None,
    linear: LinearAtBonding::Reset,
};
