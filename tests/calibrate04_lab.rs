//! The laboratory creep record of `calibrate-psc --lab` (issue 31, point 2):
//!
//! * **The lab line** against the textbook least-squares formulas written out here
//!   (normal equations by Cramer's rule; residual variance over n − 2; the slope's
//!   interval with the t quantile of one degree of freedom in closed form,
//!   `tan(π (0.975 − ½))`; the band of the mean line `ŷ ± t s √(1/n + (x − x̄)²/Sxx)`):
//!   1e-12 relative for the fit, 1e-6 for the interval and band (the crate's t quantile
//!   is an iteration).
//! * **β₂ and β₁ from the grid lines of every lab fraction** (least squares on the
//!   design `[b_i, 1]`): lab tests made from known (β₂, β₁) on grid lines that are not of
//!   the frozen-stress form, fitted back to 1e-10 (the tests' residuals sum to zero at
//!   each fraction, so least squares returns the truth exactly); with `a_i = 0`,
//!   `b_i = ρ_i` the fit is the ordinary lab line and its errors the line's (1e-10);
//!   the delta-method grid term against central finite differences of the estimator
//!   itself, the lab term against `σ²(XᵀX)⁻¹` written out (1e-6 relative: the
//!   differences' truncation); an unidentifiable pair (equal slopes) is refused.
//! * **Bad files** are refused naming the file, the row and the column.
//! * **A lab creep curve's shape** (`ε/ε₀` against `t/t_f`, `procedure::calibrate::curve`):
//!   read exactly at the compared τ it is `1 + f(τ)` for any f, and linear between
//!   readings (1e-12); a creep run's folder is read from its creep rows (the last row at
//!   one PSC time standing, post-failure rows left out), and two runs' RMS differences
//!   from a lab curve against the closed form `|Δslope| √(mean τ²)` (1e-12); a run that
//!   did not fail is left out and named; bad curve files are named by row and column.

use backfill_creep::procedure::calibrate::curve;
use backfill_creep::procedure::calibrate::lab::{self, LabTest};
use backfill_creep::stats::LineFit;
use std::path::PathBuf;

