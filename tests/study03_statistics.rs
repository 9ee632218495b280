//! The statistics of a study (`backfill_creep::stats`) against closed forms: Student's t cdf for
//! ν = 1, 2, 3 (Cauchy; `1/2 + t/(2 sqrt(2 + t²))`; `1/2 + [t/(√3 (1 + t²/3)) +
//! atan(t/√3)]/π`), its quantile for ν = 1, 2 (`tan(π(p − 1/2))`, `(2p − 1)/sqrt(2p(1 −
//! p))`), the regularised incomplete beta `I_x(a, 1) = x^a`, and Welch's degrees of
//! freedom on a hand example (2523/457, worked out in the test). The errors are
//! recorded for VALIDATION.md.

mod measured;

use backfill_creep::stats::{inc_beta, t_cdf, t_quantile, welch};
use std::f64::consts::PI;

#[test]
fn t_distribution_and_welch_match_closed_forms() {
    let mut cdf_err: f64 = 0.0;
    for k in -400..=400 {
        let t = k as f64 * 0.05;
        let c1 = 0.5 + t.atan() / PI;
        let c2 = 0.5 + t / (2.0 * (2.0 + t * t).sqrt());
        let s3 = 3f64.sqrt();
        let c3 = 0.5 + (t / (s3 * (1.0 + t * t / 3.0)) + (t / s3).atan()) / PI;
        for (df, c) in [(1.0, c1), (2.0, c2), (3.0, c3)] {
            cdf_err = cdf_err.max((t_cdf(t, df) - c).abs());
        }
    }
    let mut q_err: f64 = 0.0;
    for k in 1..100 {
        let p = k as f64 / 100.0;
        let q1 = (PI * (p - 0.5)).tan();
        let q2 = (2.0 * p - 1.0) / (2.0 * p * (1.0 - p)).sqrt();
        q_err = q_err
            .max((t_quantile(p, 1.0) - q1).abs() / q1.abs().max(1.0))
            .max((t_quantile(p, 2.0) - q2).abs() / q2.abs().max(1.0));
    }
    let mut beta_err: f64 = 0.0;
    for k in 1..100 {
        let x = k as f64 / 100.0;
        for a in [0.5, 1.5, 4.0, 10.0] {
            beta_err = beta_err.max((inc_beta(a, 1.0, x) - x.powf(a)).abs());
        }
    }
    // a = 1..4: s²/n = 5/12; b = 2, 4, .., 10: s²/n = 2.
    // df = (29/12)² / ((5/12)²/3 + 2²/4) = 2523/457.
    let w = welch(&[1.0, 2.0, 3.0, 4.0], &[2.0, 4.0, 6.0, 8.0, 10.0]).unwrap();
    let df_err = (w.df - 2523.0 / 457.0).abs() / (2523.0 / 457.0);
    measured::record("study03_statistics.t_cdf_err", cdf_err);
    measured::record("study03_statistics.t_quantile_err", q_err);
    measured::record("study03_statistics.inc_beta_err", beta_err);
    measured::record("study03_statistics.welch_df_err", df_err);
    assert!(cdf_err < 1e-13, "{cdf_err}");
    assert!(q_err < 1e-9, "{q_err}");
    assert!(beta_err < 1e-13, "{beta_err}");
    assert!(df_err < 1e-14, "{df_err}");
}
