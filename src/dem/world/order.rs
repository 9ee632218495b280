//! Storage order of the ball table: a spatial (Z-curve) order, so that balls near each
//! other in space sit near each other in memory.
//!
//! The force loop visits every contact and bond and reads and writes both balls' rows.
//! In the order of creation a specimen's balls are stored at random with respect to
//! position (genesis places them at random in the vessel), so above a few thousand balls
//! each contact reaches into memory at random and the cost per particle-step roughly
//! doubles (VALIDATION.md, "On the specimens users run"). Molecular-dynamics codes sort
//! their atoms spatially for the same reason (LAMMPS's `atom_modify sort`, by default a
//! binned sort every 1000 steps). Here the balls are sorted once, in genesis once the
//! floaters are deleted and before any bond or clump exists (`genesis.ball_order =
//! "spatial"`): in a creep or UCS run they move by a fraction of a radius, so the order
//! stays spatial.
//!
//! The order: space is cut into cubic cells of side `cell` from the lowest corner of the
//! packing's bounding box; each ball gets the Morton key of its cell (the bits of the three
//! cell indices interleaved, x lowest: G. M. Morton, *A computer oriented geodetic data
//! base and a new technique in file sequencing*, IBM, 1966), and balls are sorted by
//! (key, index). The sort key holds no floating-point ties, so the order is a
//! deterministic function of the positions.

use glam::DVec3;

/// Bits of each cell index in a 64-bit Morton key.
const BITS: u32 = 21;

/// Spread the low 21 bits of `v` so that bit `k` lands at bit `3k`.
fn spread(v: u64) -> u64 {
    (0..BITS).fold(0u64, |k, bit| k | ((v >> bit) & 1) << (3 * bit))
}

/// The Morton key of cell `(x, y, z)` (each index below 2²¹).
pub fn morton_key(x: u64, y: u64, z: u64) -> u64 {
    spread(x) | spread(y) << 1 | spread(z) << 2
}

/// A spatial order of the balls at `pos`: `order[k]` is the ball to store at row `k`
/// (the argument of [`crate::dem::world::World::reorder_balls`]). `cell` is the cell side, m
/// (about a ball diameter, so that a cell holds a few balls and the balls a contact
/// joins sit in the same or a neighbouring cell); packings wider than 2²¹ cells are
/// clamped into the last cell of each axis, which keeps the order a permutation and only
/// coarsens it.
///
/// Panics unless `cell` is positive and finite and every position is finite.
pub fn spatial_order(pos: &[DVec3], cell: f64) -> Vec<usize> {
    assert!(cell.is_finite() && cell > 0.0, "a positive cell size");
    assert!(pos.iter().all(|p| p.is_finite()), "finite positions");
    let lo = pos
        .iter()
        .fold(DVec3::splat(f64::INFINITY), |a, &p| a.min(p));
    let last = ((1u64 << BITS) - 1) as f64;
    let index = |x: f64| ((x / cell).floor().clamp(0.0, last)) as u64;
    let mut order: Vec<usize> = (0..pos.len()).collect();
    order.sort_by_cached_key(|&i| {
        let q = pos[i] - lo;
        (morton_key(index(q.x), index(q.y), index(q.z)), i)
    });
    order
}

/// A seeded random order of `n` balls (Fisher-Yates with [`crate::rng::Rng`]): the
/// control of the benches, a packing stored as a genesis creates it (at random with
/// respect to position).
pub fn shuffled_order(n: usize, seed: u64) -> Vec<usize> {
    let mut order: Vec<usize> = (0..n).collect();
    let mut rng = crate::rng::Rng::new(seed);
    for i in (1..n).rev() {
        order.swap(i, (rng.next_u64() % (i as u64 + 1)) as usize);
    }
    order
}

