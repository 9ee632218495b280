//! The centre joint and the waste-rock layout of a cylinder specimen (radius R, height
//! H, axis z, base at z = 0).
//!
//! Rocks are Voronoi cells of seeded points on each side of the joint, clipped to the
//! specimen, with every shared face pulled back by half a per-pair gap drawn from
//! U[gap_min, gap_max], so the gap across each shared face is exactly that draw (the
//! issue's "Voronoi cells of seeded points inside each half of the specimen, each shrunk
//! by half the gap"). Everything is deterministic: the project's [`Rng`], sorted
//! orders, no hash maps, only `+ − × ÷ √` and `libm` trigonometry.

use super::polyhedron::{ConvexPolyhedron, Plane};
use crate::rng::Rng;
use glam::DVec3;
use std::collections::{BTreeMap, BTreeSet};
use std::f64::consts::PI;

/// The centre joint: a plane through `centre` at `angle_from_axis_rad` θ from the
/// specimen axis (θ = 0 a vertical joint containing the axis, θ = 90° a horizontal
/// one), so its unit normal makes 90° − θ with the axis; a slab of cement-tailings of
/// `thickness` t centred on it, covering a fraction `penetration` p ∈ (0, 1] of the
/// joint's trace across the specimen.
///
/// Penetration convention (ours; the paper only says the joint "penetrates through most
/// part of" the specimen): along the in-plane dip direction `e_u` (the axis projected on
/// the plane, pointing up), the trace spans `u ∈ [−L/2, L/2]` about the centre with
/// `L/2 = min(R / sin θ, H / (2 cos θ))`; the slab covers `u ≤ −L/2 + pL`, i.e. it enters
/// from the lower end and stops short of the upper one. Beyond it rocks of the two
/// sides meet across the joint plane with only a normal gap.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct JointGeometry {
    /// A point of the joint plane (the specimen centre).
    pub centre: DVec3,
    /// Unit normal, pointing to side +1.
    pub normal: DVec3,
    /// θ, the joint's angle from the specimen axis, rad.
    pub angle_from_axis_rad: f64,
    /// Slab thickness t, m.
    pub thickness: f64,
    /// Fraction p of the trace the slab covers, (0, 1].
    pub penetration: f64,
}

impl JointGeometry {
    /// The joint at θ from the axis, its normal's horizontal part pointing at azimuth φ:
    /// `n = (cos θ cos φ, cos θ sin φ, sin θ)`, so `n·z = sin θ = cos(90° − θ)`.
    pub fn new(
        centre: DVec3,
        angle_from_axis_rad: f64,
        azimuth_rad: f64,
        thickness: f64,
        penetration: f64,
    ) -> JointGeometry {
        let (st, ct) = (
            libm::sin(angle_from_axis_rad),
            libm::cos(angle_from_axis_rad),
        );
        let (sp, cp) = (libm::sin(azimuth_rad), libm::cos(azimuth_rad));
        JointGeometry {
            centre,
            normal: DVec3::new(ct * cp, ct * sp, st),
            angle_from_axis_rad,
            thickness,
            penetration,
        }
    }

    /// Angle between a plane with normal `n` and the z axis, rad:
    /// `θ = atan2(|n_z|, √(n_x² + n_y²))` (90° minus the normal's angle to the axis; the
    /// atan2 form keeps full precision at every angle).
    pub fn angle_from_axis_of(n: DVec3) -> f64 {
        libm::atan2(n.z.abs(), (n.x * n.x + n.y * n.y).sqrt())
    }

    /// θ measured back from [`Self::normal`].
    pub fn measured_angle_from_axis(&self) -> f64 {
        Self::angle_from_axis_of(self.normal)
    }

    /// Signed distance from the joint plane, positive on side +1: `n·(x − c)`.
    pub fn signed_distance(&self, x: DVec3) -> f64 {
        self.normal.dot(x - self.centre)
    }

    /// Side of the joint plane: +1, −1, or 0 exactly on it.
    pub fn side(&self, x: DVec3) -> i8 {
        let s = self.signed_distance(x);
        if s > 0.0 {
            1
        } else if s < 0.0 {
            -1
        } else {
            0
        }
    }

