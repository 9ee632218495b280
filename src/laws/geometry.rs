//! Contact geometry and objectivity of stored vectors.
//!
//! Sign convention (`shared/reference/pfc-psc.md` §1.1): for a contact between A and B the
//! unit normal points from A to B, the overlap is `δ = R_A + R_B − |x_B − x_A|`
//! (ball-wall: `δ = R − (x − p)·n`, the wall being A), the contact point lies in the middle
//! of the overlap, `x_C = x_A + (R_A − δ/2) n` (ball-wall: `x_C = x − (R − δ/2) n`, so the
//! ball's lever arm is `R − δ/2`, as LIGGGHTS; LAMMPS uses `R`), and forces are those
//! exerted by A on B.
//!
//! Stored shear vectors live in the contact plane. When the plane turns (from `n_old`
//! to `n`) and the pair spins about the normal, the stored vector is turned by the
//! same rotation (Cundall's rule in PFC3D 3.x, done here as an exact rotation rather
//! than its linearisation): first the shortest-arc rotation taking `n_old` to `n`
//! (Rodrigues' formula), then a rotation about `n` by the mean twist
//! `θ = ½ (ω_A + ω_B)·n Δt`. The result is projected onto the plane and rescaled to the
//! original length, so rounding never changes a stored force's magnitude.

use glam::DVec3;

/// Rotate `v` (in the plane normal to `n_old`) by the shortest arc from `n_old` to `n`,
/// then by `twist` radians about `n`; the result is in the plane normal to `n` and
/// has the length of `v`.
#[inline]
pub fn rotate_into_plane(v: DVec3, n_old: DVec3, n: DVec3, twist: f64) -> DVec3 {
    if v.length_squared() == 0.0 {
        return v;
    }
    PlaneRotation::new(n_old, n, twist).apply(v)
}

/// Are two normals the same bit for bit? Then a [`PlaneRotation`] built from one serves
/// the other exactly (`==` would also equate `-0.0` and `0.0`, which may round apart).
#[inline]
pub fn same_bits(a: DVec3, b: DVec3) -> bool {
    a.x.to_bits() == b.x.to_bits()
        && a.y.to_bits() == b.y.to_bits()
        && a.z.to_bits() == b.z.to_bits()
}

/// `sin θ`, `cos θ`: Taylor polynomials for `|θ| < 1e-2` (truncation below 1e-22
/// relative, far under round-off; the twist of one step is always that small), `libm`
/// otherwise. Both paths are portable, so results stay bitwise reproducible.
#[inline]
fn sin_cos(t: f64) -> (f64, f64) {
    if t.abs() < 1e-2 {
        let t2 = t * t;
        let s = t * (1.0 - t2 / 6.0 * (1.0 - t2 / 20.0 * (1.0 - t2 / 42.0)));
        let c = 1.0 - t2 / 2.0 * (1.0 - t2 / 12.0 * (1.0 - t2 / 30.0 * (1.0 - t2 / 56.0)));
        (s, c)
    } else {
        (libm::sin(t), libm::cos(t))
    }
}

/// The rotation of [`rotate_into_plane`], prepared once for several vectors.
#[derive(Clone, Copy, Debug)]
pub struct PlaneRotation {
    n: DVec3,
    k: DVec3,
    s: f64,
    c: f64,
    one_minus_c: f64,
    st: f64,
    ct: f64,
    turn: bool,
    twist: bool,
}

impl PlaneRotation {
    /// Shortest arc from `n_old` to `n`, then `twist` about `n`.
    ///
    /// Always inlined (as is [`PlaneRotation::apply`]): a bonded contact evaluates
    /// several rotations whose divisions and square roots are independent, and only
    /// inlined they overlap in the pipeline. Inlining changes no arithmetic.
    #[inline(always)]
    pub fn new(n_old: DVec3, n: DVec3, twist: f64) -> Self {
        let axis = n_old.cross(n);
        let s = axis.length();
        let c = n_old.dot(n);
        let (k, one_minus_c) = if s > 0.0 {
            // 1 - cos computed without cancellation: s^2 / (1 + c).
            (axis / s, if c > 0.0 { s * s / (1.0 + c) } else { 1.0 - c })
        } else {
            (DVec3::ZERO, 0.0)
        };
        let (st, ct) = if twist != 0.0 {
            sin_cos(twist)
        } else {
            (0.0, 1.0)
        };
        PlaneRotation {
            n,
            k,
            s,
            c,
            one_minus_c,
            st,
            ct,
            turn: s > 0.0,
            twist: twist != 0.0,
        }
    }

    /// Rotate `v`, project it onto the new plane and restore its length.
    #[inline(always)]
    pub fn apply(&self, v: DVec3) -> DVec3 {
        let len2 = v.length_squared();
        if len2 == 0.0 {
            return v;
        }
        let mut r = v;
        if self.turn {
            let k = self.k;
            r = v * self.c + k.cross(v) * self.s + k * (k.dot(v) * self.one_minus_c);
        }
        if self.twist {
            r = r * self.ct + self.n.cross(r) * self.st;
        }
        // Back into the plane, at the original length.
        r -= self.n * r.dot(self.n);
        let l2 = r.length_squared();
        if l2 > 0.0 {
            r *= libm::sqrt(len2 / l2);
        }
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_keeps_length_and_plane() {
        let n_old = DVec3::new(0.0, 0.0, 1.0);
        let n = DVec3::new(0.3, -0.2, 1.0).normalize();
        let v = DVec3::new(2.0, -1.0, 0.0);
        let r = rotate_into_plane(v, n_old, n, 0.7);
        assert!((r.length() - v.length()).abs() < 1e-14);
        assert!(r.dot(n).abs() < 1e-14);
    }

    #[test]
    fn small_angle_sin_cos_match_libm() {
        for &t in &[1e-9, -3e-5, 1e-3, -7e-3, 9.99e-3] {
            let (s, c) = sin_cos(t);
            assert!((s - libm::sin(t)).abs() <= 2e-16 * t.abs(), "sin {t}");
            assert!((c - libm::cos(t)).abs() <= 2e-16, "cos {t}");
        }
    }

    #[test]
    fn quarter_turn_about_x() {
        // n_old = z, n = -y: rotation by +90 deg about x takes y to z and z to -y.
        let r = rotate_into_plane(
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::Z,
            DVec3::new(0.0, -1.0, 0.0),
            0.0,
        );
        assert!((r - DVec3::Z).length() < 1e-15, "{r}");
    }
}