/// Mean distance between balls stored next to each other (rows `k` and `k + 1`), m: the
/// measure of how spatial a storage order is (a random order gives about the mean
/// distance between two balls of the packing, a spatial order about a ball diameter).
pub fn mean_storage_neighbour_distance(pos: &[DVec3]) -> f64 {
    if pos.len() < 2 {
        return 0.0;
    }
    let sum: f64 = pos.windows(2).map(|w| (w[1] - w[0]).length()).sum();
    sum / (pos.len() - 1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    /// The key interleaves the bits: x at 0, 3, 6, ..., y at 1, 4, ..., z at 2, 5, ...
    #[test]
    fn morton_key_interleaves_the_cell_bits() {
        assert_eq!(morton_key(1, 0, 0), 0b001);
        assert_eq!(morton_key(0, 1, 0), 0b010);
        assert_eq!(morton_key(0, 0, 1), 0b100);
        assert_eq!(morton_key(3, 0, 0), 0b001_001);
        assert_eq!(morton_key(2, 3, 1), 0b011_110);
        let top = (1u64 << BITS) - 1;
        assert_eq!(morton_key(top, top, top), u64::MAX >> 1);
    }

    /// The eight cells of a 2×2×2 block come in Z order, and every block before the
    /// next; the order is a permutation and is the same when computed twice.
    #[test]
    fn spatial_order_is_a_deterministic_permutation_in_z_order() {
        let mut pos = Vec::new();
        for z in 0..4 {
            for y in 0..4 {
                for x in 0..4 {
                    pos.push(DVec3::new(x as f64 + 0.5, y as f64 + 0.5, z as f64 + 0.5));
                }
            }
        }
        pos.reverse();
        let order = spatial_order(&pos, 1.0);
        let mut seen = order.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..64).collect::<Vec<_>>());
        assert_eq!(order, spatial_order(&pos, 1.0));
        let cell = |i: usize| {
            let p = pos[i];
            (p.x as u64, p.y as u64, p.z as u64)
        };
        let first8: Vec<_> = order[..8].iter().map(|&i| cell(i)).collect();
        assert_eq!(
            first8,
            vec![
                (0, 0, 0),
                (1, 0, 0),
                (0, 1, 0),
                (1, 1, 0),
                (0, 0, 1),
                (1, 0, 1),
                (0, 1, 1),
                (1, 1, 1)
            ]
        );
        // Keys never decrease along the order.
        let key = |i: usize| {
            let (x, y, z) = cell(i);
            morton_key(x, y, z)
        };
        assert!(order.windows(2).all(|w| key(w[0]) < key(w[1])));
    }

    /// Random points in a cube of side L: stored in random order, neighbours in storage
    /// are about 0.66 L apart (the mean distance of two random points in a unit cube is
    /// 0.6617); in spatial order with cells of L/20 the mean falls below a tenth of that.
    #[test]
    fn spatial_order_brings_storage_neighbours_close() {
        let mut rng = Rng::new(3);
        let pos: Vec<DVec3> = (0..20_000)
            .map(|_| DVec3::new(rng.uniform(), rng.uniform(), rng.uniform()))
            .collect();
        let random = mean_storage_neighbour_distance(&pos);
        assert!((random - 0.6617).abs() < 0.01, "random order: {random}");
        let order = spatial_order(&pos, 0.05);
        let sorted: Vec<DVec3> = order.iter().map(|&i| pos[i]).collect();
        let spatial = mean_storage_neighbour_distance(&sorted);
        assert!(spatial < 0.066, "spatial order: {spatial}");
    }

    /// The shuffle is a permutation, the same for the same seed, another for another.
    #[test]
    fn the_shuffle_is_a_seeded_permutation() {
        let a = shuffled_order(1000, 7);
        let mut s = a.clone();
        s.sort_unstable();
        assert_eq!(s, (0..1000).collect::<Vec<_>>());
        assert_eq!(a, shuffled_order(1000, 7));
        assert_ne!(a, shuffled_order(1000, 8));
        assert!(a.iter().enumerate().filter(|(k, i)| k == *i).count() < 10);
    }

    /// `World::reorder_balls` moves every ball with its id and refuses a world whose
    /// bonds refer to balls by index.
    #[test]
    fn reorder_balls_moves_the_balls_and_refuses_a_bonded_world() {
        let mut w = crate::packing::dense_packing(200, 0.001, 1);
        let before: Vec<(u64, DVec3)> = (0..w.balls.len())
            .map(|i| (w.balls.id[i], w.balls.pos[i]))
            .collect();
        let order = spatial_order(&w.balls.pos, 0.002);
        w.reorder_balls(&order);
        for (k, &i) in order.iter().enumerate() {
            assert_eq!((w.balls.id[k], w.balls.pos[k]), before[i]);
        }
        w.prepare().unwrap();
        w.bond_materials
            .push(crate::packing::unbreakable_bond_material(None));
        assert!(w.install_bonds(&crate::packing::BENCH_BONDING, 1) > 0);
        let refused = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            w.reorder_balls(&order);
        }));
        assert!(refused.is_err(), "a bonded world must not be reordered");
    }

    /// Positions beyond 2²¹ cells are clamped: still a permutation.
    #[test]
    fn a_packing_wider_than_the_key_is_still_permuted() {
        let pos = vec![
            DVec3::new(1e9, 0.0, 0.0),
            DVec3::ZERO,
            DVec3::new(5e8, 1.0, 0.0),
        ];
        let mut o = spatial_order(&pos, 1e-3);
        o.sort_unstable();
        assert_eq!(o, vec![0, 1, 2]);
    }
}