    /// In-plane dip direction `e_u = normalize(z − (z·n) n)` (horizontal if the joint is).
    pub fn dip_direction(&self) -> DVec3 {
        let e = DVec3::Z - self.normal.z * self.normal;
        if e.length_squared() > 1e-24 {
            e.normalize()
        } else {
            self.normal.any_orthonormal_vector()
        }
    }

    /// Half-length of the trace along `e_u` for a joint through the centre of a
    /// cylinder of `radius`, `height`: `min(R / sin θ, H / (2 cos θ))` with θ measured
    /// back from the normal.
    pub fn trace_half_length(&self, radius: f64, height: f64) -> f64 {
        let th = self.measured_angle_from_axis();
        (radius / libm::sin(th)).min(height / (2.0 * libm::cos(th)))
    }

    /// `u` where the slab stops: `−L/2 + pL`.
    pub fn slab_end(&self, radius: f64, height: f64) -> f64 {
        let l = 2.0 * self.trace_half_length(radius, height);
        -0.5 * l + self.penetration * l
    }

    /// Whether `x` is in the joint slab: `|n·(x − c)| ≤ t/2` and `e_u·(x − c) ≤ u_end`.
    pub fn in_slab(&self, x: DVec3, radius: f64, height: f64) -> bool {
        self.signed_distance(x).abs() <= 0.5 * self.thickness
            && self.dip_direction().dot(x - self.centre) <= self.slab_end(radius, height)
    }
}

/// What to lay out.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RockLayoutSpec {
    /// Cylinder radius R, m.
    pub radius: f64,
    /// Cylinder height H, m.
    pub height: f64,
    /// The centre joint.
    pub joint: JointGeometry,
    /// Smallest gap between neighbouring rocks, m.
    pub gap_min: f64,
    /// Largest gap between neighbouring rocks, m.
    pub gap_max: f64,
    /// Starting guess of the rock's equivalent (equal-volume sphere) diameter, m: the
    /// cell size is then searched so that the fraction reaches its target (see
    /// [`layout_rocks`]); the size reached is [`LayoutStats::mean_equivalent_diameter`].
    pub rock_size: f64,
    /// Rock volume over cylinder volume aimed at (0: no rocks).
    pub rock_volume_fraction_target: f64,
    /// Seed of the layout.
    pub seed: u64,
    /// Clearance kept between rocks and the curved wall and the platens, m.
    pub wall_margin: f64,
    /// Number of tangent planes approximating the curved wall (≥ 8).
    pub wall_planes: usize,
    /// Slivers smaller than this fraction of the nominal rock volume `π (d − ḡ)³/6` (d
    /// the cell diameter) are not made rocks (their few balls stay cement).
    pub min_rock_volume_ratio: f64,
}

impl RockLayoutSpec {
    /// The paper's φ75 × 150 mm specimen with 5-10 mm rock gaps at joint angle θ (deg,
    /// from the axis): Type-I 45°, Type-II 65°. Our choices where the paper is silent:
    /// joint slab 8 mm thick and penetrating 80 % of the trace, rocks of 20 mm
    /// equivalent diameter as the search's start, a 2.5 mm wall clearance, target rock
    /// fraction 0.30.
    pub fn paper(angle_from_axis_deg: f64, seed: u64) -> RockLayoutSpec {
        let (radius, height) = (0.0375, 0.15);
        RockLayoutSpec {
            radius,
            height,
            joint: JointGeometry::new(
                DVec3::new(0.0, 0.0, 0.5 * height),
                angle_from_axis_deg.to_radians(),
                0.0,
                0.008,
                0.8,
            ),
            gap_min: 0.005,
            gap_max: 0.010,
            rock_size: 0.020,
            rock_volume_fraction_target: 0.30,
            seed,
            wall_margin: 0.0025,
            wall_planes: 32,
            min_rock_volume_ratio: 0.15,
        }
    }
}

/// One rock.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Rock {
    /// Index in [`RockLayout::rocks`].
    pub id: u32,
    /// Side of the joint, ±1.
    pub side: i8,
    /// Index of its Voronoi seed in [`RockLayout::seeds`].
    pub seed_index: usize,
    /// The rock's shape.
    pub poly: ConvexPolyhedron,
    /// `(neighbour seed index, index in poly.planes)` of its bisector planes.
    pub bisectors: Vec<(usize, usize)>,
}

