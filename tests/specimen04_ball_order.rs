//! Row S9: the spatial storage order (`genesis.ball_order = "spatial"`, the fine preset's)
//! stores the same specimen as the order of creation (`src/world/order.rs`).
//!
//! The oracle is the specimen built in the order of creation from the same description:
//! the order is applied after the floaters are deleted and before bonds and clumps exist,
//! so up to that point the two geneses are one computation; from there on they differ by
//! rounding only: the order of the floating-point sums of the force loop, and of a rock
//! clump's mass properties over its pebbles, whose placement moves the pebbles by
//! rounding before the bonding (so a pair within an ulp of the installation gap could be
//! bonded in one order only; none is here, which the bond check below would show).
//! Checks and tolerances:
//! * ball ids, radii, materials and rock ids by ball id: equal bit for bit (fixed before
//!   the order is applied);
//! * the bonds: the same ball-id pairs, and each pair's strengths, stiffnesses and
//!   material bit for bit, with strengths drawn from a spread (sd 20 % of the mean: a draw
//!   in storage order would hand them to other pairs);
//! * the clumps: the same pebbles by id; mass equal to 1e-12 relative (a sum over the
//!   pebbles in another order);
//! * ball positions after the release stage (cycles to equilibrium in the two orders):
//!   within 1e-3 of the smallest ball radius. The release settles a bonded packing under
//!   a 0.1 MPa platen stress to an equilibrium ratio; the two orders start identical and
//!   part by rounding (1e-16 relative per step) grown over a few thousand damped cycles,
//!   far below a ball's radius unless a contact is made or lost in one order only;
//! * the UCS of the two: Young's modulus within 1 %, peak stress within 5 %. Before the
//!   peak the response is elastic and the two agree to rounding, so the modulus (a fit to
//!   the pre-peak curve) is tight; the peak comes after the first breaks, where the two
//!   runs, like two runs of any chaotic system, may part (the seed-to-seed spread of the
//!   peak is about 10 %, so 5 % still catches a spatial order that changed the specimen);
//! * the order is spatial: balls stored next to each other are on average at most 1.5
//!   Z-curve cells (one largest ball diameter) apart, and a quarter as far as in the order
//!   of creation (random with respect to position: about the mean distance of two balls of
//!   the cylinder). Within a cell storage neighbours are under a cell apart and the curve
//!   steps to an adjacent cell most of the time; its long jumps (at the boundaries of
//!   larger blocks) are rare, so the mean stays near one cell.

mod measured;

use backfill_creep::dem::world::order::mean_storage_neighbour_distance;
use backfill_creep::procedure::ucs::run_ucs;
use backfill_creep::results::ucs::UcsSettings;
use backfill_creep::specimen::genesis::{self, Specimen};
use backfill_creep::specimen::spec::{BallOrder, Resolution, SpecimenSpec, SpecimenType};
use std::collections::BTreeMap;

fn spec(order: BallOrder) -> SpecimenSpec {
    let mut s = SpecimenSpec::preset(SpecimenType::I, Resolution::Test);
    s.cement_bond.tensile_strength_sd = 0.2 * s.cement_bond.tensile_strength;
    s.cement_bond.cohesion_sd = 0.2 * s.cement_bond.cohesion;
    s.genesis.ball_order = order;
    s
}

/// Row of each ball id.
fn rows(s: &Specimen) -> BTreeMap<u64, usize> {
    s.world
        .balls
        .id
        .iter()
        .enumerate()
        .map(|(k, &id)| (id, k))
        .collect()
}

/// Bond of each ball-id pair: (material, σ_c, cohesion, k_n, k_s) as bits.
fn bonds(s: &Specimen) -> BTreeMap<(u64, u64), [u64; 5]> {
    let (b, id) = (&s.world.bonds, &s.world.balls.id);
    (0..b.len())
        .map(|k| {
            let (x, y) = (id[b.a[k] as usize], id[b.b[k] as usize]);
            (
                (x.min(y), x.max(y)),
                [
                    b.material[k] as u64,
                    b.rec[k].sigma_c.to_bits(),
                    b.rec[k].cohesion.to_bits(),
                    b.rec[k].kn.to_bits(),
                    b.rec[k].ks.to_bits(),
                ],
            )
        })
        .collect()
}

