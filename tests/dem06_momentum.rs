//! Oracle 6: Newton's third law and momentum, by property testing.
//!
//! For random two- and three-ball configurations (overlapping, with random velocities
//! and spins, frictional, in free space): after every step the contact forces sum to
//! zero, the contact moments plus the moments of the forces about the origin sum to
//! zero (both to round-off: 1e-12 of the largest force or moment), and the total linear
//! momentum stays at its initial value to round-off (1e-12 of the momentum scale).

use backfill_creep::World;
use backfill_creep::dem::world::ball::Fixity;
use backfill_creep::dem::world::material::{Material, Stiffness};
use backfill_creep::dem::world::{Settings, TimeStep};
use glam::DVec3;
use proptest::prelude::*;

fn vec3(r: f64) -> impl Strategy<Value = DVec3> {
    (-r..r, -r..r, -r..r).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

fn ball() -> impl Strategy<Value = (DVec3, DVec3, DVec3, f64)> {
    (vec3(0.004), vec3(1.0), vec3(200.0), 0.002..0.004f64)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn forces_balance_and_momentum_is_conserved(
        balls in prop::collection::vec(ball(), 2..=3),
        mu in 0.0..1.0f64,
        kratio in 0.5..3.0f64,
    ) {
        let mut w = World::new(Settings {
            timestep: TimeStep::Auto { safety: 0.5 },
            skin: 0.001,
            ..Settings::default()
        });
        w.materials.push(Material {
            name: "m".into(),
            density: 2500.0,
            friction: mu,
            stiffness: Stiffness::EffectiveModulus { emod_pa: 1e7, kratio },
        });
        for (k, (x, v, s, r)) in balls.iter().enumerate() {
            w.balls.push(k as u64, *x, *v, *s, *r, 2500.0, 0, Fixity::FREE);
        }
        w.prepare().unwrap();
        let momentum = |w: &World| -> DVec3 {
            (0..w.balls.len()).map(|i| w.balls.vel[i] * w.balls.mass[i]).sum()
        };
        let p0 = momentum(&w);
        let p_scale: f64 = (0..w.balls.len())
            .map(|i| w.balls.vel[i].length() * w.balls.mass[i])
            .sum();
        for _ in 0..200 {
            w.cycle().unwrap();
            let b = &w.balls;
            let fmax = b.force.iter().map(|f| f.length()).fold(0.0, f64::max);
            let fsum: DVec3 = b.force.iter().copied().sum();
            prop_assert!(fsum.length() <= 1e-12 * fmax.max(1e-300) * 4.0,
                "sum of forces {fsum} vs max {fmax}");
            let msum: DVec3 = (0..b.len()).map(|i| b.moment[i] + b.pos[i].cross(b.force[i])).sum();
            let mscale: f64 = (0..b.len())
                .map(|i| b.moment[i].length() + b.pos[i].length() * b.force[i].length())
                .sum();
            prop_assert!(msum.length() <= 1e-12 * mscale.max(1e-300) * 4.0,
                "sum of moments {msum} vs scale {mscale}");
            let p = momentum(&w);
            prop_assert!((p - p0).length() <= 1e-12 * p_scale.max(1e-300) * 4.0,
                "momentum drift {}", (p - p0).length());
        }
    }
}