/// Figures of a layout.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LayoutStats {
    /// Seeds on sides −1 and +1.
    pub seeds_per_side: [usize; 2],
    /// Volume of the clipping region (polygonal prism between the inset platens).
    pub region_volume: f64,
    /// Σ volumes of the unshrunk Voronoi cells (equals `region_volume` if they tile).
    pub tiled_volume: f64,
    /// π R² H.
    pub cylinder_volume: f64,
    /// Σ rock volumes after shrinking.
    pub rock_volume: f64,
    /// `rock_volume / cylinder_volume`.
    pub volume_fraction: f64,
    /// Equivalent diameter `d` of a Voronoi cell the search settled on, m
    /// (`V_c = π d³/6`).
    pub cell_diameter: f64,
    /// Layouts tried by the cell-size search.
    pub search_layouts: usize,
    /// Cells not made rocks: slivers below the minimum volume (or empty after shrinking).
    pub dropped_small: usize,
    /// Rocks bordering the joint slab.
    pub slab_rocks: usize,
    /// Mean equivalent diameter of the rocks, m.
    pub mean_equivalent_diameter: f64,
}

/// A rock layout.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RockLayout {
    /// The rocks, ids 0..n.
    pub rocks: Vec<Rock>,
    /// `(rock a, rock b, gap)` for rocks whose unshrunk cells share a face (a < b).
    pub pair_gaps: Vec<(usize, usize, f64)>,
    /// All Voronoi seeds and their sides.
    pub seeds: Vec<(DVec3, i8)>,
    /// Volume of each unshrunk Voronoi cell, per seed.
    pub unshrunk_volumes: Vec<f64>,
    /// Figures.
    pub stats: LayoutStats,
}

/// The clipping planes shared by every cell: `wall_planes` tangent planes at distance
/// `(R − margin) cos(π/N)` (so the polygon's corners lie on radius R − margin, inside
/// the cylinder) and the platens inset by the margin.
fn boundary_planes(spec: &RockLayoutSpec) -> Vec<Plane> {
    let n = spec.wall_planes.max(8);
    let r_t = (spec.radius - spec.wall_margin) * libm::cos(PI / n as f64);
    let mut planes: Vec<Plane> = (0..n)
        .map(|k| {
            let phi = 2.0 * PI * k as f64 / n as f64;
            Plane {
                n: DVec3::new(libm::cos(phi), libm::sin(phi), 0.0),
                d: r_t,
            }
        })
        .collect();
    planes.push(Plane {
        n: -DVec3::Z,
        d: -spec.wall_margin,
    });
    planes.push(Plane {
        n: DVec3::Z,
        d: spec.height - spec.wall_margin,
    });
    planes
}

/// Half-space of side `s` of the joint plane, moved into the side by `offset`:
/// `s n·(x − c) ≥ offset`, written `(−s n)·x ≤ −s n·c − offset`.
fn side_plane(joint: &JointGeometry, s: i8, offset: f64) -> Plane {
    let n = -(s as f64) * joint.normal;
    Plane {
        n,
        d: n.dot(joint.centre) - offset,
    }
}

/// The bisector of seeds a < b as seen from `from` (a or b): computed once from the
/// ordered pair and negated exactly for b, so the two cells' planes coincide bitwise.
fn bisector(seeds: &[(DVec3, i8)], a: usize, b: usize, from: usize) -> Plane {
    let (lo, hi) = (a.min(b), a.max(b));
    let n = (seeds[hi].0 - seeds[lo].0).normalize();
    let d = n.dot(0.5 * (seeds[lo].0 + seeds[hi].0));
    if from == lo {
        Plane { n, d }
    } else {
        Plane { n: -n, d: -d }
    }
}

/// A shrunk cell and its `(neighbour seed, plane index)` bisectors.
type ShrunkCell = (ConvexPolyhedron, Vec<(usize, usize)>);

/// Lay out the rocks: the cell size is searched so that the rock volume fraction
/// reaches its target with every cell made a rock (no rock is dropped to reach a
/// fraction, so no cement pocket a rock wide is left; issue 12 point 7).
///
/// The fraction of a tiling with gaps grows with the cell size d (a cell of size d
/// loses a layer of about ḡ/2 per shared face: roughly `(1 − ḡ/d)³`). Starting from
/// `d₀ = rock_size + ḡ`, d is multiplied or divided by 1.25 until the fraction is
/// bracketed (at most 8 times), then bisected 10 times; the layout whose fraction is
/// closest to the target is kept (the seed count is an integer, so the fraction is a
/// step function of d and is met to within about one rock's share). Every trial starts
/// the generator from the same seed, so the result is deterministic. A target of 0
/// gives no rocks.
pub fn layout_rocks(spec: &RockLayoutSpec) -> RockLayout {
    layout_rocks_measured(spec, |l| l.stats.volume_fraction)
}

