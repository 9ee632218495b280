//! Waste-rock layout invariants (issue 4, oracle 4's geometry part): determinism,
//! Voronoi tiling, containment, joint sides, gaps, joint angle, volume fraction.

mod measured;
use approx::{assert_abs_diff_eq, assert_relative_eq};
use backfill_creep::specimen::polyhedron::ConvexPolyhedron;
use backfill_creep::specimen::rocks::{
    JointGeometry, RockLayout, RockLayoutSpec, assign, layout_rocks, measured_gaps,
};
use glam::DVec3;
use std::f64::consts::PI;
use std::sync::OnceLock;

fn type_i() -> &'static (RockLayoutSpec, RockLayout) {
    static L: OnceLock<(RockLayoutSpec, RockLayout)> = OnceLock::new();
    L.get_or_init(|| {
        let s = RockLayoutSpec::paper(45.0, 1);
        let t0 = std::time::Instant::now();
        let l = layout_rocks(&s);
        println!("Type-I layout in {:?}: {:#?}", t0.elapsed(), l.stats);
        (s, l)
    })
}

fn type_ii() -> &'static (RockLayoutSpec, RockLayout) {
    static L: OnceLock<(RockLayoutSpec, RockLayout)> = OnceLock::new();
    L.get_or_init(|| {
        let s = RockLayoutSpec::paper(65.0, 2);
        let l = layout_rocks(&s);
        println!("Type-II layout: {:#?}", l.stats);
        (s, l)
    })
}

fn both() -> [&'static (RockLayoutSpec, RockLayout); 2] {
    [type_i(), type_ii()]
}

fn bits(l: &RockLayout) -> Vec<u64> {
    let mut b = Vec::new();
    for r in &l.rocks {
        b.push(r.id as u64);
        b.push(r.side as u64);
        for v in &r.poly.vertices {
            b.extend([v.x.to_bits(), v.y.to_bits(), v.z.to_bits()]);
        }
        for p in &r.poly.planes {
            b.extend([
                p.n.x.to_bits(),
                p.n.y.to_bits(),
                p.n.z.to_bits(),
                p.d.to_bits(),
            ]);
        }
    }
    for &(a, c, g) in &l.pair_gaps {
        b.extend([a as u64, c as u64, g.to_bits()]);
    }
    b
}

#[test]
fn same_seed_is_bitwise_equal_and_another_differs() {
    let (spec, l) = type_i();
    let again = layout_rocks(spec);
    assert_eq!(bits(l), bits(&again));
    let other = layout_rocks(&RockLayoutSpec {
        seed: spec.seed + 1,
        ..*spec
    });
    assert_ne!(bits(l), bits(&other));
}

#[test]
fn unshrunk_cells_tile_the_clipping_region() {
    for (k, (spec, l)) in both().into_iter().enumerate() {
        let n = spec.wall_planes as f64;
        let r_t = (spec.radius - spec.wall_margin) * (PI / n).cos();
        let prism = n * r_t * r_t * (PI / n).tan() * (spec.height - 2.0 * spec.wall_margin);
        let e1 = (l.stats.tiled_volume / l.stats.region_volume - 1.0).abs();
        let e2 = (l.stats.tiled_volume / prism - 1.0).abs();
        println!("tiling: sum of cells / region - 1 = {e1:.2e}, / analytic prism - 1 = {e2:.2e}");
        measured::record(
            &format!("specimen01_rocks.tiling_{}", ["i", "ii"][k]),
            e1.max(e2),
        );
        assert!(e1 < 1e-9 && e2 < 1e-9);
        assert!(l.unshrunk_volumes.iter().all(|&v| v > 0.0));
    }
}

#[test]
fn every_vertex_inside_the_cylinder_and_on_its_side() {
    for (spec, l) in both() {
        let mut min_clear = f64::INFINITY;
        let mut min_joint = f64::INFINITY;
        for r in &l.rocks {
            assert_eq!(r.side, l.seeds[r.seed_index].1);
            assert_eq!(spec.joint.side(l.seeds[r.seed_index].0), r.side);
            for v in &r.poly.vertices {
                let rad = (v.x * v.x + v.y * v.y).sqrt();
                min_clear = min_clear
                    .min(spec.radius - rad)
                    .min(v.z)
                    .min(spec.height - v.z);
                min_joint = min_joint.min(r.side as f64 * spec.joint.signed_distance(*v));
                // Not strictly inside the slab (slab rocks' faces lie on its surface).
                let u = spec.joint.dip_direction().dot(*v - spec.joint.centre);
                let strictly_in = spec.joint.signed_distance(*v).abs()
                    < 0.5 * spec.joint.thickness - 1e-12
                    && u < spec.joint.slab_end(spec.radius, spec.height);
                assert!(!strictly_in);
            }
        }
        println!(
            "min clearance to the cylinder {min_clear:.3e} m (margin {}), min distance to the \
             joint plane on the own side {min_joint:.3e} m",
            spec.wall_margin
        );
        assert!(min_clear >= spec.wall_margin - 1e-12);
        assert!(min_joint >= 0.5 * spec.gap_min - 1e-12);
    }
}