#[test]
fn the_spatial_order_stores_the_same_specimen() {
    let gen_spec = spec(BallOrder::Generation);
    let spa_spec = spec(BallOrder::Spatial);
    let (g, s) = std::thread::scope(|t| {
        let g = t.spawn(|| genesis::build(&gen_spec).unwrap());
        let s = genesis::build(&spa_spec).unwrap();
        (g.join().unwrap(), s)
    });
    let (rg, rs) = (rows(&g), rows(&s));
    assert_eq!(
        rg.keys().collect::<Vec<_>>(),
        rs.keys().collect::<Vec<_>>(),
        "the same ball ids"
    );
    let (bg, bs) = (&g.world.balls, &s.world.balls);
    let rmin = g.spec.ball_radius_min_m;
    let mut worst_pos = 0.0f64;
    for (id, &i) in &rg {
        let j = rs[id];
        assert_eq!(
            bg.radius[i].to_bits(),
            bs.radius[j].to_bits(),
            "radius of {id}"
        );
        assert_eq!(bg.material[i], bs.material[j], "material of {id}");
        assert_eq!(bg.rock[i], bs.rock[j], "rock of {id}");
        worst_pos = worst_pos.max((bg.pos[i] - bs.pos[j]).length() / rmin);
    }
    let (pg, ps) = (bonds(&g), bonds(&s));
    assert!(pg.len() > 1000, "{} bonds", pg.len());
    let spread = pg
        .values()
        .map(|v| v[1])
        .collect::<std::collections::BTreeSet<_>>()
        .len();
    assert!(spread > pg.len() / 2, "strengths drawn from a spread");
    assert_eq!(
        pg, ps,
        "the same bonds, strengths and stiffnesses by ball-id pair"
    );
    let clumps = |sp: &Specimen| -> BTreeMap<u64, (Vec<u64>, f64)> {
        sp.world
            .clumps
            .iter()
            .map(|c| {
                let mut ids: Vec<u64> = c
                    .pebbles
                    .iter()
                    .map(|&p| sp.world.balls.id[p as usize])
                    .collect();
                ids.sort_unstable();
                (c.id, (ids, c.mass))
            })
            .collect()
    };
    let (cg, cs) = (clumps(&g), clumps(&s));
    assert_eq!(cg.len(), cs.len());
    let mut worst_mass = 0.0f64;
    for (id, (pebbles, mass)) in &cg {
        let (p2, m2) = &cs[id];
        assert_eq!(pebbles, p2, "pebbles of clump {id}");
        worst_mass = worst_mass.max((mass - m2).abs() / mass);
    }
    let dg = mean_storage_neighbour_distance(&bg.pos);
    let ds = mean_storage_neighbour_distance(&bs.pos);
    eprintln!(
        "{} balls, {} bonds, {} clumps; positions differ by at most {worst_pos:.3e} R_min, \
         clump masses by {worst_mass:.2e}; storage neighbours {:.2} mm apart (creation order) \
         and {:.2} mm (spatial)",
        rg.len(),
        pg.len(),
        cg.len(),
        dg * 1e3,
        ds * 1e3
    );
    measured::record("specimen04_ball_order.position_change_rmin", worst_pos);
    measured::record("specimen04_ball_order.clump_mass_change", worst_mass);
    measured::record("specimen04_ball_order.neighbour_mm_generation", dg * 1e3);
    measured::record("specimen04_ball_order.neighbour_mm_spatial", ds * 1e3);
    assert!(worst_mass <= 1e-12, "clump mass {worst_mass:e}");
    assert!(worst_pos <= 1e-3, "positions part by {worst_pos:e} R_min");
    let cell = 2.0 * g.spec.ball_radius_min_m * g.spec.ball_radius_ratio;
    assert!(
        ds <= 1.5 * cell && ds <= 0.25 * dg,
        "storage neighbours {ds} m apart against {dg} m (cell {cell} m)"
    );

    let ucs = UcsSettings::default();
    let (ug, us) = std::thread::scope(|t| {
        let ug = t.spawn(|| run_ucs(&g, &ucs).unwrap());
        let us = run_ucs(&s, &ucs).unwrap();
        (ug.join().unwrap(), us)
    });
    let de = (us.youngs_modulus_pa - ug.youngs_modulus_pa).abs() / ug.youngs_modulus_pa;
    let dp = (us.peak_stress_pa - ug.peak_stress_pa).abs() / ug.peak_stress_pa;
    eprintln!(
        "UCS: E {:.4} / {:.4} GPa ({de:.2e}), peak {:.4} / {:.4} MPa ({dp:.2e}), cracks {} / {}",
        ug.youngs_modulus_pa * 1e-9,
        us.youngs_modulus_pa * 1e-9,
        ug.peak_stress_pa * 1e-6,
        us.peak_stress_pa * 1e-6,
        ug.cracks_tension + ug.cracks_shear,
        us.cracks_tension + us.cracks_shear
    );
    measured::record("specimen04_ball_order.ucs_modulus_change", de);
    measured::record("specimen04_ball_order.ucs_peak_change", dp);
    assert!(de <= 0.01, "Young's modulus changes by {de:e}");
    assert!(dp <= 0.05, "peak stress changes by {dp:e}");
}