/// [`layout_rocks`] with the fraction measured by `fraction` (genesis measures it from
/// the carved balls: rock-ball volume over all ball volume).
pub fn layout_rocks_measured(
    spec: &RockLayoutSpec,
    mut fraction: impl FnMut(&RockLayout) -> f64,
) -> RockLayout {
    let g_mean = 0.5 * (spec.gap_min + spec.gap_max);
    let target = spec.rock_volume_fraction_target;
    if target <= 0.0 {
        let mut l = layout_with_cell(spec, spec.rock_size + g_mean);
        l.rocks.clear();
        l.pair_gaps.clear();
        l.stats.rock_volume = 0.0;
        l.stats.volume_fraction = 0.0;
        l.stats.mean_equivalent_diameter = 0.0;
        l.stats.search_layouts = 1;
        return l;
    }
    let mut tried = 0usize;
    let mut best: Option<(RockLayout, f64)> = None;
    let mut eval = |d: f64, best: &mut Option<(RockLayout, f64)>| -> f64 {
        tried += 1;
        let l = layout_with_cell(spec, d);
        let f = fraction(&l);
        let better = best
            .as_ref()
            .is_none_or(|(_, fb)| (f - target).abs() < (fb - target).abs());
        if better {
            *best = Some((l, f));
        }
        f
    };
    let d0 = spec.rock_size + g_mean;
    let f0 = eval(d0, &mut best);
    let (mut lo, mut hi) = (d0, d0);
    if f0 < target {
        for _ in 0..8 {
            lo = hi;
            hi *= 1.25;
            if eval(hi, &mut best) >= target {
                break;
            }
        }
    } else {
        for _ in 0..8 {
            hi = lo;
            lo /= 1.25;
            if eval(lo, &mut best) <= target {
                break;
            }
        }
    }
    for _ in 0..10 {
        let mid = 0.5 * (lo + hi);
        if eval(mid, &mut best) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let (mut l, _) = best.expect("at least one layout was tried");
    l.stats.search_layouts = tried;
    l
}

/// One layout with Voronoi cells of equivalent diameter `d_cell` (`V_c = π d³/6`).
///
/// Steps: (1) per side, `n_s = round(V_s / V_c)` seeds placed uniformly in the side's
/// part of the inscribed cylinder by rejection with a minimum spacing `0.75 V_c^{1/3}`
/// (eased by 3 % after every 1000 failed tries) so cells are not slivers; (2) each
/// seed's same-side neighbours: grow the nearest-first list until it holds every seed
/// closer than `2ρ + 2 gap_max`, ρ the cell's farthest vertex from its seed (a farther
/// seed's bisector cannot cut the cell, and the cell stays ≥ gap_max from it), then
/// make the relation symmetric; (3) the cell = boundary planes ∩ the side's half-space
/// ∩ bisectors; (4) one gap `g_ab ~ U[gap_min, gap_max]` per neighbour pair (a < b, in
/// order), each bisector moved in by `g_ab / 2` on both sides; the joint plane moved
/// in by t/2 for cells meeting the slab, by `g_a / 2` (a per-cell draw) otherwise, so
/// gaps across the joint beyond the slab lie in [gap_min, gap_max] too; (5) slivers
/// smaller than `min_rock_volume_ratio · π (d − ḡ)³/6` are not made rocks (a cell cut
/// by the curved wall or the joint into a wedge of a few balls would be a rigid body of
/// two or three pebbles; they stay cement).
fn layout_with_cell(spec: &RockLayoutSpec, d_cell: f64) -> RockLayout {
    assert!(spec.radius > spec.wall_margin && spec.height > 2.0 * spec.wall_margin);
    assert!(0.0 < spec.gap_min && spec.gap_min <= spec.gap_max);
    assert!(spec.joint.penetration > 0.0 && spec.joint.penetration <= 1.0);
    let mut rng = Rng::new(spec.seed);
    let boundary = boundary_planes(spec);
    let g_mean = 0.5 * (spec.gap_min + spec.gap_max);
    let v_cell = PI / 6.0 * d_cell.powi(3);
    let r_in = (spec.radius - spec.wall_margin) * libm::cos(PI / boundary.len() as f64);
    let r_in = r_in.min(spec.radius - spec.wall_margin);

    let mut stats = LayoutStats {
        cylinder_volume: PI * spec.radius * spec.radius * spec.height,
        ..LayoutStats::default()
    };
    let seeds = place_seeds(spec, &boundary, v_cell, r_in, &mut rng, &mut stats);
    let tiling = Tiling {
        spec,
        boundary,
        seeds,
    };
    let nbrs = tiling.neighbours();
    let gaps = draw_gaps(spec, &nbrs, &mut rng);
    let cells = tiling.shrink_cells(&nbrs, &gaps, &mut stats);
    stats.tiled_volume = cells.unshrunk_volumes.iter().sum();

    // (5) slivers.
    let v_small = spec.min_rock_volume_ratio * PI / 6.0 * (d_cell - g_mean).max(0.0).powi(3);
    let keep: Vec<Option<f64>> = cells
        .shrunk
        .iter()
        .map(|c| {
            c.as_ref()
                .map(|(p, _)| p.volume())
                .filter(|&v| v >= v_small)
        })
        .collect();
    stats.dropped_small = keep.iter().filter(|k| k.is_none()).count();
    stats.cell_diameter = d_cell;
    make_rocks(tiling.seeds, cells, &keep, &gaps.pair, stats)
}

/// (1) Seeds: per side, `n_s = round(V_s / V_c)` placed uniformly in the side's part of
/// the inscribed cylinder (radius `r_in`) by rejection with a minimum spacing, eased by
/// 3 % after every 1000 failed tries. Records the side volumes and seed counts.
fn place_seeds(
    spec: &RockLayoutSpec,
    boundary: &[Plane],
    v_cell: f64,
    r_in: f64,
    rng: &mut Rng,
    stats: &mut LayoutStats,
) -> Vec<(DVec3, i8)> {
    let joint = &spec.joint;
    let mut seeds: Vec<(DVec3, i8)> = Vec::new();
    for (si, s) in [-1i8, 1].into_iter().enumerate() {
        let mut region = boundary.to_vec();
        region.push(side_plane(joint, s, 0.0));
        let v_s = ConvexPolyhedron::from_planes(region).map_or(0.0, |p| p.volume());
        stats.region_volume += v_s;
        let n_s = ((v_s / v_cell).round() as usize).max(1);
        let mut dmin = 0.75 * libm::cbrt(v_cell);
        let start = seeds.len();
        let mut fails = 0;
        while seeds.len() - start < n_s {
            let x = DVec3::new(
                rng.uniform_in(-r_in, r_in),
                rng.uniform_in(-r_in, r_in),
                rng.uniform_in(spec.wall_margin, spec.height - spec.wall_margin),
            );
            let ok = x.x * x.x + x.y * x.y < r_in * r_in
                && joint.side(x) == s
                && seeds[start..]
                    .iter()
                    .all(|(y, _)| (*y - x).length_squared() >= dmin * dmin);
            if ok {
                seeds.push((x, s));
                fails = 0;
            } else {
                fails += 1;
                if fails >= 1000 {
                    dmin *= 0.97;
                    fails = 0;
                }
            }
        }
        stats.seeds_per_side[si] = n_s;
    }
    seeds
}

/// The seeds of one layout and what their cells are cut by.
struct Tiling<'a> {
    spec: &'a RockLayoutSpec,
    boundary: Vec<Plane>,
    seeds: Vec<(DVec3, i8)>,
}

