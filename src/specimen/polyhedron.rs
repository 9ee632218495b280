//! Convex polyhedra as intersections of half-spaces `n·x ≤ d`, with their vertices.

use glam::DVec3;

/// A half-space `n·x ≤ d` (`n` a unit normal pointing out of the solid).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Plane {
    /// Outward unit normal.
    pub n: DVec3,
    /// Offset: the plane is `n·x = d`.
    pub d: f64,
}

impl Plane {
    /// The half-space through point `p` with outward normal `n` (normalised here).
    pub fn through(n: DVec3, p: DVec3) -> Plane {
        let n = n.normalize();
        Plane { n, d: n.dot(p) }
    }

    /// Signed distance of `x` from the plane, positive outside: `n·x − d`.
    pub fn eval(&self, x: DVec3) -> f64 {
        self.n.dot(x) - self.d
    }
}

/// A bounded convex polyhedron: the intersection of its half-spaces, and the vertices
/// of that intersection.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ConvexPolyhedron {
    /// The half-spaces, in the order given (redundant ones kept: shrinking can make a
    /// redundant plane active).
    pub planes: Vec<Plane>,
    /// The vertices, in a deterministic order (plane-triple order of discovery).
    pub vertices: Vec<DVec3>,
}

impl ConvexPolyhedron {
    /// The polyhedron `∩_k {n_k·x ≤ d_k}`, or `None` if it is empty or has no interior
    /// (fewer than 4 vertices or zero volume).
    ///
    /// Maths: every vertex lies on three planes with independent normals, so candidates
    /// are the solutions of all plane triples, by Cramer's rule in vector form
    /// `x = [d₁(n₂×n₃) + d₂(n₃×n₁) + d₃(n₁×n₂)] / (n₁·(n₂×n₃))`, kept if they satisfy
    /// every half-space to a tolerance `1e-10 · L` (L the largest |d| and the spread of
    /// the candidates, at least 1e-12), and merged when closer than `1e-9 · L`. The
    /// polyhedron is assumed bounded (callers always include bounding planes).
    pub fn from_planes(planes: Vec<Plane>) -> Option<ConvexPolyhedron> {
        let scale = planes.iter().fold(1e-12f64, |m, p| m.max(p.d.abs()));
        let tol = 1e-10 * scale;
        let merge = 1e-9 * scale;
        let np = planes.len();
        let mut verts: Vec<DVec3> = Vec::new();
        for i in 0..np {
            for j in i + 1..np {
                let cij = planes[i].n.cross(planes[j].n);
                if cij.length_squared() < 1e-20 {
                    continue;
                }
                'k: for k in j + 1..np {
                    let det = planes[k].n.dot(cij);
                    if det.abs() < 1e-10 {
                        continue;
                    }
                    let x = (planes[i].d * planes[j].n.cross(planes[k].n)
                        + planes[j].d * planes[k].n.cross(planes[i].n)
                        + planes[k].d * cij)
                        / det;
                    for p in &planes {
                        if p.eval(x) > tol {
                            continue 'k;
                        }
                    }
                    if verts.iter().all(|v| (*v - x).length() > merge) {
                        verts.push(x);
                    }
                }
            }
        }
        if verts.len() < 4 {
            return None;
        }
        let poly = ConvexPolyhedron {
            planes,
            vertices: verts,
        };
        if poly.volume() <= 0.0 {
            return None;
        }
        Some(poly)
    }

    /// Tolerance used to decide that a vertex lies on a plane.
    fn on_plane_tol(&self) -> f64 {
        let scale = self.planes.iter().fold(1e-12f64, |m, p| m.max(p.d.abs()));
        1e-9 * scale
    }

    /// `max_k (n_k·x − d_k)`: negative inside (then it is minus the distance to the
    /// boundary, exact for a convex body), positive outside (then a lower bound of the
    /// distance to the body).
    pub fn max_violation(&self, x: DVec3) -> f64 {
        self.planes
            .iter()
            .fold(f64::NEG_INFINITY, |m, p| m.max(p.eval(x)))
    }

    /// Alias of [`Self::max_violation`]: a lower bound of the signed distance (exact
    /// inside).
    pub fn signed_distance_lower_bound(&self, x: DVec3) -> f64 {
        self.max_violation(x)
    }

    /// Whether `x` is in the closed polyhedron.
    pub fn contains(&self, x: DVec3) -> bool {
        self.max_violation(x) <= 0.0
    }

    /// Mean of the vertices: an interior point (not the centroid).
    pub fn vertex_mean(&self) -> DVec3 {
        self.vertices.iter().sum::<DVec3>() / self.vertices.len() as f64
    }

    /// The faces: for each plane carrying at least three vertices, `(plane index,
    /// vertices ordered counter-clockwise seen from outside)`.
    ///
    /// Maths: a face's vertices are those within tolerance of its plane; they are
    /// ordered by the angle `atan2(v·e₂, v·e₁)` of `v − c` (c their mean) in an
    /// orthonormal basis (e₁, e₂) of the plane with e₁ × e₂ = n.
    pub fn faces(&self) -> Vec<(usize, Vec<DVec3>)> {
        let tol = self.on_plane_tol();
        let mut out = Vec::new();
        for (k, p) in self.planes.iter().enumerate() {
            let on: Vec<DVec3> = self
                .vertices
                .iter()
                .copied()
                .filter(|v| p.eval(*v).abs() <= tol)
                .collect();
            if on.len() < 3 {
                continue;
            }
            let c = on.iter().sum::<DVec3>() / on.len() as f64;
            let e1 = p.n.any_orthonormal_vector();
            let e2 = p.n.cross(e1);
            let mut keyed: Vec<(f64, DVec3)> = on
                .into_iter()
                .map(|v| (libm::atan2((v - c).dot(e2), (v - c).dot(e1)), v))
                .collect();
            keyed.sort_by(|a, b| a.0.total_cmp(&b.0));
            out.push((k, keyed.into_iter().map(|(_, v)| v).collect()));
        }
        out
    }

    /// Volume and centroid by decomposing into tetrahedra `(o, c_f, v_i, v_{i+1})`, `o`
    /// the vertex mean and `c_f` each face's vertex mean (`V_t = |(a−o)·((b−o)×(c−o))|/6`,
    /// centroid the mean of the four corners; Σ V_t c_t / Σ V_t).
    fn volume_centroid(&self) -> (f64, DVec3) {
        let o = self.vertex_mean();
        let mut vol = 0.0;
        let mut m1 = DVec3::ZERO;
        for (_, f) in self.faces() {
            let cf = f.iter().sum::<DVec3>() / f.len() as f64;
            for i in 0..f.len() {
                let a = f[i];
                let b = f[(i + 1) % f.len()];
                let v = ((cf - o).dot((a - o).cross(b - o))).abs() / 6.0;
                vol += v;
                m1 += v * (o + cf + a + b) / 4.0;
            }
        }
        if vol > 0.0 { (vol, m1 / vol) } else { (0.0, o) }
    }

    /// Volume (see the tetrahedral decomposition above).
    pub fn volume(&self) -> f64 {
        self.volume_centroid().0
    }

    /// Centroid (volume-weighted).
    pub fn centroid(&self) -> DVec3 {
        self.volume_centroid().1
    }

    /// Diameter of the sphere of equal volume, `(6V/π)^(1/3)`.
    pub fn equivalent_diameter(&self) -> f64 {
        libm::cbrt(6.0 * self.volume() / std::f64::consts::PI)
    }

    /// Every half-space moved inward by `offset` (`d_k − offset`), vertices recomputed;
    /// `None` if nothing is left.
    pub fn shrink(&self, offset: f64) -> Option<ConvexPolyhedron> {
        self.shift_faces(&vec![offset; self.planes.len()])
    }

    /// Half-space k moved inward by `offsets[k]`; `None` if nothing is left.
    pub fn shift_faces(&self, offsets: &[f64]) -> Option<ConvexPolyhedron> {
        assert_eq!(offsets.len(), self.planes.len());
        let planes = self
            .planes
            .iter()
            .zip(offsets)
            .map(|(p, &o)| Plane { n: p.n, d: p.d - o })
            .collect();
        ConvexPolyhedron::from_planes(planes)
    }

    /// Lower bound of the distance between two polyhedra by separating axes: the
    /// largest gap `min_{y∈B} n·y − max_{x∈A} n·x` over the face normals `n` of both
    /// (signs adjusted) and the direction between their vertex means. Positive means
    /// disjoint (the axis's plane separates them); it equals the distance when the
    /// closest features are parallel faces.
    pub fn separation_lower_bound(&self, other: &ConvexPolyhedron) -> f64 {
        let gap_along = |n: DVec3| {
            let amax = self
                .vertices
                .iter()
                .fold(f64::NEG_INFINITY, |m, v| m.max(n.dot(*v)));
            let bmin = other
                .vertices
                .iter()
                .fold(f64::INFINITY, |m, v| m.min(n.dot(*v)));
            bmin - amax
        };
        let mut best = f64::NEG_INFINITY;
        for p in &self.planes {
            best = best.max(gap_along(p.n));
        }
        for p in &other.planes {
            best = best.max(gap_along(-p.n));
        }
        let d = other.vertex_mean() - self.vertex_mean();
        if d.length_squared() > 0.0 {
            best = best.max(gap_along(d.normalize()));
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube(h: f64) -> ConvexPolyhedron {
        let mut planes = Vec::new();
        for a in [DVec3::X, DVec3::Y, DVec3::Z] {
            planes.push(Plane { n: a, d: h });
            planes.push(Plane { n: -a, d: h });
        }
        ConvexPolyhedron::from_planes(planes).unwrap()
    }

    #[test]
    fn cube_volume_centroid_shrink() {
        let c = cube(0.5);
        assert_eq!(c.vertices.len(), 8);
        assert!((c.volume() - 1.0).abs() < 1e-14);
        assert!(c.centroid().length() < 1e-15);
        let s = c.shrink(0.1).unwrap();
        assert!((s.volume() - 0.512).abs() < 1e-14);
        assert!(c.shrink(0.6).is_none());
        assert!(c.contains(DVec3::splat(0.49)) && !c.contains(DVec3::splat(0.51)));
        assert!((c.max_violation(DVec3::new(0.2, 0.0, 0.0)) + 0.3).abs() < 1e-15);
    }

    #[test]
    fn tetrahedron_volume_and_centroid() {
        // x, y, z ≥ 0, x + y + z ≤ 1: V = 1/6, centroid (1/4, 1/4, 1/4).
        let planes = vec![
            Plane {
                n: -DVec3::X,
                d: 0.0,
            },
            Plane {
                n: -DVec3::Y,
                d: 0.0,
            },
            Plane {
                n: -DVec3::Z,
                d: 0.0,
            },
            Plane::through(DVec3::ONE, DVec3::X),
        ];
        let t = ConvexPolyhedron::from_planes(planes).unwrap();
        assert_eq!(t.vertices.len(), 4);
        assert!((t.volume() - 1.0 / 6.0).abs() < 1e-14);
        assert!((t.centroid() - DVec3::splat(0.25)).length() < 1e-14);
    }
}
