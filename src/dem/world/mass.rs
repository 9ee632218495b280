//! Mass properties of a rigid clump: the union of a set of spheres ("pebbles") of one
//! density, with overlapping regions counted once.
//!
//! Notation: ρ density, V volume, x_G centroid, I the inertia tensor about x_G in world
//! axes, `I_ij = ρ ∫ (|r|² δ_ij − r_i r_j) dV` with `r = x − x_G` (pfc-psc.md §4).
//!
//! Method. Write the union's indicator as `Σ_k 1_k − e(x)` where `1_k` is sphere k's
//! indicator and `e(x) = max(n(x) − 1, 0)`, `n(x)` the number of spheres containing x.
//! The sphere terms are exact (closed forms below); only the excess `e`, which is
//! non-zero only inside pairwise overlaps, is integrated numerically, by PFC's recursive
//! octree (Itasca, PFC 5 manual, "clump calculate"): cells wholly inside every sphere
//! they touch carry a constant `e` and are counted exactly, with their own cube second
//! moment, cells touching at most one sphere carry `e = 0` and are dropped, other cells
//! are split into eight until a depth limit, where the leaf takes `e` at its centre.
//! The depth limit is raised one level at a time until the union volume changes by less
//! than `rel_tol / 4` of itself (or a cell budget is hit). Because only the overlap
//! lenses are integrated, the error is a fraction of the overlap volume, not of the
//! whole clump. Without any overlap the result is exact.

use glam::{DMat3, DQuat, DVec3};

/// Mass properties of a clump.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassProperties {
    /// Mass ρV, kg.
    pub mass: f64,
    /// Volume of the union, m³.
    pub volume: f64,
    /// Centroid (volume-weighted), m.
    pub centroid: DVec3,
    /// Inertia tensor about the centroid, world axes, kg·m².
    pub inertia: DMat3,
}

/// Zeroth, first and second volume moments: `V = ∫dV`, `m1 = ∫x dV`, `m2 = ∫x xᵀ dV`,
/// all about the reference point `o` (x measured from `o`).
#[derive(Clone, Copy, Debug)]
struct Moments {
    v: f64,
    m1: DVec3,
    m2: DMat3,
}

impl Moments {
    const ZERO: Moments = Moments {
        v: 0.0,
        m1: DVec3::ZERO,
        m2: DMat3::ZERO,
    };

    /// Add `w` times a solid whose own second moment about its centre `c` is
    /// `k · I` per unit volume (sphere: k = r²/5; cube of side s: k = s²/12), volume
    /// `v`: `∫x xᵀ = v (c cᵀ + k I)` (parallel-axis / Steiner theorem).
    fn add_isotropic(&mut self, w: f64, v: f64, c: DVec3, k: f64) {
        let wv = w * v;
        self.v += wv;
        self.m1 += wv * c;
        self.m2 += wv * (outer(c, c) + DMat3::from_diagonal(DVec3::splat(k)));
    }
}

fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

/// Mass properties of the union of spheres `centres[k]`, `radii[k]` of uniform
/// `density`.
///
/// Maths: for one sphere `V = 4πr³/3`, `∫(x−c)(x−c)ᵀ dV = V r²/5 · I`; moments of
/// disjoint (or merely touching) spheres add exactly, and about the centroid
/// `S = ∫x xᵀ − V x_G x_Gᵀ`, `I = ρ (tr(S) 1 − S)`. Overlaps are removed by the
/// octree integration of the excess multiplicity described in the module docs
/// (PFC's `clump calculate` subdivision, applied to the overlap only), converged to
/// `rel_tol` on the volume (`rel_tol` ≤ 0 means 1e-4). Deterministic: fixed
/// traversal order, no randomness.
///
/// Panics if `centres` and `radii` differ in length or a radius is not positive.
pub fn mass_properties(
    centres: &[DVec3],
    radii: &[f64],
    density: f64,
    rel_tol: f64,
) -> MassProperties {
    assert_eq!(centres.len(), radii.len(), "one radius per centre");
    assert!(radii.iter().all(|&r| r > 0.0), "radii must be positive");
    if centres.is_empty() {
        return MassProperties {
            mass: 0.0,
            volume: 0.0,
            centroid: DVec3::ZERO,
            inertia: DMat3::ZERO,
        };
    }
    let rel_tol = if rel_tol > 0.0 { rel_tol } else { 1e-4 };
    // Moments about the first centre, to keep the subtraction V x_G x_Gᵀ well scaled.
    let o = centres[0];
    let mut sum = Moments::ZERO;
    for (&c, &r) in centres.iter().zip(radii) {
        let v = 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
        sum.add_isotropic(1.0, v, c - o, r * r / 5.0);
    }
    let lenses = Lenses::of(centres, radii);
    let total = if lenses.lo.x.is_finite() {
        lenses.remove_excess(sum, centres, radii, o, rel_tol)
    } else {
        sum
    };

    let v = total.v;
    let g = total.m1 / v;
    let s = total.m2 - v * outer(g, g);
    let tr = s.x_axis.x + s.y_axis.y + s.z_axis.z;
    let inertia = density * (DMat3::from_diagonal(DVec3::splat(tr)) - s);
    MassProperties {
        mass: density * v,
        volume: v,
        centroid: o + g,
        inertia,
    }
}

