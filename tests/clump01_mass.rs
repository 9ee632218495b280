//! Oracle 1 of issue 4: clump mass properties against closed forms (one sphere, two
//! touching spheres, two overlapping spheres, lattice blocks), and principal axes of a
//! rotated body recovered.

mod measured;
use approx::{assert_abs_diff_eq, assert_relative_eq};
use backfill_creep::dem::world::mass::{MassProperties, mass_properties, principal_axes};
use glam::{DMat3, DQuat, DVec3};
use std::f64::consts::PI;

const RHO: f64 = 2700.0;

fn sphere_vol(r: f64) -> f64 {
    4.0 / 3.0 * PI * r * r * r
}

fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

/// Largest entry of |a − b| over the largest entry of |b|.
fn mat_rel_err(a: DMat3, b: DMat3) -> f64 {
    let d = (a - b).to_cols_array();
    let s = b.to_cols_array();
    let dm = d.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let sm = s.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    dm / sm
}

/// Closed form for disjoint spheres, written independently of the library: masses,
/// centroid, and Σ [2/5 m r² 1 + m (|d|² 1 − d dᵀ)] with d from the centroid.
fn disjoint_closed_form(c: &[DVec3], r: &[f64]) -> MassProperties {
    let m: Vec<f64> = r.iter().map(|&r| RHO * sphere_vol(r)).collect();
    let mt: f64 = m.iter().sum();
    let g = c.iter().zip(&m).map(|(&c, &m)| c * m).sum::<DVec3>() / mt;
    let mut i = DMat3::ZERO;
    for k in 0..c.len() {
        let d = c[k] - g;
        i += DMat3::from_diagonal(DVec3::splat(0.4 * m[k] * r[k] * r[k] + m[k] * d.dot(d)))
            - m[k] * outer(d, d);
    }
    MassProperties {
        mass: mt,
        volume: mt / RHO,
        centroid: g,
        inertia: i,
    }
}

#[test]
fn one_sphere_is_exact() {
    let c = [DVec3::new(0.1, -0.2, 0.3)];
    let r = [0.012];
    let p = mass_properties(&c, &r, RHO, 0.01);
    let m = RHO * sphere_vol(0.012);
    assert_relative_eq!(p.mass, m, max_relative = 1e-14);
    assert!((p.centroid - c[0]).length() <= 1e-15);
    let want = DMat3::from_diagonal(DVec3::splat(0.4 * m * 0.012 * 0.012));
    let e = mat_rel_err(p.inertia, want);
    println!("one sphere: inertia rel err {e:.2e}");
    measured::record("clump01_mass.one_sphere", e);
    // VALIDATION R1a: exact where no overlap, 1e-12 relative (a few roundings).
    assert!(e <= 1e-12);
}

#[test]
fn two_touching_spheres_are_exact() {
    let (r1, r2) = (0.01, 0.006);
    let dir = DVec3::new(1.0, 2.0, -0.5).normalize();
    let c = [
        DVec3::new(0.01, 0.02, 0.03),
        DVec3::new(0.01, 0.02, 0.03) + (r1 + r2) * dir,
    ];
    let p = mass_properties(&c, &[r1, r2], RHO, 0.01);
    let want = disjoint_closed_form(&c, &[r1, r2]);
    let e = mat_rel_err(p.inertia, want.inertia);
    println!(
        "two touching: mass rel err {:.2e}, inertia {e:.2e}",
        (p.mass / want.mass - 1.0).abs()
    );
    assert_relative_eq!(p.mass, want.mass, max_relative = 1e-13);
    assert!((p.centroid - want.centroid).length() <= 1e-15);
    measured::record("clump01_mass.two_touching", e);
    assert!(e <= 1e-12);
}