/// The gap draws of one layout: one per neighbour pair `(a, b)`, `a < b`, and one per
/// cell for the joint.
struct GapDraws {
    pair: BTreeMap<(usize, usize), f64>,
    cell: Vec<f64>,
}

/// The cells of one layout before the sliver test.
struct Cells {
    /// Volume of each cell before shrinking (0 for an empty cell).
    unshrunk_volumes: Vec<f64>,
    /// Neighbour pairs `(a, b)`, `a < b`, whose unshrunk cells share a face.
    shared: BTreeSet<(usize, usize)>,
    /// Each shrunk cell with its bisector faces, if not empty.
    shrunk: Vec<Option<ShrunkCell>>,
}

/// (4) Gap draws: pairs in (a, b) order, then one per cell for the joint.
fn draw_gaps(spec: &RockLayoutSpec, nbrs: &[BTreeSet<usize>], rng: &mut Rng) -> GapDraws {
    let mut pair_gap: BTreeMap<(usize, usize), f64> = BTreeMap::new();
    for (a, set) in nbrs.iter().enumerate() {
        for &b in set.range(a + 1..) {
            pair_gap.insert((a, b), rng.uniform_in(spec.gap_min, spec.gap_max));
        }
    }
    let cell_gap: Vec<f64> = (0..nbrs.len())
        .map(|_| rng.uniform_in(spec.gap_min, spec.gap_max))
        .collect();
    GapDraws {
        pair: pair_gap,
        cell: cell_gap,
    }
}