/// The overlapping pairs of a set of spheres: the bounding box `lo..hi` of their
/// lenses (empty, `lo` infinite, without any overlap), which spheres take part and
/// the smallest radius among them.
struct Lenses {
    lo: DVec3,
    hi: DVec3,
    involved: Vec<bool>,
    r_min: f64,
}

impl Lenses {
    /// The lenses of every overlapping pair of spheres `centres[k]`, `radii[k]`.
    fn of(centres: &[DVec3], radii: &[f64]) -> Lenses {
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        let mut involved = vec![false; centres.len()];
        let mut r_min_inv = f64::INFINITY;
        for i in 0..centres.len() {
            for j in i + 1..centres.len() {
                let dist = (centres[i] - centres[j]).length();
                if dist < radii[i] + radii[j] {
                    let (ai, bi) = (centres[i] - radii[i], centres[i] + radii[i]);
                    let (aj, bj) = (centres[j] - radii[j], centres[j] + radii[j]);
                    lo = lo.min(ai.max(aj));
                    hi = hi.max(bi.min(bj));
                    involved[i] = true;
                    involved[j] = true;
                    r_min_inv = r_min_inv.min(radii[i]).min(radii[j]);
                }
            }
        }
        Lenses {
            lo,
            hi,
            involved,
            r_min: r_min_inv,
        }
    }

    /// The moments `sum` of the separate spheres less the octree integral of the
    /// excess multiplicity over these lenses (moments about `o`), the depth limit
    /// raised until the volume changes by at most `rel_tol / 4` of itself (at most
    /// eight levels, or until 2 000 000 cells).
    fn remove_excess(
        &self,
        sum: Moments,
        centres: &[DVec3],
        radii: &[f64],
        o: DVec3,
        rel_tol: f64,
    ) -> Moments {
        let (lo, hi) = (self.lo, self.hi);
        let cands: Vec<usize> = (0..centres.len()).filter(|&k| self.involved[k]).collect();
        let rel: Vec<DVec3> = centres.iter().map(|&c| c - o).collect();
        let centre = 0.5 * (lo + hi) - o;
        let half = 0.5 * (hi - lo).max_element();
        // Start with leaves about r_min/8 wide, then refine.
        let mut depth = 1;
        while half * 2.0 / (1u64 << depth) as f64 > self.r_min / 8.0 && depth < 30 {
            depth += 1;
        }
        let mut prev: Option<Moments> = None;
        let mut result = sum;
        for _ in 0..8 {
            let mut ex = Moments::ZERO;
            let mut cells = 0usize;
            excess(
                &rel, radii, &cands, centre, half, depth, &mut ex, &mut cells,
            );
            let m = Moments {
                v: sum.v - ex.v,
                m1: sum.m1 - ex.m1,
                m2: sum.m2 - ex.m2,
            };
            result = m;
            if let Some(p) = prev
                && (m.v - p.v).abs() <= 0.25 * rel_tol * m.v
            {
                break;
            }
            if cells > 2_000_000 {
                break;
            }
            prev = Some(m);
            depth += 1;
        }
        result
    }
}