/// Union of two spheres on the z axis (centres 0 and d) as a solid of revolution:
/// ρ(z)² = r1² − z² below the plane z_k of the intersection circle, r2² − (z−d)² above.
/// V = ∫πρ², ∫z dV = ∫πρ² z, I_zz(origin) = ∫πρ⁴/2 ρ, I_xx(origin) = ∫(πρ⁴/4 + πρ² z²).
/// Each piece's integrands are polynomials of degree ≤ 4 in z, so 3-point
/// Gauss-Legendre on each piece is exact to rounding: an independent analytic value.
fn two_sphere_union_axial(r1: f64, r2: f64, d: f64) -> (f64, f64, f64, f64) {
    let zk = (d * d + r1 * r1 - r2 * r2) / (2.0 * d);
    let gl = [
        (-(0.6f64).sqrt(), 5.0 / 9.0),
        (0.0, 8.0 / 9.0),
        ((0.6f64).sqrt(), 5.0 / 9.0),
    ];
    let (mut v, mut mz, mut izz, mut ixx) = (0.0, 0.0, 0.0, 0.0);
    for (a, b, zc, r) in [(-r1, zk, 0.0, r1), (zk, d + r2, d, r2)] {
        let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
        for (x, w) in gl {
            let z = mid + half * x;
            let rho2 = r * r - (z - zc) * (z - zc);
            let w = w * half;
            v += w * PI * rho2;
            mz += w * PI * rho2 * z;
            izz += w * PI * rho2 * rho2 / 2.0;
            ixx += w * (PI * rho2 * rho2 / 4.0 + PI * rho2 * z * z);
        }
    }
    (v, mz, izz, ixx)
}

#[test]
fn two_overlapping_spheres_lens_and_inertia() {
    let (mut worst_v, mut worst_i, mut worst_g) = (0.0f64, 0.0f64, 0.0f64);
    for &(r1, r2, d) in &[
        (0.01f64, 0.01f64, 0.012f64),
        (0.01, 0.006, 0.011),
        (0.01, 0.007, 0.005),
    ] {
        // Lens volume, closed form (two spherical caps).
        let lens = PI
            * (r1 + r2 - d).powi(2)
            * (d * d + 2.0 * d * r2 - 3.0 * r2 * r2 + 2.0 * d * r1 + 6.0 * r1 * r2 - 3.0 * r1 * r1)
            / (12.0 * d);
        let v_union = sphere_vol(r1) + sphere_vol(r2) - lens;
        let (v, mz, izz, ixx) = two_sphere_union_axial(r1, r2, d);
        assert_relative_eq!(v, v_union, max_relative = 1e-12); // the quadrature agrees with the lens
        let zg = mz / v;
        // About the centroid, body axes (z along the line of centres).
        let ixx_g = RHO * (ixx - v * zg * zg);
        let izz_g = RHO * izz;
        // Place the pair along a tilted direction and compare the rotated tensor.
        let q = DQuat::from_axis_angle(DVec3::new(0.3, -1.0, 0.7).normalize(), 0.9);
        let rot = DMat3::from_quat(q);
        let base = DVec3::new(-0.02, 0.05, 0.1);
        let c = [base, base + rot * DVec3::new(0.0, 0.0, d)];
        let t0 = std::time::Instant::now();
        let p = mass_properties(&c, &[r1, r2], RHO, 0.01);
        let dt = t0.elapsed();
        let want_i = rot * DMat3::from_diagonal(DVec3::new(ixx_g, ixx_g, izz_g)) * rot.transpose();
        let want_g = base + rot * DVec3::new(0.0, 0.0, zg);
        let ev = (p.volume / v_union - 1.0).abs();
        let ei = mat_rel_err(p.inertia, want_i);
        let eg = (p.centroid - want_g).length() / r1;
        println!(
            "overlap r1={r1} r2={r2} d={d}: lens/V_union = {:.3}, vol rel err {ev:.2e}, \
             inertia rel err {ei:.2e}, centroid err/r1 {eg:.2e}, {dt:?}",
            lens / v_union
        );
        // VALIDATION R1b: the 1 %, held to 1e-3 (volume, inertia, centroid / r1).
        assert!(ev < 1e-3, "volume within 0.1 %");
        assert!(ei < 1e-3, "inertia within 0.1 %");
        assert!(eg < 1e-3);
        assert_relative_eq!(p.mass, RHO * p.volume, max_relative = 1e-12);
        (worst_v, worst_i, worst_g) = (worst_v.max(ev), worst_i.max(ei), worst_g.max(eg));
    }
    measured::record("clump01_mass.lens_volume", worst_v);
    measured::record("clump01_mass.lens_inertia", worst_i);
    measured::record("clump01_mass.lens_centroid", worst_g);
}