impl Tiling<'_> {
    /// The planes of seed `i`'s cell with neighbours `nbrs`: the boundary, its side of
    /// the joint, and the bisectors.
    fn cell_planes(&self, i: usize, nbrs: &[usize]) -> Vec<Plane> {
        let mut planes = self.boundary.clone();
        planes.push(side_plane(&self.spec.joint, self.seeds[i].1, 0.0));
        for &j in nbrs {
            planes.push(bisector(&self.seeds, i, j, i));
        }
        planes
    }

    /// (2) Each seed's same-side neighbours: the nearest-first list grown until it holds
    /// every seed closer than `2ρ + 2 gap_max`, then the relation made symmetric.
    fn neighbours(&self) -> Vec<BTreeSet<usize>> {
        let seeds = &self.seeds;
        let ns = seeds.len();
        let mut nbrs: Vec<BTreeSet<usize>> = vec![BTreeSet::new(); ns];
        for i in 0..ns {
            let mut others: Vec<(f64, usize)> = (0..ns)
                .filter(|&j| j != i && seeds[j].1 == seeds[i].1)
                .map(|j| ((seeds[j].0 - seeds[i].0).length(), j))
                .collect();
            others.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            let mut k = others.len().min(16);
            loop {
                let list: Vec<usize> = others[..k].iter().map(|o| o.1).collect();
                let rho =
                    ConvexPolyhedron::from_planes(self.cell_planes(i, &list)).map_or(0.0, |p| {
                        p.vertices
                            .iter()
                            .fold(0.0f64, |m, v| m.max((*v - seeds[i].0).length()))
                    });
                let reach = 2.0 * rho + 2.0 * self.spec.gap_max;
                let need = others.partition_point(|o| o.0 < reach);
                if need <= k {
                    break;
                }
                k = need;
            }
            for o in &others[..k] {
                nbrs[i].insert(o.1);
            }
        }
        for i in 0..ns {
            let list: Vec<usize> = nbrs[i].iter().copied().collect();
            for j in list {
                nbrs[j].insert(i);
            }
        }
        nbrs
    }

    /// (3) The cells and their shared faces, (4) each shrunk by its gaps: the bisectors
    /// by half the pair's gap, the joint plane by half the slab thickness for a cell
    /// meeting the slab (counted in `stats`), by half the cell's gap otherwise.
    fn shrink_cells(
        &self,
        nbrs: &[BTreeSet<usize>],
        gaps: &GapDraws,
        stats: &mut LayoutStats,
    ) -> Cells {
        let (spec, joint, seeds) = (self.spec, &self.spec.joint, &self.seeds);
        let ns = seeds.len();
        let e_u = joint.dip_direction();
        let u_end = joint.slab_end(spec.radius, spec.height);
        let n_fixed = self.boundary.len() + 1;
        let mut unshrunk_volumes = vec![0.0; ns];
        let mut shared: BTreeSet<(usize, usize)> = BTreeSet::new();
        let mut shrunk: Vec<Option<ShrunkCell>> = Vec::new();
        for i in 0..ns {
            let list: Vec<usize> = nbrs[i].iter().copied().collect();
            let planes = self.cell_planes(i, &list);
            let Some(cell) = ConvexPolyhedron::from_planes(planes.clone()) else {
                shrunk.push(None);
                continue;
            };
            unshrunk_volumes[i] = cell.volume();
            for (k, _) in cell.faces() {
                if k >= n_fixed {
                    let j = list[k - n_fixed];
                    shared.insert((i.min(j), i.max(j)));
                }
            }
            let s = seeds[i].1;
            let mut slab = planes.clone();
            slab.push(Plane {
                n: e_u,
                d: e_u.dot(joint.centre) + u_end,
            });
            slab.push(side_plane(joint, -s, -0.5 * joint.thickness));
            let meets_slab = ConvexPolyhedron::from_planes(slab).is_some();
            let joint_offset = if meets_slab {
                0.5 * joint.thickness
            } else {
                0.5 * gaps.cell[i]
            };
            let mut sp = planes;
            sp[n_fixed - 1] = side_plane(joint, s, joint_offset);
            for (m, &j) in list.iter().enumerate() {
                sp[n_fixed + m].d -= 0.5 * gaps.pair[&(i.min(j), i.max(j))];
            }
            let bis = list
                .iter()
                .enumerate()
                .map(|(m, &j)| (j, n_fixed + m))
                .collect();
            shrunk.push(ConvexPolyhedron::from_planes(sp).map(|p| (p, bis)));
            if meets_slab {
                stats.slab_rocks += 1;
            }
        }
        Cells {
            unshrunk_volumes,
            shared,
            shrunk,
        }
    }
}