#[test]
fn gaps_are_within_the_range_and_measured_back() {
    for (k, (spec, l)) in both().into_iter().enumerate() {
        let m = measured_gaps(l);
        assert_eq!(m.len(), l.pair_gaps.len());
        assert!(!m.is_empty());
        let mut worst = 0.0f64;
        for (&(_, _, g), &gm) in l.pair_gaps.iter().zip(&m) {
            assert!(g >= spec.gap_min && g <= spec.gap_max);
            worst = worst.max((gm - g).abs());
        }
        let (lo, hi) = m
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &g| (a.min(g), b.max(g)));
        println!(
            "{} face gaps in [{lo:.5}, {hi:.5}] m, |measured - drawn| <= {worst:.1e}",
            m.len()
        );
        if k == 0 {
            measured::record("specimen01_rocks.gaps_i", m.len() as f64);
            measured::record("specimen01_rocks.gap_min_i_mm", 1e3 * lo);
            measured::record("specimen01_rocks.gap_max_i_mm", 1e3 * hi);
        }
        assert!(worst < 1e-15);
    }
}

#[test]
fn rocks_never_intersect_and_stay_gap_min_apart() {
    for (k, (spec, l)) in both().into_iter().enumerate() {
        let mut min_sep = f64::INFINITY;
        for (i, a) in l.rocks.iter().enumerate() {
            for b in &l.rocks[i + 1..] {
                let sep = a.poly.separation_lower_bound(&b.poly);
                min_sep = min_sep.min(sep);
                // Vertex sampling: no vertex of one inside the other, and each at
                // least a lower bound of gap_min away from some face plane.
                for (p, q) in [(&a.poly, &b.poly), (&b.poly, &a.poly)] {
                    for v in &p.vertices {
                        assert!(q.max_violation(*v) > 0.0, "rock vertex inside another rock");
                    }
                }
                assert!(
                    sep >= spec.gap_min - 1e-12,
                    "rocks {} and {}: {sep}",
                    a.id,
                    b.id
                );
            }
        }
        println!("min separation lower bound over all rock pairs: {min_sep:.5} m");
        if k == 0 {
            measured::record("specimen01_rocks.min_sep_i_mm", 1e3 * min_sep);
        }
    }
}

#[test]
fn joint_angle_is_measured_back() {
    let mut worst = 0.0f64;
    for (deg, (spec, _)) in [(45.0f64, type_i()), (65.0, type_ii())] {
        let th = spec.joint.measured_angle_from_axis();
        let e = (th - deg.to_radians()).abs();
        println!(
            "joint angle {deg} deg measured back {:.12} deg",
            th.to_degrees()
        );
        worst = worst.max(e);
        assert!(e < 1e-9);
        // The normal makes 90 deg - theta with the axis.
        let a = spec.joint.normal.dot(DVec3::Z).acos();
        assert_abs_diff_eq!(a, (90.0 - deg).to_radians(), epsilon = 1e-9);
    }
    for deg in [0.0f64, 10.0, 40.0, 50.0, 60.0, 70.0, 89.0, 90.0] {
        let j = JointGeometry::new(DVec3::ZERO, deg.to_radians(), 1.3, 0.008, 0.8);
        assert_abs_diff_eq!(
            j.measured_angle_from_axis(),
            deg.to_radians(),
            epsilon = 1e-12
        );
    }
    measured::record("specimen01_rocks.angle_err", worst);
}