fn tmp(name: &str, text: &str) -> PathBuf {
    // A folder per call: the tests run in parallel threads of one process, and two of
    // them write files of the same name (neg.csv, frac.csv) with different contents.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let d = std::env::temp_dir()
        .join(format!("bc-calibrate04-{}", std::process::id()))
        .join(call.to_string());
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

fn at(f: f64, a: f64, b: f64, cov: [f64; 3]) -> lab::FractionLine {
    lab::FractionLine {
        stress_fraction: f,
        fit: line(a, b, cov),
    }
}

fn test(f: f64, ln_t: f64) -> LabTest {
    LabTest {
        stress_fraction: f,
        time_to_failure_s: ln_t.exp(),
    }
}

/// Grid lines that are not of the frozen-stress form: the intercept falls with ρ and
/// −b grows faster than ρ (what the worked example's runs showed).
fn grid_lines(cov: [f64; 3]) -> Vec<lab::FractionLine> {
    [0.7, 0.8, 0.9]
        .iter()
        .map(|&f| at(f, 14.0 + 25.0 * (0.8 - f), -0.30 - 1.6 * (f - 0.8), cov))
        .collect()
}

#[test]
fn beta2_and_beta1_from_the_grid_lines_recover_a_synthetic_model() {
    let (beta2, c) = (42.0, 3.8); // c = ln(β₁⁰/β₁)
    let lines = grid_lines([0.0; 3]);
    // Two tests per fraction, ±0.4 about the model: residuals summing to zero at each
    // fraction are orthogonal to the design [b_i, 1], so least squares returns the truth.
    let mut tests = Vec::new();
    for l in &lines {
        let m = l.fit.intercept + l.fit.slope * beta2 + c;
        tests.push(test(l.stress_fraction, m - 0.4));
        tests.push(test(l.stress_fraction, m + 0.4));
    }
    let got = lab::psc_from_grids(&tests, &lines).unwrap();
    approx::assert_relative_eq!(got.beta2, beta2, max_relative = 1e-10);
    approx::assert_relative_eq!(got.ln_beta1_scale, -c, max_relative = 1e-10);
    // The residual sd: six residuals of ±0.4 over 6 − 2 degrees of freedom.
    let sd = (6.0 * 0.16f64 / 4.0).sqrt();
    approx::assert_relative_eq!(got.residual_sd.unwrap(), sd, max_relative = 1e-10);
    for p in &got.per_fraction {
        approx::assert_relative_eq!(p.model_ln, p.lab_ln_mean, max_relative = 1e-12);
    }
    // At the fitted β₂, the factor at a fixed β₂ is the fitted one; two fractions fit
    // exactly.
    let s = lab::ln_beta1_scale_at(&tests, &lines, got.beta2).unwrap();
    approx::assert_relative_eq!(s, got.ln_beta1_scale, max_relative = 1e-12);
    let two: Vec<LabTest> = tests
        .iter()
        .filter(|t| t.stress_fraction != 0.8)
        .copied()
        .collect();
    let got2 = lab::psc_from_grids(&two, &lines).unwrap();
    approx::assert_relative_eq!(got2.beta2, beta2, max_relative = 1e-10);
    // The frozen-stress form (β₂ = Bρ_r/b from the lab slope and the grid at 0.8 only)
    // would miss this model, whose intercept and −b/ρ both change with ρ.
    let lab_slope = lab::lab_line(&tests).unwrap().fit.slope;
    let frozen = lab_slope * 0.8 / lines[1].fit.slope;
    assert!(
        (frozen - beta2).abs() > 5.0,
        "frozen-stress form {frozen} vs {beta2}"
    );
}

#[test]
fn the_lab_term_is_the_textbook_line_fit() {
    // With a_i = 0 and b_i = ρ_i the fit is the ordinary line of ln t on ρ: β₂ is its
    // slope, −ln(β₁/β₁⁰) its intercept, and with exact grid lines their standard errors
    // are the line's (checked against the textbook formulas in the test above).
    let lines: Vec<lab::FractionLine> = [0.7, 0.8, 0.9]
        .iter()
        .map(|&f| at(f, 0.0, f, [0.0; 3]))
        .collect();
    let tests = vec![
        test(0.7, 14.9),
        test(0.8, 12.1),
        test(0.8, 11.7),
        test(0.9, 9.9),
    ];
    let got = lab::psc_from_grids(&tests, &lines).unwrap();
    let l = lab::lab_line(&tests).unwrap().fit;
    approx::assert_relative_eq!(got.beta2, l.slope, max_relative = 1e-12);
    approx::assert_relative_eq!(-got.ln_beta1_scale, l.intercept, max_relative = 1e-12);
    approx::assert_relative_eq!(got.beta2_se, l.slope_se, max_relative = 1e-10);
    approx::assert_relative_eq!(
        got.ln_beta1_scale_se,
        l.covariance[0].sqrt(),
        max_relative = 1e-10
    );
    approx::assert_relative_eq!(
        got.residual_sd.unwrap(),
        l.residual_sd,
        max_relative = 1e-10
    );
}

#[test]
fn delta_method_errors_match_finite_differences() {
    // Grid lines with their own covariances; lab tests off the model (residuals), so
    // both terms count. The grid term is checked against central finite differences of
    // the estimator itself, the lab term against the textbook σ² (XᵀX)⁻¹.
    let cov = [0.09, -1.5e-3, 4.0e-5];
    let lines = grid_lines(cov);
    let tests = vec![
        test(0.7, 17.3),
        test(0.7, 16.6),
        test(0.8, 13.4),
        test(0.9, 9.2),
        test(0.9, 9.9),
    ];
    let got = lab::psc_from_grids(&tests, &lines).unwrap();
    let est = |ls: &[lab::FractionLine]| {
        let p = lab::psc_from_grids(&tests, ls).unwrap();
        [p.beta2, p.ln_beta1_scale]
    };
    let mut grid_var = [0.0f64; 2];
    for i in 0..lines.len() {
        let mut jac = [[0.0f64; 2]; 2]; // [estimate][a or b]
        for (k, h) in [(0usize, 1e-5), (1, 1e-7)] {
            let shifted = |d: f64| {
                let mut ls = lines.clone();
                if k == 0 {
                    ls[i].fit.intercept += d;
                } else {
                    ls[i].fit.slope += d;
                }
                est(&ls)
            };
            let (p, m) = (shifted(h), shifted(-h));
            for e in 0..2 {
                jac[e][k] = (p[e] - m[e]) / (2.0 * h);
            }
        }
        for e in 0..2 {
            let [ja, jb] = jac[e];
            grid_var[e] += ja * ja * cov[0] + 2.0 * ja * jb * cov[1] + jb * jb * cov[2];
        }
    }
    // The lab term: σ² (XᵀX)⁻¹ with X_j = [b_i, 1].
    let b: Vec<f64> = tests
        .iter()
        .map(|t| {
            lines
                .iter()
                .find(|l| l.stress_fraction == t.stress_fraction)
                .unwrap()
                .fit
                .slope
        })
        .collect();
    let n = b.len() as f64;
    let (sb, sbb) = (b.iter().sum::<f64>(), b.iter().map(|x| x * x).sum::<f64>());
    let det = n * sbb - sb * sb;
    let s2 = got.residual_sd.unwrap().powi(2);
    let lab_var = [s2 * n / det, s2 * sbb / det];
    approx::assert_relative_eq!(
        got.beta2_se,
        (lab_var[0] + grid_var[0]).sqrt(),
        max_relative = 1e-6
    );
    approx::assert_relative_eq!(
        got.ln_beta1_scale_se,
        (lab_var[1] + grid_var[1]).sqrt(),
        max_relative = 1e-6
    );
    assert!(
        grid_var[0] > 0.1 * lab_var[0],
        "the grid term must matter here"
    );
}

#[test]
fn an_unidentifiable_pair_is_refused_with_its_reason() {
    // Equal slopes at every fraction: β₂ moves every fraction alike, as β₁ does.
    let lines: Vec<lab::FractionLine> = [0.7, 0.9]
        .iter()
        .map(|&f| at(f, 20.0 - 10.0 * f, -0.4, [0.0; 3]))
        .collect();
    let tests = vec![test(0.7, 14.0), test(0.9, 10.0)];
    let e = lab::psc_from_grids(&tests, &lines).unwrap_err();
    assert!(e.contains("equal"), "{e}");
    // A test at a fraction without a line.
    let e = lab::psc_from_grids(&[test(0.7, 14.0), test(0.8, 12.0)], &lines).unwrap_err();
    assert!(e.contains("0.8"), "{e}");
    // One fraction.
    let e = lab::psc_from_grids(&[test(0.7, 14.0), test(0.7, 13.0)], &lines).unwrap_err();
    assert!(e.contains("one lab fraction"), "{e}");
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

/// A lab curve file of `ε₀ (1 + f(τ))` read at `taus` with failure time `tf`.
fn curve_file(name: &str, tf: f64, e0: f64, taus: &[f64], f: impl Fn(f64) -> f64) -> PathBuf {
    let mut text = String::from("stress_fraction,time_s,axial_strain\n");
    for &tau in taus {
        text.push_str(&format!("0.8,{:e},{:e}\n", tau * tf, e0 * (1.0 + f(tau))));
    }
    tmp(name, &text)
}

#[test]
fn a_lab_curve_shape_is_strain_over_the_instantaneous_strain_at_t_over_tf() {
    // A curve read exactly at the compared τ (and 0 and 1): its shape is 1 + f(τ) there,
    // whatever f; a linear one read anywhere is linear between readings.
    let mut taus = vec![0.0];
    taus.extend(curve::TAU);
    taus.push(1.0);
    let f = |t: f64| 0.1 * (1.0 - (-t / 0.05f64).exp()) + 0.3 * t.powi(8);
    let c = curve::load(&curve_file("c1.csv", 1.7e5, 2.5e-3, &taus, f)).unwrap();
    assert_eq!(c.stress_fraction, Some(0.8));
    approx::assert_relative_eq!(c.failure_time_s(), 1.7e5, max_relative = 1e-15);
    for (s, &tau) in c.shape().iter().zip(&curve::TAU) {
        approx::assert_relative_eq!(*s, 1.0 + f(tau), max_relative = 1e-12);
    }
    let lin = curve::load(&curve_file("c2.csv", 3.0e4, 1e-3, &[0.0, 0.33, 1.0], |t| {
        0.2 * t
    }))
    .unwrap();
    for (s, &tau) in lin.shape().iter().zip(&curve::TAU) {
        approx::assert_relative_eq!(*s, 1.0 + 0.2 * tau, max_relative = 1e-12);
    }
}

/// A creep run's folder: history.csv with load, creep (two rows at one PSC time) and
/// post-failure rows; summary.json with its failure time (none: did not fail).
fn run_folder(name: &str, tf: Option<f64>, e0: f64, slope: f64) -> PathBuf {
    let d = std::env::temp_dir()
        .join(format!("bc-calibrate04-{}", std::process::id()))
        .join(name);
    std::fs::create_dir_all(&d).unwrap();
    let t_end = tf.unwrap_or(1e4);
    let mut h = String::from("psc_time_s,step,phase,axial_strain\n");
    h.push_str(&format!("0,0,load,0\n0,10,load,{:e}\n", e0 / 2.0));
    for k in 0..=20 {
        let t = t_end * k as f64 / 20.0;
        let e = e0 * (1.0 + slope * k as f64 / 20.0);
        if k == 7 {
            // An equilibrium before the step's last one: the last row at a time stands.
            h.push_str(&format!("{t:e},{},creep,{:e}\n", 100 + k, e * 0.5));
        }
        h.push_str(&format!("{t:e},{},creep,{e:e}\n", 101 + k));
    }
    h.push_str(&format!("{:e},999,post_failure,{:e}\n", t_end, 9.0 * e0));
    std::fs::write(d.join("history.csv"), h).unwrap();
    let tf_json = tf.map_or("null".to_string(), |t| format!("{t:e}"));
    std::fs::write(
        d.join("summary.json"),
        format!("{{\"failure_time_s\": {tf_json}}}"),
    )
    .unwrap();
    d
}

#[test]
fn simulated_runs_are_compared_by_the_rms_of_their_shape_difference() {
    // Lab 1 + 0.2 τ, runs 1 + 0.5 τ and 1 + 0.2 τ: RMS |0.5 − 0.2| √(mean τ²) and 0;
    // a run that did not fail is left out and named.
    let lab = curve::load(&curve_file("c3.csv", 2e5, 2e-3, &[0.0, 0.5, 1.0], |t| {
        0.2 * t
    }))
    .unwrap();
    let a = run_folder("run-a", Some(5e4), 1.4e-3, 0.5);
    let b = run_folder("run-b", Some(8e5), 1.1e-3, 0.2);
    let c = run_folder("run-c", None, 1.1e-3, 0.2);
    let runs = [
        ("a".to_string(), a.as_path()),
        ("b".to_string(), b.as_path()),
        ("c".to_string(), c.as_path()),
    ];
    let cmp = curve::compare(&lab, &runs);
    assert_eq!(cmp.simulated.len(), 2);
    let mean_tau2 = curve::TAU.iter().map(|t| t * t).sum::<f64>() / curve::TAU.len() as f64;
    approx::assert_relative_eq!(
        cmp.simulated[0].rms_difference,
        0.3 * mean_tau2.sqrt(),
        max_relative = 1e-12
    );
    assert!(cmp.simulated[1].rms_difference < 1e-12);
    approx::assert_relative_eq!(cmp.simulated[0].instantaneous_strain, 1.4e-3);
    approx::assert_relative_eq!(cmp.simulated[0].failure_time_s, 5e4);
    let note = cmp.note.unwrap();
    assert!(
        note.contains("c: ") && note.contains("did not fail"),
        "{note}"
    );
}

#[test]
fn bad_lab_curves_are_named_by_row_and_column() {
    let cases = [
        (
            "no_col.csv",
            "time_s,strain\n0,1e-3\n",
            "time_s and axial_strain",
        ),
        (
            "start.csv",
            "time_s,axial_strain\n5,1e-3\n9,2e-3\n10,3e-3\n",
            "row 2, time_s",
        ),
        (
            "back.csv",
            "time_s,axial_strain\n0,1e-3\n9,2e-3\n8,3e-3\n",
            "row 4, time_s",
        ),
        (
            "neg.csv",
            "time_s,axial_strain\n0,1e-3\n9,-2e-3\n10,3e-3\n",
            "row 3, axial_strain",
        ),
        (
            "frac.csv",
            "stress_fraction,time_s,axial_strain\n0.8,0,1e-3\n0.7,9,2e-3\n0.8,10,3e-3\n",
            "row 3, stress_fraction",
        ),
        (
            "short.csv",
            "time_s,axial_strain\n0,1e-3\n9,2e-3\n",
            "3 or more",
        ),
    ];
    for (name, text, words) in cases {
        let e = curve::load(&tmp(name, text)).unwrap_err().to_string();
        assert!(e.contains(name) && e.contains(words), "{name}: {e}");
    }
}
