//! Exact non-negative least squares for the fit's start ([`super::start`]): the at most four
//! linear coefficients (compliances 1/E1, 1/E2, 1/E3 and the viscoplastic fluidity 1/eta4)
//! solved on every active-set subset, the best feasible one kept.

/// Exact non-negative least squares for 4 coefficients via their active sets: minimise
/// `|y - sum c_j col_j|^2` given the Gram matrix `g`, `b_j = <y, col_j>` and `yy = <y, y>`,
/// with `fixed[j]` coefficients held. Returns `(chi2, c)`.
pub(super) fn nnls4(
    g: &[[f64; 4]; 4],
    b: &[f64; 4],
    yy: f64,
    fixed: &[Option<f64>; 4],
) -> Option<(f64, [f64; 4])> {
    // move the fixed columns to the right-hand side
    let mut bb = *b;
    let mut yy2 = yy;
    for j in 0..4 {
        if let Some(cj) = fixed[j] {
            yy2 += -2.0 * cj * b[j];
            for l in 0..4 {
                if let Some(cl) = fixed[l] {
                    yy2 += cj * cl * g[j][l];
                }
            }
            for (i, bi) in bb.iter_mut().enumerate() {
                *bi -= cj * g[i][j];
            }
        }
    }
    let free: Vec<usize> = (0..4).filter(|&j| fixed[j].is_none()).collect();
    let mut best: Option<(f64, [f64; 4])> = None;
    for mask in 0u32..(1 << free.len()) {
        let s: Vec<usize> = free
            .iter()
            .enumerate()
            .filter(|(q, _)| mask & (1 << q) != 0)
            .map(|(_, &j)| j)
            .collect();
        let m = s.len();
        let mut a = [[0.0; 5]; 4];
        for (r, &i) in s.iter().enumerate() {
            for (q, &j) in s.iter().enumerate() {
                a[r][q] = g[i][j];
            }
            a[r][m] = bb[i];
        }
        // a singular subset (e.g. an all-zero viscoplastic column below sigma_f) is skipped
        let Some(x) = solve_small(&mut a, m) else {
            continue;
        };
        if x.iter().take(m).any(|&v| v < 0.0) {
            continue;
        }
        let mut c = [0.0; 4];
        for j in 0..4 {
            if let Some(cj) = fixed[j] {
                c[j] = cj;
            }
        }
        let mut chi2 = yy2;
        for (r, &i) in s.iter().enumerate() {
            c[i] = x[r];
            chi2 -= x[r] * bb[i];
        }
        if best.is_none_or(|(bc, _)| chi2 < bc) {
            best = Some((chi2, c));
        }
    }
    best
}

/// Gaussian elimination with partial pivoting on an `m x (m+1)` augmented system; `None` if
/// (numerically) singular.
///
/// Hand-written, not faer's `partial_piv_lu` (issue 27 point 5): the two agree to
/// round-off (the KKT property test below passes with either), but the last bits of the
/// start move the fitted parameters' last bits, and the physics fingerprint hashes a
/// creep-law fit, so the swap restales every stored record that quotes a fit (the
/// shipped studies, hours of runs) for no change of any printed number. It is to be made
/// with the next regeneration of those records (the exact-equilibria default, issue 28).
fn solve_small(a: &mut [[f64; 5]; 4], m: usize) -> Option<[f64; 4]> {
    let scale = (0..m).map(|i| a[i][i].abs()).fold(0.0, f64::max);
    for c in 0..m {
        let piv = (c..m).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
        if a[piv][c].abs() <= 1e-13 * scale || !a[piv][c].is_finite() {
            return None;
        }
        a.swap(c, piv);
        for r in c + 1..m {
            let f = a[r][c] / a[c][c];
            for q in c..=m {
                a[r][q] -= f * a[c][q];
            }
        }
    }
    let mut x = [0.0; 4];
    for r in (0..m).rev() {
        let mut s = a[r][m];
        for q in r + 1..m {
            s -= a[r][q] * x[q];
        }
        x[r] = s / a[r][r];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::nnls4;
    use proptest::prelude::*;

    proptest! {
        /// Oracle: the Karush-Kuhn-Tucker conditions of non-negative least squares, which
        /// the active-set search does not use. With the gradient `∇ = G c − b`: `∇_j = 0`
        /// where `c_j > 0`, `∇_j ≥ 0` where `c_j = 0`; and the returned χ² is the residual
        /// `|y − Σ c_j col_j|²` computed directly. Tolerance 1e-9 of the problem's scale
        /// (`|b|`, `|y|²`): sums of 12 products and a 4 × 4 solve lose a few 1e-16.
        #[test]
        fn nnls4_meets_the_kkt_conditions(
            cols in proptest::collection::vec(-1.0f64..1.0, 48),
            y in proptest::collection::vec(-1.0f64..1.0, 12),
        ) {
            let col = |j: usize, i: usize| cols[12 * j + i];
            let mut g = [[0.0; 4]; 4];
            let mut b = [0.0; 4];
            for j in 0..4 {
                for l in 0..4 {
                    g[j][l] = (0..12).map(|i| col(j, i) * col(l, i)).sum();
                }
                b[j] = (0..12).map(|i| col(j, i) * y[i]).sum();
            }
            let yy: f64 = y.iter().map(|v| v * v).sum();
            let (chi2, c) = nnls4(&g, &b, yy, &[None; 4]).expect("a solution");
            let bscale = b.iter().map(|v| v.abs()).fold(1e-300, f64::max);
            for j in 0..4 {
                prop_assert!(c[j] >= 0.0);
                let grad: f64 = (0..4).map(|l| g[j][l] * c[l]).sum::<f64>() - b[j];
                if c[j] > 0.0 {
                    prop_assert!(grad.abs() <= 1e-9 * bscale, "∇{j} = {grad:e} at c = {c:?}");
                } else {
                    prop_assert!(grad >= -1e-9 * bscale, "∇{j} = {grad:e} at c = {c:?}");
                }
            }
            let direct: f64 = (0..12)
                .map(|i| (y[i] - (0..4).map(|j| c[j] * col(j, i)).sum::<f64>()).powi(2))
                .sum();
            prop_assert!((chi2 - direct).abs() <= 1e-9 * yy.max(1e-300), "{chi2} vs {direct}");
        }
    }
}