#[test]
fn touching_lattice_block_is_exact() {
    let r = 0.004;
    let mut c = Vec::new();
    for i in 0..4 {
        for j in 0..3 {
            for k in 0..2 {
                c.push(
                    DVec3::new(i as f64, j as f64, k as f64) * 2.0 * r + DVec3::new(0.1, 0.0, 0.0),
                );
            }
        }
    }
    let rad = vec![r; c.len()];
    let p = mass_properties(&c, &rad, RHO, 0.01);
    let want = disjoint_closed_form(&c, &rad);
    let e = mat_rel_err(p.inertia, want.inertia);
    println!("touching 4x3x2 lattice: inertia rel err {e:.2e}");
    measured::record("clump01_mass.touching_lattice", e);
    assert_relative_eq!(p.mass, want.mass, max_relative = 1e-13);
    assert!((p.centroid - want.centroid).length() <= 1e-15);
    assert!(e <= 1e-12);
}

/// Brute-force midpoint grid over the bounding box (independent of the octree): a point
/// counts once if inside any sphere.
fn grid_union(c: &[DVec3], r: &[f64], n: usize) -> (f64, DVec3, DMat3) {
    let lo = c
        .iter()
        .zip(r)
        .fold(DVec3::splat(f64::INFINITY), |m, (&c, &r)| m.min(c - r));
    let hi = c
        .iter()
        .zip(r)
        .fold(DVec3::splat(f64::NEG_INFINITY), |m, (&c, &r)| m.max(c + r));
    let h = (hi - lo) / n as f64;
    let dv = h.x * h.y * h.z;
    let (mut v, mut m1, mut m2) = (0.0, DVec3::ZERO, DMat3::ZERO);
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let x = lo + (DVec3::new(i as f64, j as f64, k as f64) + 0.5) * h;
                if c.iter()
                    .zip(r)
                    .any(|(&c, &r)| (x - c).length_squared() <= r * r)
                {
                    v += dv;
                    m1 += dv * x;
                    m2 += dv * outer(x, x);
                }
            }
        }
    }
    let g = m1 / v;
    let s = m2 - v * outer(g, g);
    let tr = s.x_axis.x + s.y_axis.y + s.z_axis.z;
    (v, g, RHO * (DMat3::from_diagonal(DVec3::splat(tr)) - s))
}

#[test]
fn overlapping_lattice_block_within_one_percent() {
    let r = 0.004;
    let mut c = Vec::new();
    for i in 0..4 {
        for j in 0..3 {
            for k in 0..2 {
                c.push(DVec3::new(i as f64, j as f64, k as f64) * 1.5 * r);
            }
        }
    }
    let rad = vec![r; c.len()];
    let t0 = std::time::Instant::now();
    let p = mass_properties(&c, &rad, RHO, 0.01);
    let dt = t0.elapsed();
    let (v, g, i) = grid_union(&c, &rad, 240);
    let ev = (p.volume / v - 1.0).abs();
    let ei = mat_rel_err(p.inertia, i);
    let eg = (p.centroid - g).length() / r;
    let sum_v = c.len() as f64 * sphere_vol(r);
    println!(
        "overlapping 4x3x2 lattice (spacing 1.5 r): union/sum = {:.3}, vol rel err {ev:.2e}, \
         inertia rel err {ei:.2e}, centroid err/r {eg:.2e}, {dt:?}",
        v / sum_v
    );
    measured::record("clump01_mass.lattice_volume", ev);
    measured::record("clump01_mass.lattice_inertia", ei);
    assert!(ev < 0.01 && ei < 0.01 && eg < 0.01);
}

