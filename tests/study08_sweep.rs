//! The angle sweep's trend regression (`backfill_creep::study::sweep::within_seed_trend`)
//! against the fixed-effects least squares written out here as a full design matrix
//! (one indicator column per seed and the angle), solved by the normal equations with
//! Gaussian elimination: the slope, its standard error (`s² (XᵀX)⁻¹` at the angle's
//! entry, `s²` with N − S − 1 degrees of freedom) and the pooled line. Balanced and
//! unbalanced sets. Tolerance 1e-9 relative: both are direct solves of a well-conditioned
//! system of at most 11 unknowns.

mod measured;

use backfill_creep::rng::Rng;
use backfill_creep::study::sweep::within_seed_trend;

/// Solve `a x = b` (Gauss-Jordan with partial pivoting).
fn solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Vec<f64> {
    let n = b.len();
    for c in 0..n {
        let p = (c..n)
            .max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))
            .unwrap();
        a.swap(c, p);
        b.swap(c, p);
        let pivot = a[c].clone();
        for r in 0..n {
            if r != c {
                let f = a[r][c] / pivot[c];
                for (x, p) in a[r].iter_mut().zip(&pivot).skip(c) {
                    *x -= f * p;
                }
                b[r] -= f * b[c];
            }
        }
    }
    (0..n).map(|i| b[i] / a[i][i]).collect()
}

/// Fixed-effects fit: (slope, se).
fn dummy_fit(pts: &[(u64, f64, f64)]) -> (f64, f64) {
    let mut seeds: Vec<u64> = pts.iter().map(|p| p.0).collect();
    seeds.sort_unstable();
    seeds.dedup();
    let m = seeds.len() + 1;
    let row = |p: &(u64, f64, f64)| -> Vec<f64> {
        let mut r = vec![0.0; m];
        r[seeds.binary_search(&p.0).unwrap()] = 1.0;
        r[m - 1] = p.1;
        r
    };
    let mut xtx = vec![vec![0.0; m]; m];
    let mut xty = vec![0.0; m];
    for p in pts {
        let r = row(p);
        for i in 0..m {
            xty[i] += r[i] * p.2;
            for j in 0..m {
                xtx[i][j] += r[i] * r[j];
            }
        }
    }
    let beta = solve(xtx.clone(), xty);
    let rss: f64 = pts
        .iter()
        .map(|p| {
            let r = row(p);
            let f: f64 = (0..m).map(|i| r[i] * beta[i]).sum();
            (p.2 - f).powi(2)
        })
        .sum();
    let s2 = rss / (pts.len() - m) as f64;
    // (XᵀX)⁻¹ at the angle's entry: solve XᵀX v = e_angle.
    let mut e = vec![0.0; m];
    e[m - 1] = 1.0;
    let v = solve(xtx, e);
    (beta[m - 1], (s2 * v[m - 1]).sqrt())
}

#[test]
fn within_seed_trend_matches_the_fixed_effects_least_squares() {
    let mut rng = Rng::new(29);
    let mut worst: f64 = 0.0;
    for drop in [0usize, 7] {
        let mut pts = Vec::new();
        for seed in 1..=10u64 {
            let u = 0.5 * rng.normal();
            for a in 1..=8 {
                let x = 10.0 * a as f64;
                pts.push((seed, x, 1.0 + u - 0.02 * x + 0.1 * rng.normal()));
            }
        }
        // An unbalanced set: every `drop`-th case unfinished.
        if drop > 0 {
            pts = pts
                .into_iter()
                .enumerate()
                .filter(|(k, _)| k % drop != 3)
                .map(|(_, p)| p)
                .collect();
        }
        let t = within_seed_trend("y", &pts).expect("a trend");
        let (b, se) = dummy_fit(&pts);
        let eb = (t.slope - b).abs() / b.abs();
        let es = (t.se - se).abs() / se;
        eprintln!(
            "dropped every {drop}: slope {} against {b}, se {} against {se}; pooled se {}, ICC {}",
            t.slope, t.se, t.pooled_se, t.icc
        );
        assert!(eb <= 1e-9 && es <= 1e-9, "{eb:e} {es:e}");
        // A seed effect of sd 0.5 against noise 0.1: the seeds are strongly correlated,
        // and blocking on them gains precision.
        assert!(t.icc > 0.8 && t.se < t.pooled_se, "{t:?}");
        worst = worst.max(eb).max(es);
    }
    measured::record("study08.trend_vs_dummy_ls", worst);
}