/// Octree integration of the excess multiplicity `e = max(n − 1, 0)` over the cube of
/// centre `c`, half-width `h`, given the spheres `cands` that may touch it. Counts
/// leaves and inside cells in `cells`.
#[allow(clippy::too_many_arguments)]
fn excess(
    centres: &[DVec3],
    radii: &[f64],
    cands: &[usize],
    c: DVec3,
    h: f64,
    depth: u32,
    out: &mut Moments,
    cells: &mut usize,
) {
    let mut touching: Vec<usize> = Vec::with_capacity(cands.len());
    let mut inside = 0usize;
    for &k in cands {
        let d = (centres[k] - c).abs();
        let r2 = radii[k] * radii[k];
        // Nearest point of the cube to the sphere centre.
        let near = (d - DVec3::splat(h)).max(DVec3::ZERO);
        if near.length_squared() >= r2 {
            continue;
        }
        touching.push(k);
        let far = d + DVec3::splat(h);
        if far.length_squared() <= r2 {
            inside += 1;
        }
    }
    if touching.len() <= 1 {
        return;
    }
    let side = 2.0 * h;
    let vol = side * side * side;
    if inside == touching.len() {
        *cells += 1;
        out.add_isotropic((inside - 1) as f64, vol, c, side * side / 12.0);
        return;
    }
    if depth == 0 {
        *cells += 1;
        let n = touching
            .iter()
            .filter(|&&k| (centres[k] - c).length_squared() <= radii[k] * radii[k])
            .count();
        if n > 1 {
            out.add_isotropic((n - 1) as f64, vol, c, side * side / 12.0);
        }
        return;
    }
    let q = 0.5 * h;
    for oct in 0..8u32 {
        let s = DVec3::new(
            if oct & 1 == 0 { -q } else { q },
            if oct & 2 == 0 { -q } else { q },
            if oct & 4 == 0 { -q } else { q },
        );
        excess(centres, radii, &touching, c + s, q, depth - 1, out, cells);
    }
}

/// Principal moments (ascending) and the body→world rotation of a symmetric inertia
/// tensor.
///
/// Maths: `I = R diag(λ) Rᵀ` with R orthogonal, found by the cyclic Jacobi eigenvalue
/// method (Golub & Van Loan, *Matrix Computations*, §8.5): plane rotations annihilate
/// each off-diagonal entry in turn until the off-diagonal norm is below 1e-15 of the
/// Frobenius norm. Columns of R are the principal axes, sorted so λ₁ ≤ λ₂ ≤ λ₃; each of
/// the first two columns is signed so its largest-magnitude component is positive and
/// the third is their cross product, so det R = +1 (right-handed) and the choice is
/// deterministic. The quaternion is `DQuat::from_mat3(R)`, normalised.
pub fn principal_axes(inertia: DMat3) -> (DVec3, DQuat) {
    // Symmetrise (the lower and upper triangles should agree already).
    let mut a = [[0.0f64; 3]; 3];
    for (i, row) in a.iter_mut().enumerate() {
        for (j, e) in row.iter_mut().enumerate() {
            *e = 0.5 * (inertia.col(j)[i] + inertia.col(i)[j]);
        }
    }
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let frob: f64 = a.iter().flatten().map(|x| x * x).sum::<f64>().sqrt();
    for _sweep in 0..50 {
        let off = (a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2]).sqrt();
        if off <= 1e-15 * frob || frob == 0.0 {
            break;
        }
        for (p, q) in [(0usize, 1usize), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            // Rotation angle: tan 2φ = 2 a_pq / (a_qq − a_pp); t = tan φ, the smaller root.
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let cs = 1.0 / (t * t + 1.0).sqrt();
            let sn = t * cs;
            // A ← Jᵀ A J, V ← V J with J the rotation in the (p, q) plane.
            for row in a.iter_mut() {
                let akp = row[p];
                let akq = row[q];
                row[p] = cs * akp - sn * akq;
                row[q] = sn * akp + cs * akq;
            }
            let (rp, rq) = (a[p], a[q]);
            a[p] = std::array::from_fn(|k| cs * rp[k] - sn * rq[k]);
            a[q] = std::array::from_fn(|k| sn * rp[k] + cs * rq[k]);
            for row in v.iter_mut() {
                let vp = row[p];
                let vq = row[q];
                row[p] = cs * vp - sn * vq;
                row[q] = sn * vp + cs * vq;
            }
        }
    }
    let mut idx = [0usize, 1, 2];
    idx.sort_by(|&i, &j| a[i][i].total_cmp(&a[j][j]));
    let moments = DVec3::new(a[idx[0]][idx[0]], a[idx[1]][idx[1]], a[idx[2]][idx[2]]);
    let col = |k: usize| DVec3::new(v[0][k], v[1][k], v[2][k]);
    let fix_sign = |c: DVec3| {
        let m = if c.x.abs() >= c.y.abs() && c.x.abs() >= c.z.abs() {
            c.x
        } else if c.y.abs() >= c.z.abs() {
            c.y
        } else {
            c.z
        };
        if m < 0.0 { -c } else { c }
    };
    let e1 = fix_sign(col(idx[0])).normalize();
    let e2 = fix_sign(col(idx[1]));
    let e2 = (e2 - e1 * e1.dot(e2)).normalize();
    let e3 = e1.cross(e2);
    let q = DQuat::from_mat3(&DMat3::from_cols(e1, e2, e3)).normalize();
    (moments, q)
}
