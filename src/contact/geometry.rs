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
    let len2 = v.length_squared();
    if len2 == 0.0 {
        return v;
    }
    let axis = n_old.cross(n);
    let s = axis.length();
    let mut r = v;
    if s > 0.0 {
        let c = n_old.dot(n);
        let k = axis / s;
        // 1 - cos computed without cancellation: s^2 / (1 + c).
        let one_minus_c = if c > 0.0 { s * s / (1.0 + c) } else { 1.0 - c };
        r = v * c + k.cross(v) * s + k * (k.dot(v) * one_minus_c);
    }
    if twist != 0.0 {
        let (st, ct) = (libm::sin(twist), libm::cos(twist));
        r = r * ct + n.cross(r) * st;
    }
    // Back into the plane, at the original length.
    r -= n * r.dot(n);
    let l2 = r.length_squared();
    if l2 > 0.0 {
        r *= libm::sqrt(len2 / l2);
    }
    r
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
