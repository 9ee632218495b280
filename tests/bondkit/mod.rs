//! Helpers shared by the parallel-bond oracle tests (tests/bond*.rs): a two-ball bonded
//! pair built directly in Rust, and the test's own (independent) bond geometry and
//! Formula (1), computed from the inputs, never from the solver's stored values.
#![allow(dead_code)]

use backfill_creep::World;
use backfill_creep::dem::world::ball::Fixity;
use backfill_creep::dem::world::bond::{BondMaterial, LinearAtBonding};
use backfill_creep::dem::world::material::{Material, Stiffness};
use backfill_creep::dem::world::{Settings, TimeStep};
use backfill_creep::laws::parallel_bond::BondForce;
use backfill_creep::rng::Rng;
use glam::DVec3;
use std::f64::consts::PI;

/// Inputs of a bonded pair: ball a at the origin, ball b on +x at distance
/// `r_a + r_b + gap`.
#[derive(Clone, Debug)]
pub struct PairSpec {
    pub dt: f64,
    pub r_a: f64,
    pub r_b: f64,
    pub gap: f64,
    pub density: f64,
    /// Direct ball stiffness (each ball's half-spring), N/m.
    pub ball_kn: f64,
    pub ball_ks: f64,
    pub friction: f64,
    pub emod: f64,
    pub kratio: f64,
    pub lambda: f64,
    pub sigma_c: f64,
    pub cohesion: f64,
    pub phi_deg: f64,
    pub damping: f64,
    /// Fix all six DOFs of both balls (prescribed motion).
    pub fixed: bool,
}

impl Default for PairSpec {
    fn default() -> Self {
        PairSpec {
            dt: 1e-6,
            r_a: 1e-3,
            r_b: 1e-3,
            gap: 0.0,
            density: 2000.0,
            ball_kn: 2e7,
            ball_ks: 1e7,
            friction: 0.5,
            emod: 7e9,
            kratio: 1.25,
            lambda: 0.8,
            sigma_c: 1e30,
            cohesion: 1e30,
            phi_deg: 0.0,
            damping: 0.0,
            fixed: true,
        }
    }
}

/// The test's own bond constants, from the inputs (module doc of parallel_bond.rs).
#[derive(Clone, Copy, Debug)]
pub struct Consts {
    pub r: f64,
    pub a: f64,
    pub i: f64,
    pub j: f64,
    pub kn: f64,
    pub ks: f64,
}

impl PairSpec {
    pub fn consts(&self) -> Consts {
        let r = self.lambda * self.r_a.min(self.r_b);
        let kn = self.emod / (self.r_a + self.r_b);
        Consts {
            r,
            a: PI * r * r,
            i: PI * r.powi(4) / 4.0,
            j: PI * r.powi(4) / 2.0,
            kn,
            ks: kn / self.kratio,
        }
    }

    pub fn build(&self) -> World {
        let mut w = World::new(Settings {
            timestep: TimeStep::Fixed(self.dt),
            damping: self.damping,
            skin: 1e-4,
            ..Settings::default()
        });
        w.materials.push(Material {
            name: "m".into(),
            density: self.density,
            friction: self.friction,
            stiffness: Stiffness::Direct {
                kn_n_m: self.ball_kn,
                ks_n_m: self.ball_ks,
            },
        });
        let fix = if self.fixed {
            Fixity(0b111111)
        } else {
            Fixity::FREE
        };
        let d = self.r_a + self.r_b + self.gap;
        w.balls.push(
            1,
            DVec3::ZERO,
            DVec3::ZERO,
            DVec3::ZERO,
            self.r_a,
            self.density,
            0,
            fix,
        );
        w.balls.push(
            2,
            DVec3::new(d, 0.0, 0.0),
            DVec3::ZERO,
            DVec3::ZERO,
            self.r_b,
            self.density,
            0,
            fix,
        );
        w.bond_materials.push(BondMaterial {
            name: "b".into(),
            emod: self.emod,
            kratio: self.kratio,
            radius_multiplier: self.lambda,
            tensile_strength: self.sigma_c,
            tensile_strength_sd: 0.0,
            cohesion: self.cohesion,
            cohesion_sd: 0.0,
            friction_angle_deg: self.phi_deg,
            psc: None,
        });
        assert!(w.add_bond(0, 1, 0, LinearAtBonding::Keep, &mut Rng::new(1)));
        w
    }
}

/// Formula (1) of the paper, the test's own implementation:
/// `σ̄ = −F̄n/Ā + |M̄b| R̄/Ī`, `τ̄ = |F̄s|/Ā + |M̄t| R̄/J̄`.
pub fn formula1(f: &BondForce, c: &Consts) -> (f64, f64) {
    (
        -f.fn_ / c.a + f.mb.length() * c.r / c.i,
        f.fs.length() / c.a + f.mt.abs() * c.r / c.j,
    )
}

/// The test's own strain energy of a bond.
pub fn energy(f: &BondForce, c: &Consts) -> f64 {
    f.fn_ * f.fn_ / (2.0 * c.kn * c.a)
        + f.fs.length_squared() / (2.0 * c.ks * c.a)
        + f.mt * f.mt / (2.0 * c.ks * c.j)
        + f.mb.length_squared() / (2.0 * c.kn * c.i)
}

/// Prescribe velocities and spins of both balls (their DOFs are fixed).
pub fn prescribe(w: &mut World, va: DVec3, wa: DVec3, vb: DVec3, wb: DVec3) {
    w.balls.vel[0] = va;
    w.balls.spin[0] = wa;
    w.balls.vel[1] = vb;
    w.balls.spin[1] = wb;
}