/// The layout: a rock of every kept cell (`keep[i]` is `Some`), in seed order; the
/// gaps of the rock pairs that share a face; the rock volume, fraction and mean size.
fn make_rocks(
    seeds: Vec<(DVec3, i8)>,
    cells: Cells,
    keep: &[Option<f64>],
    pair_gap: &BTreeMap<(usize, usize), f64>,
    mut stats: LayoutStats,
) -> RockLayout {
    let ns = seeds.len();
    let mut rocks = Vec::new();
    let mut rock_of_seed = vec![usize::MAX; ns];
    for (i, c) in cells.shrunk.into_iter().enumerate() {
        if keep[i].is_none() {
            continue;
        }
        let (poly, bisectors) = c.unwrap();
        rock_of_seed[i] = rocks.len();
        rocks.push(Rock {
            id: rocks.len() as u32,
            side: seeds[i].1,
            seed_index: i,
            poly,
            bisectors,
        });
    }
    let pair_gaps = cells
        .shared
        .iter()
        .filter(|(a, b)| rock_of_seed[*a] != usize::MAX && rock_of_seed[*b] != usize::MAX)
        .map(|&(a, b)| (rock_of_seed[a], rock_of_seed[b], pair_gap[&(a, b)]))
        .collect();
    stats.rock_volume = rocks.iter().map(|r| r.poly.volume()).sum();
    stats.volume_fraction = stats.rock_volume / stats.cylinder_volume;
    stats.mean_equivalent_diameter = if rocks.is_empty() {
        0.0
    } else {
        rocks
            .iter()
            .map(|r| r.poly.equivalent_diameter())
            .sum::<f64>()
            / rocks.len() as f64
    };
    RockLayout {
        rocks,
        pair_gaps,
        seeds,
        unshrunk_volumes: cells.unshrunk_volumes,
        stats,
    }
}

/// The rock each ball belongs to: the first rock whose polyhedron contains the ball's
/// centre (PFC-style carving of a packed assembly: balls are not moved or resized, so a
/// rock's surface is the set of its balls and may poke out by up to one radius; the
/// volume of the carved balls matches the polyhedra's on average). `radii` is only
/// checked for length; `None` means cement. Rocks are disjoint, so at most one contains
/// a centre. [`trim_to_gaps`] then makes the particle gaps what the paper asks.
pub fn assign(layout: &RockLayout, positions: &[DVec3], radii: &[f64]) -> Vec<Option<u32>> {
    assert_eq!(positions.len(), radii.len(), "one radius per ball");
    let spheres = bounding_spheres(layout);
    positions
        .iter()
        .map(|&x| {
            layout
                .rocks
                .iter()
                .zip(&spheres)
                .find(|(r, (c, rad))| (x - *c).length() <= *rad && r.poly.contains(x))
                .map(|(r, _)| r.id)
        })
        .collect()
}

