//! The laboratory creep record of `calibrate-psc --lab` (issue 31, point 2):
//!
//! * **The lab line** against the textbook least-squares formulas written out here
//!   (normal equations by Cramer's rule; residual variance over n − 2; the slope's
//!   interval with the t quantile of one degree of freedom in closed form,
//!   `tan(π (0.975 − ½))`; the band of the mean line `ŷ ± t s √(1/n + (x − x̄)²/Sxx)`):
//!   1e-12 relative for the fit, 1e-6 for the interval and band (the crate's t quantile
//!   is an iteration).
//! * **β₂ and β₁ from the slopes** against a synthetic model that is exactly the
//!   frozen-stress form the procedure assumes (`ln t = a + (b/ρ_r) ρ β₂ + ln(β₁⁰/β₁)`):
//!   lab tests made from known (β₂, β₁) and the grid line at ρ_r are fitted back to
//!   1e-10; the delta-method standard errors against central finite differences of the
//!   same maps (1e-6 relative).
//! * **Bad files** are refused naming the file, the row and the column.

use backfill_creep::procedure::calibrate::lab::{self, LabTest};
use backfill_creep::stats::LineFit;
use std::path::PathBuf;

fn tmp(name: &str, text: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("bc-calibrate04-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let p = d.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn lab_line_matches_the_textbook_formulas() {
    let p = tmp(
        "lab.csv",
        "# three creep tests\nstress_fraction,time_to_failure_s,note\n0.7,9.0e5,a\n0.8, 1.1e5 ,b\n0.9,2.0e4,c\n",
    );
    let tests = lab::load(&p).unwrap();
    assert_eq!(tests.len(), 3);
    let line = lab::lab_line(&tests).unwrap();
    let (x, y): (Vec<f64>, Vec<f64>) = tests
        .iter()
        .map(|t| (t.stress_fraction, t.time_to_failure_s.ln()))
        .unzip();
    let n = 3.0;
    let (sx, sy) = (x.iter().sum::<f64>(), y.iter().sum::<f64>());
    let sxx: f64 = x.iter().map(|v| v * v).sum();
    let sxy: f64 = x.iter().zip(&y).map(|(a, b)| a * b).sum();
    let det = n * sxx - sx * sx;
    let b = (n * sxy - sx * sy) / det;
    let a = (sxx * sy - sx * sxy) / det;
    let sse: f64 = x.iter().zip(&y).map(|(u, v)| (v - a - b * u).powi(2)).sum();
    let se_b = (sse / (n - 2.0) / (sxx - sx * sx / n)).sqrt();
    let q = (std::f64::consts::PI * 0.475).tan();
    approx::assert_relative_eq!(line.fit.slope, b, max_relative = 1e-12);
    approx::assert_relative_eq!(line.fit.intercept, a, max_relative = 1e-12);
    approx::assert_relative_eq!(line.fit.slope_se, se_b, max_relative = 1e-9);
    let (lo, hi) = line.slope_interval.unwrap();
    approx::assert_relative_eq!(lo, b - q * se_b, max_relative = 1e-6);
    approx::assert_relative_eq!(hi, b + q * se_b, max_relative = 1e-6);
    // The band of the mean line at each of its points: ŷ ± q s √(1/n + (x − x̄)²/Sxx).
    let s_res = (sse / (n - 2.0)).sqrt();
    let (mx, sxx_c) = (sx / n, sxx - sx * sx / n);
    assert_eq!(line.band.len(), 21);
    for &(xb, lo_b, hi_b) in &line.band {
        let h = q * s_res * (1.0 / n + (xb - mx).powi(2) / sxx_c).sqrt();
        let yb = a + b * xb;
        approx::assert_relative_eq!(lo_b, yb - h, max_relative = 1e-6);
        approx::assert_relative_eq!(hi_b, yb + h, max_relative = 1e-6);
    }
    // The reference: the middle fraction and the line's time there.
    let (r, t) = lab::reference(&tests);
    assert_eq!(r, 0.8);
    approx::assert_relative_eq!(t.ln(), a + b * 0.8, max_relative = 1e-12);
    // stress_pa / ucs_pa give the same fractions.
    let q = tmp(
        "lab_pa.csv",
        "stress_pa,ucs_pa,time_to_failure_s\n2.45e6,3.5e6,9.0e5\n2.8e6,3.5e6,1.1e5\n",
    );
    let t2 = lab::load(&q).unwrap();
    approx::assert_relative_eq!(t2[0].stress_fraction, 0.7, max_relative = 1e-15);
    // One fraction: no line; the reference time is the geometric mean.
    let one = [
        LabTest {
            stress_fraction: 0.8,
            time_to_failure_s: 1e4,
        },
        LabTest {
            stress_fraction: 0.8,
            time_to_failure_s: 1e6,
        },
    ];
    assert!(lab::lab_line(&one).is_none());
    let (r, t) = lab::reference(&one);
    assert_eq!(r, 0.8);
    approx::assert_relative_eq!(t, 1e5, max_relative = 1e-12);
}

fn line(a: f64, b: f64, cov: [f64; 3]) -> LineFit {
    LineFit {
        intercept: a,
        slope: b,
        slope_se: cov[2].sqrt(),
        residual_sd: 0.0,
        n: 5,
        r2: 1.0,
        covariance: cov,
        r2_correlation: 1.0,
    }
}

#[test]
fn beta2_and_beta1_from_the_slopes_recover_a_synthetic_model() {
    // The model: at β₁⁰, ln t = a + (b/ρ_r) ρ β₂; β₁ shifts it by ln(β₁⁰/β₁).
    let (a, b, rho_r) = (14.0, -0.31, 0.8);
    let (beta2_true, ln_s_true) = (61.5, -0.7);
    let model = |rho: f64| a + (b / rho_r) * rho * beta2_true - ln_s_true;
    // The lab's line is the model's line (exact points at three fractions).
    let tests: Vec<LabTest> = [0.7, 0.8, 0.9]
        .iter()
        .map(|&r| LabTest {
            stress_fraction: r,
            time_to_failure_s: model(r).exp(),
        })
        .collect();
    let lab_fit = lab::lab_line(&tests).unwrap().fit;
    let (rr, t_ref) = lab::reference(&tests);
    assert_eq!(rr, rho_r);
    // The grid at ρ_r (β₁⁰): ln t = a + b β₂, inverted at the lab's value there.
    let grid = line(a, b, [0.0; 3]);
    let (beta2_star, _) = grid.inverse(t_ref.ln());
    let got = lab::psc_from_lab(&lab_fit, &grid, rho_r, beta2_star, 0.0);
    approx::assert_relative_eq!(got.beta2, beta2_true, max_relative = 1e-10);
    approx::assert_relative_eq!(got.ln_beta1_scale, ln_s_true, max_relative = 1e-10);
}

#[test]
fn delta_method_errors_match_finite_differences() {
    let (bl, b, rho_r, beta2_star) = (-28.0, -0.35, 0.8, 55.0);
    let (var_bl, var_b, var_star): (f64, f64, f64) = (4.0, 1e-3, 2.5);
    let lab_fit = line(30.0, bl, [1.0, 0.0, var_bl]);
    let grid = line(14.0, b, [1.0, 0.0, var_b]);
    let got = lab::psc_from_lab(&lab_fit, &grid, rho_r, beta2_star, var_star.sqrt());
    let beta2 = |bl: f64, b: f64| bl * rho_r / b;
    let ln_s = |bl: f64, b: f64, bs: f64| b * (beta2(bl, b) - bs);
    let d = |f: &dyn Fn(f64) -> f64, x: f64| {
        let h = 1e-6 * x.abs().max(1.0);
        (f(x + h) - f(x - h)) / (2.0 * h)
    };
    let g1 = d(&|x| beta2(x, b), bl);
    let g2 = d(&|x| beta2(bl, x), b);
    let se2 = (g1 * g1 * var_bl + g2 * g2 * var_b).sqrt();
    approx::assert_relative_eq!(got.beta2_se, se2, max_relative = 1e-6);
    let h1 = d(&|x| ln_s(x, b, beta2_star), bl);
    let h2 = d(&|x| ln_s(bl, x, beta2_star), b);
    let h3 = d(&|x| ln_s(bl, b, x), beta2_star);
    let se_s = (h1 * h1 * var_bl + h2 * h2 * var_b + h3 * h3 * var_star).sqrt();
    approx::assert_relative_eq!(got.ln_beta1_scale_se, se_s, max_relative = 1e-6);
}

#[test]
fn bad_lab_files_are_named_by_row_and_column() {
    let cases = [
        (
            "no_time.csv",
            "stress_fraction,t\n0.8,1e5\n",
            "time_to_failure_s",
        ),
        (
            "no_stress.csv",
            "time_to_failure_s\n1e5\n",
            "no stress column",
        ),
        (
            "text.csv",
            "stress_fraction,time_to_failure_s\n0.8,soon\n",
            "row 2, time_to_failure_s",
        ),
        (
            "neg.csv",
            "stress_fraction,time_to_failure_s\n0.8,1e5\n0.9,-3\n",
            "row 3, time_to_failure_s",
        ),
        (
            "frac.csv",
            "stress_fraction,time_to_failure_s\n1.2,1e5\n",
            "row 2, stress_fraction",
        ),
        (
            "ucs.csv",
            "stress_pa,ucs_pa,time_to_failure_s\n2e6,0,1e5\n",
            "row 2, ucs_pa",
        ),
        (
            "over.csv",
            "stress_pa,ucs_pa,time_to_failure_s\n4e6,3.5e6,1e5\n",
            "stress_pa / ucs_pa",
        ),
        (
            "empty.csv",
            "stress_fraction,time_to_failure_s\n",
            "holds no test",
        ),
    ];
    for (name, text, want) in cases {
        let p = tmp(name, text);
        let e = lab::load(&p).unwrap_err().to_string();
        assert!(e.contains(name) && e.contains(want), "{name}: {e}");
    }
    let e = lab::load(std::path::Path::new("/nonexistent/lab.csv"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("lab.csv"), "{e}");
}