#[test]
fn two_hundred_random_pebbles_are_fast_and_consistent() {
    // A pebble cloud like a bubble-packed rock: 200 spheres, heavy overlap.
    let mut rng = backfill_creep::rng::Rng::new(11);
    let mut c = Vec::new();
    let mut rad = Vec::new();
    for _ in 0..200 {
        c.push(DVec3::new(
            rng.uniform_in(-0.01, 0.01),
            rng.uniform_in(-0.006, 0.006),
            rng.uniform_in(-0.004, 0.004),
        ));
        rad.push(rng.uniform_in(0.0015, 0.003));
    }
    let t0 = std::time::Instant::now();
    let p = mass_properties(&c, &rad, RHO, 0.01);
    let dt = t0.elapsed();
    let (v, _, i) = grid_union(&c, &rad, 160);
    let ev = (p.volume / v - 1.0).abs();
    let ei = mat_rel_err(p.inertia, i);
    println!("200 pebbles: vol rel err {ev:.2e}, inertia rel err {ei:.2e}, {dt:?}");
    measured::record("clump01_mass.random_volume", ev);
    measured::record("clump01_mass.random_inertia", ei);
    assert!(ev < 0.01 && ei < 0.01);
    // Deterministic.
    assert_eq!(p, mass_properties(&c, &rad, RHO, 0.01));
}

#[test]
fn principal_axes_of_a_rotated_body_are_recovered() {
    // A known tensor Q diag(1, 2, 5) Qᵀ.
    let q = DQuat::from_euler(glam::EulerRot::ZYX, 0.7, -0.4, 1.9);
    let rq = DMat3::from_quat(q);
    let lam = DVec3::new(1.0, 2.0, 5.0);
    let i = rq * DMat3::from_diagonal(lam) * rq.transpose();
    let (mom, qr) = principal_axes(i);
    let r = DMat3::from_quat(qr);
    measured::record(
        "clump01_mass.axes_moments",
        (mom - lam).abs().max_element() / lam.max_element(),
    );
    assert!((mom - lam).abs().max_element() < 1e-12, "{mom}");
    assert_abs_diff_eq!(r.determinant(), 1.0, epsilon = 1e-12);
    for k in 0..3 {
        let dot = r.col(k).dot(rq.col(k)).abs();
        assert!(
            approx::abs_diff_eq!(dot, 1.0, epsilon = 1e-12),
            "axis {k} recovered up to sign"
        );
    }
    assert!(mat_rel_err(r * DMat3::from_diagonal(mom) * r.transpose(), i) < 1e-12);

    // An asymmetric clump (three unequal, overlapping pebbles), rotated rigidly: the
    // moments stay the same and the axes turn with the body.
    let body_c = [
        DVec3::ZERO,
        DVec3::new(0.012, 0.0, 0.0),
        DVec3::new(0.004, 0.007, 0.001),
    ];
    let body_r = [0.008, 0.006, 0.004];
    let p0 = mass_properties(&body_c, &body_r, RHO, 0.01);
    let (m0, q0) = principal_axes(p0.inertia);
    let turn = DQuat::from_axis_angle(DVec3::new(1.0, 1.0, -2.0).normalize(), 2.3);
    let shift = DVec3::new(0.3, -0.1, 0.05);
    let world_c: Vec<DVec3> = body_c.iter().map(|&c| turn * c + shift).collect();
    let p1 = mass_properties(&world_c, &body_r, RHO, 0.01);
    let (m1, q1) = principal_axes(p1.inertia);
    let em = ((m1 - m0) / m0).abs().max_element();
    println!("asymmetric clump: moments {m0} vs rotated {m1}, rel diff {em:.2e}");
    // The octree is axis-aligned, so the rotated body is integrated on a different
    // grid: agreement to the integration tolerance, not to rounding.
    measured::record("clump01_mass.rotated_moments", em);
    // VALIDATION R1d: 1e-3 (the octree grid is axis-aligned).
    assert!(em < 1e-3);
    assert!(m0.x < m0.y && m0.y < m0.z, "distinct moments");
    let (r0, r1) = (DMat3::from_quat(q0), DMat3::from_quat(q1));
    let rt = DMat3::from_quat(turn);
    for k in 0..3 {
        let dot = (rt * r0.col(k)).dot(r1.col(k)).abs();
        assert!(dot > 1.0 - 1e-3, "axis {k}: |cos| = {dot}");
    }
    assert_abs_diff_eq!(r1.determinant(), 1.0, epsilon = 1e-12);
    assert!((p1.centroid - (turn * p0.centroid + shift)).length() < 1e-3 * 0.008);
}