fn bounding_spheres(layout: &RockLayout) -> Vec<(DVec3, f64)> {
    layout
        .rocks
        .iter()
        .map(|r| {
            let c = r.poly.vertex_mean();
            let rad = r
                .poly
                .vertices
                .iter()
                .fold(0.0f64, |m, v| m.max((*v - c).length()));
            (c, rad)
        })
        .collect()
}

/// Make the carved rocks keep the paper's gaps in their particles (issue 12 point 7:
/// with centre carving alone, balls poking out of their polyhedra left particle gaps of
/// 2.4 mm between polyhedra 6.4 mm apart). Two rules, applied until neither finds a
/// ball, and each time to the ball that pokes out farthest:
///
/// * **gaps**: the surfaces of two balls of different rocks are at least `gap_min`
///   apart; of a pair closer than that, the ball whose surface lies farther outside its
///   own polyhedron (`max_violation(x) + r`; ties: the higher index) becomes cement;
/// * **joint band**: no rock ball reaches into the band, `|n·(x − c)| − r < t/2` with
///   `e_u·(x − c) ≤ u_end` (the slab of [`JointGeometry::in_slab`], widened by the
///   ball's radius).
///
/// Returns the number of balls turned to cement. Pairs are visited in index order, so
/// the result is deterministic.
#[allow(clippy::too_many_arguments)]
pub fn trim_to_gaps(
    layout: &RockLayout,
    joint: &JointGeometry,
    radius: f64,
    height: f64,
    gap_min: f64,
    positions: &[DVec3],
    radii: &[f64],
    rock_of: &mut [Option<u32>],
) -> usize {
    let poke = |i: usize, r: u32| -> f64 {
        layout.rocks[r as usize].poly.max_violation(positions[i]) + radii[i]
    };
    let e_u = joint.dip_direction();
    let u_end = joint.slab_end(radius, height);
    let mut trimmed = 0;
    for i in 0..positions.len() {
        if rock_of[i].is_some() {
            let x = positions[i] - joint.centre;
            if joint.normal.dot(x).abs() - radii[i] < 0.5 * joint.thickness && e_u.dot(x) <= u_end {
                rock_of[i] = None;
                trimmed += 1;
            }
        }
    }
    loop {
        let rock_balls: Vec<usize> = (0..positions.len())
            .filter(|&i| rock_of[i].is_some())
            .collect();
        let mut drop: Vec<usize> = Vec::new();
        for (k, &i) in rock_balls.iter().enumerate() {
            for &j in &rock_balls[k + 1..] {
                let (ri, rj) = (rock_of[i].unwrap(), rock_of[j].unwrap());
                if ri == rj {
                    continue;
                }
                let gap = (positions[j] - positions[i]).length() - radii[i] - radii[j];
                if gap < gap_min {
                    let (pi, pj) = (poke(i, ri), poke(j, rj));
                    drop.push(if pi > pj { i } else { j });
                }
            }
        }
        if drop.is_empty() {
            break;
        }
        drop.sort_unstable();
        drop.dedup();
        // Only the worst offender of each ball's conflicts needs to go: drop the
        // flagged balls one pass at a time (a flagged ball may clear another's conflict).
        for i in drop {
            if rock_of[i].is_some() {
                rock_of[i] = None;
                trimmed += 1;
            }
        }
    }
    trimmed
}

/// The gap across each shared face of [`RockLayout::pair_gaps`], measured from the
/// rocks' own planes: rock a holds `n·x ≤ d_a`, rock b `−n·x ≤ d_b` on the same
/// bisector, so the slab between them is `−(d_a + d_b)` thick.
pub fn measured_gaps(layout: &RockLayout) -> Vec<f64> {
    layout
        .pair_gaps
        .iter()
        .map(|&(a, b, _)| {
            let (ra, rb) = (&layout.rocks[a], &layout.rocks[b]);
            let pa = ra
                .bisectors
                .iter()
                .find(|(j, _)| *j == rb.seed_index)
                .expect("neighbours share a bisector")
                .1;
            let pb = rb
                .bisectors
                .iter()
                .find(|(j, _)| *j == ra.seed_index)
                .expect("neighbours share a bisector")
                .1;
            let (qa, qb) = (ra.poly.planes[pa], rb.poly.planes[pb]);
            debug_assert!(qa.n == -qb.n);
            -(qa.d + qb.d)
        })
        .collect()
}