/// The fraction is reached by the cell-size search with every cell a rock (no rock
/// dropped): recomputed here by sampling a 2.5 mm grid of the cylinder against the
/// polyhedra (`contains`, the layout's own geometry), within 0.02 of the target (the
/// seed count is an integer: one rock's share is 0.01-0.02); grid against polyhedra
/// within 0.01 (a 2.5 mm grid against 62 rocks of 18 mm: measured 6e-3 at 1.5 mm).
#[test]
fn volume_fraction_close_to_target() {
    for (spec, l) in both() {
        let s = &l.stats;
        let h = 0.0025;
        let n = (2.0 * spec.radius / h) as i32;
        let (mut total, mut inside) = (0usize, 0usize);
        for i in 0..n {
            for j in 0..n {
                let (x, y) = (
                    -spec.radius + (i as f64 + 0.5) * h,
                    -spec.radius + (j as f64 + 0.5) * h,
                );
                if x * x + y * y > spec.radius * spec.radius {
                    continue;
                }
                for k in 0..(spec.height / h) as i32 {
                    let p = DVec3::new(x, y, (k as f64 + 0.5) * h);
                    total += 1;
                    if l.rocks.iter().any(|r| r.poly.contains(p)) {
                        inside += 1;
                    }
                }
            }
        }
        let frac = inside as f64 / total as f64;
        println!(
            "{} rocks ({} slab rocks, seeds {:?}, cell diameter {:.4} m after {} layouts), \
             fraction {frac:.4} grid-sampled ({:.4} from the polyhedra, target {}), {} slivers \
             left cement, mean eq. diameter {:.4} m",
            l.rocks.len(),
            s.slab_rocks,
            s.seeds_per_side,
            s.cell_diameter,
            s.search_layouts,
            s.volume_fraction,
            spec.rock_volume_fraction_target,
            s.dropped_small,
            s.mean_equivalent_diameter
        );
        assert!(l.rocks.iter().any(|r| r.side == 1) && l.rocks.iter().any(|r| r.side == -1));
        assert_abs_diff_eq!(frac, spec.rock_volume_fraction_target, epsilon = 0.02);
        assert_abs_diff_eq!(frac, s.volume_fraction, epsilon = 0.01);
    }
}

#[test]
fn assign_carves_balls_by_centre() {
    let (spec, l) = type_i();
    let mut pos = Vec::new();
    let h = 0.003;
    let n = (2.0 * spec.radius / h) as i32;
    for i in 0..=n {
        for j in 0..=n {
            for k in 0..=(spec.height / h) as i32 {
                let x = DVec3::new(
                    -spec.radius + i as f64 * h,
                    -spec.radius + j as f64 * h,
                    k as f64 * h,
                );
                if x.x * x.x + x.y * x.y <= spec.radius * spec.radius {
                    pos.push(x);
                }
            }
        }
    }
    let rad = vec![0.001; pos.len()];
    let ids = assign(l, &pos, &rad);
    let mut in_rock = 0usize;
    for (x, id) in pos.iter().zip(&ids) {
        match id {
            Some(id) => {
                in_rock += 1;
                let r = &l.rocks[*id as usize];
                assert!(r.poly.contains(*x));
                assert!(!spec.joint.in_slab(*x, spec.radius, spec.height));
                assert_eq!(spec.joint.side(*x), r.side);
            }
            None => assert!(l.rocks.iter().all(|r| !r.poly.contains(*x))),
        }
    }
    let frac = in_rock as f64 / pos.len() as f64;
    println!(
        "grid points in rocks: {frac:.4} (layout volume fraction {:.4})",
        l.stats.volume_fraction
    );
    assert_abs_diff_eq!(frac, l.stats.volume_fraction, epsilon = 0.02);
}

#[test]
fn full_penetration_separates_the_sides_by_the_slab() {
    let spec = RockLayoutSpec {
        joint: JointGeometry {
            penetration: 1.0,
            ..RockLayoutSpec::paper(65.0, 3).joint
        },
        ..RockLayoutSpec::paper(65.0, 3)
    };
    let l = layout_rocks(&spec);
    let mut min_cross = f64::INFINITY;
    for a in l.rocks.iter().filter(|r| r.side == -1) {
        for b in l.rocks.iter().filter(|r| r.side == 1) {
            min_cross = min_cross.min(a.poly.separation_lower_bound(&b.poly));
        }
    }
    println!(
        "full penetration: min cross-joint separation {min_cross:.5} m (t = {})",
        spec.joint.thickness
    );
    // Rocks touching the joint sit t/2 off it; others are farther.
    assert!(min_cross >= spec.joint.thickness - 1e-12);
}

#[test]
fn polyhedron_volume_of_a_prism_region() {
    // Sanity of the polyhedron code on the cylinder-approximating prism itself.
    let (spec, _) = type_i();
    let n = spec.wall_planes;
    let planes: Vec<_> = (0..n)
        .map(|k| {
            let phi = 2.0 * PI * k as f64 / n as f64;
            backfill_creep::specimen::polyhedron::Plane {
                n: DVec3::new(phi.cos(), phi.sin(), 0.0),
                d: 0.03,
            }
        })
        .chain([
            backfill_creep::specimen::polyhedron::Plane {
                n: -DVec3::Z,
                d: 0.0,
            },
            backfill_creep::specimen::polyhedron::Plane {
                n: DVec3::Z,
                d: 0.1,
            },
        ])
        .collect();
    let p = ConvexPolyhedron::from_planes(planes).unwrap();
    let want = n as f64 * 0.03 * 0.03 * (PI / n as f64).tan() * 0.1;
    assert_eq!(p.vertices.len(), 2 * n);
    assert_relative_eq!(p.volume(), want, max_relative = 1e-12);
    assert!((p.centroid() - DVec3::new(0.0, 0.0, 0.05)).length() < 1e-12);
}
