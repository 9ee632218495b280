//! The worked example's record (`validation/own-backfill/`, issue 31 point 3): the
//! outputs of `examples/own-backfill/run.sh` that VALIDATION.md and the README quote,
//! checked against their own trials and re-derived here by independent arithmetic, so
//! that a quoted number is the record's and the record is consistent:
//!
//! * **Static calibrations** (matrix and rock): the last iterate's seed means recomputed
//!   from trials.csv (the mean over its seeds, 1e-12), their errors against the targets
//!   (1e-12), within the calibration's tolerance.
//! * **PSC time scale**: each lab fraction's grid line recomputed from trials.csv by the
//!   textbook least-squares formulas (over the β₂ values of one grid round, 1e-9); β₂
//!   and `ln(β₁/β₁⁰)` by the normal equations of the lab tests on `[b_i, 1]` written out
//!   here (1e-9); the verification's geometric means from trials.csv (1e-12).
//! * **Prediction**: the study's cases and failures from study.csv.
//!
//! The record is stamped in `validation/records.json` with the physics and fit
//! fingerprints of the code that made it, so a change of either makes it stale
//! (`validation -- check`). Cost: reading a few files.

mod measured;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn rec_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/own-backfill")
}

fn json(rel: &str) -> serde_json::Value {
    let p = rec_dir().join(rel);
    serde_json::from_str(&std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{p:?}: {e}")))
        .unwrap()
}

/// Rows of a CSV as maps from column to text.
fn rows(rel: &str) -> Vec<BTreeMap<String, String>> {
    let mut rd = csv::Reader::from_path(rec_dir().join(rel)).unwrap();
    let head: Vec<String> = rd.headers().unwrap().iter().map(String::from).collect();
    rd.records()
        .map(|r| {
            let r = r.unwrap();
            head.iter()
                .cloned()
                .zip(r.iter().map(String::from))
                .collect()
        })
        .collect()
}

fn num(r: &BTreeMap<String, String>, k: &str) -> f64 {
    r[k].parse()
        .unwrap_or_else(|_| panic!("{k} = {:?} is not a number", r[k]))
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// Textbook least squares `y = a + b x`.
fn line(p: &[(f64, f64)]) -> (f64, f64) {
    let n = p.len() as f64;
    let (sx, sy) = p.iter().fold((0.0, 0.0), |s, q| (s.0 + q.0, s.1 + q.1));
    let sxx: f64 = p.iter().map(|q| q.0 * q.0).sum();
    let sxy: f64 = p.iter().map(|q| q.0 * q.1).sum();
    let det = n * sxx - sx * sx;
    ((sxx * sy - sx * sxy) / det, (n * sxy - sx * sy) / det)
}

fn static_calibration(material: &str) {
    let c = json(&format!("{material}/calibration.json"));
    let last = c["iterates"].as_array().unwrap().last().unwrap().clone();
    let it = last["iteration"].as_u64().unwrap().to_string();
    let tr: Vec<_> = rows(&format!("{material}/trials.csv"))
        .into_iter()
        .filter(|r| r["role"] == "iterate" && r["iteration"] == it)
        .collect();
    assert!(!tr.is_empty());
    let mean = |k: &str| tr.iter().map(|r| num(r, k)).sum::<f64>() / tr.len() as f64;
    let (ucs, e) = (mean("ucs_pa"), mean("youngs_modulus_pa"));
    assert!(rel(ucs, last["ucs_mean_pa"].as_f64().unwrap()) < 1e-12);
    assert!(rel(e, last["youngs_modulus_mean_pa"].as_f64().unwrap()) < 1e-12);
    let t = &c["targets"];
    let (eu, ee) = (
        ucs / t["ucs_pa"].as_f64().unwrap() - 1.0,
        e / t["youngs_modulus_pa"].as_f64().unwrap() - 1.0,
    );
    assert!((eu - last["ucs_error"].as_f64().unwrap()).abs() < 1e-12);
    assert!((ee - last["modulus_error"].as_f64().unwrap()).abs() < 1e-12);
    assert!(c["converged"].as_bool().unwrap());
    let tol = c["tolerance"].as_f64().unwrap();
    assert!(eu.abs() <= tol && ee.abs() <= tol, "{eu} {ee} within {tol}");
    let k = |s: &str| format!("calibrate05.{material}.{s}");
    measured::record(&k("ucs_error_pct"), 100.0 * eu);
    measured::record(&k("modulus_error_pct"), 100.0 * ee);
    measured::record(
        &k("evaluations"),
        c["iterates"].as_array().unwrap().len() as f64,
    );
    measured::record(
        &k("held_out_ucs_error_pct"),
        100.0 * c["held_out_ucs_error"].as_f64().unwrap(),
    );
    measured::record(
        &k("held_out_modulus_error_pct"),
        100.0 * c["held_out_modulus_error"].as_f64().unwrap(),
    );
    if let Some(nu) = last["poisson_mean"].as_f64() {
        measured::record(&k("poisson"), nu);
    }
    measured::record(&k("wall_time_s"), c["wall_time_s"].as_f64().unwrap());
}

#[test]
fn the_static_calibrations_agree_with_their_trials() {
    static_calibration("cement");
    static_calibration("phyllite");
}

#[test]
fn the_psc_fit_is_the_least_squares_of_the_lab_on_the_grid_lines() {
    let c = json("calibrate-psc/calibration.json");
    let lab = &c["lab"];
    let fitted = &lab["fitted"];
    let trials = rows("calibrate-psc/trials.csv");
    let per = fitted["per_fraction"].as_array().unwrap();
    let mut lines = Vec::new();
    for p in per {
        let f = p["stress_fraction"].as_f64().unwrap();
        let (a, b) = (
            p["grid_intercept"].as_f64().unwrap(),
            p["grid_slope"].as_f64().unwrap(),
        );
        // The grid trials at f (Table 1's β₁) that failed; the line is over one round's
        // β₂ values: some subset of 3 or more of those run there reproduces it.
        let pts: Vec<(f64, f64)> = trials
            .iter()
            .filter(|r| {
                (r["role"] == "grid" || r["role"] == "lab-grid")
                    && num(r, "stress_fraction") == f
                    && num(r, "beta1_scale") == 1.0
                    && !r["failure_time_s"].is_empty()
            })
            .map(|r| (num(r, "beta2"), num(r, "failure_time_s").ln()))
            .collect();
        let mut values: Vec<f64> = pts.iter().map(|p| p.0).collect();
        values.sort_by(f64::total_cmp);
        values.dedup();
        let n = values.len();
        let found = (1u32..(1 << n)).filter(|m| m.count_ones() >= 3).any(|m| {
            let set: Vec<f64> = (0..n)
                .filter(|k| m >> k & 1 == 1)
                .map(|k| values[k])
                .collect();
            let sub: Vec<(f64, f64)> = pts.iter().copied().filter(|p| set.contains(&p.0)).collect();
            let (a2, b2) = line(&sub);
            rel(a2, a) < 1e-9 && rel(b2, b) < 1e-9
        });
        assert!(
            found,
            "no round of the trials at {f} gives the line ({a}, {b})"
        );
        lines.push((f, a, b));
    }
    // β₂ and c = ln(β₁⁰/β₁) by the normal equations over the lab tests.
    let tests = lab["tests"].as_array().unwrap();
    let (mut n, mut sb, mut sbb, mut sz, mut sbz) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for t in tests {
        let f = t["stress_fraction"].as_f64().unwrap();
        let &(_, a, b) = lines.iter().find(|l| l.0 == f).unwrap();
        let z = t["time_to_failure_s"].as_f64().unwrap().ln() - a;
        (n, sb, sbb, sz, sbz) = (n + 1.0, sb + b, sbb + b * b, sz + z, sbz + b * z);
    }
    let det = n * sbb - sb * sb;
    let beta2 = (n * sbz - sb * sz) / det;
    let c0 = (sbb * sz - sb * sbz) / det;
    assert!(rel(fitted["beta2"].as_f64().unwrap(), beta2) < 1e-9);
    assert!(rel(fitted["ln_beta1_scale"].as_f64().unwrap(), -c0) < 1e-9);
    // The verification's seed means from the trials.
    let mut sims = Vec::new();
    for v in lab["verification"].as_array().unwrap() {
        let f = v["stress_fraction"].as_f64().unwrap();
        let ln: Vec<f64> = trials
            .iter()
            .filter(|r| r["role"] == "lab-verify" && num(r, "stress_fraction") == f)
            .filter(|r| !r["failure_time_s"].is_empty())
            .map(|r| num(r, "failure_time_s").ln())
            .collect();
        let g = (ln.iter().sum::<f64>() / ln.len() as f64).exp();
        let got = v["simulated"]["geometric_mean_s"].as_f64().unwrap();
        assert!(rel(got, g) < 1e-12, "{f}: {got} vs {g}");
        let lab_g = v["lab_geometric_mean_s"].as_f64().unwrap();
        let tag = format!("{:.0}", 10.0 * f);
        measured::record(&format!("calibrate05.verify_tf_0_{tag}"), g);
        measured::record(&format!("calibrate05.lab_tf_0_{tag}"), lab_g);
        sims.push((f, g));
    }
    for p in per {
        let f = p["stress_fraction"].as_f64().unwrap();
        let tag = format!("{:.0}", 10.0 * f);
        measured::record(
            &format!("calibrate05.grid_slope_0_{tag}"),
            p["grid_slope"].as_f64().unwrap(),
        );
        measured::record(
            &format!("calibrate05.grid_intercept_0_{tag}"),
            p["grid_intercept"].as_f64().unwrap(),
        );
    }
    let r = |k: &str, v: f64| measured::record(&format!("calibrate05.{k}"), v);
    r("beta2", beta2);
    r("beta2_se", fitted["beta2_se"].as_f64().unwrap());
    r("beta1_factor", (-c0).exp());
    r(
        "ln_beta1_factor_se",
        fitted["ln_beta1_scale_se"].as_f64().unwrap(),
    );
    r(
        "residual_sd",
        fitted["residual_sd"].as_f64().unwrap_or(f64::NAN),
    );
    r(
        "beta2_verified",
        lab["beta2_verified"].as_f64().unwrap_or(f64::NAN),
    );
    r("grid_rounds", lab["grid_rounds"].as_f64().unwrap());
    r("lab_slope", lab["line"]["fit"]["slope"].as_f64().unwrap());
    if let Some(s) = lab["simulated_line"]["slope"].as_f64() {
        r("model_slope", s);
    }
    r("trials", trials.len() as f64);
    r("wall_time_s", c["wall_time_s"].as_f64().unwrap());
    if let Some(cv) = lab["curve"].as_object() {
        for s in cv["simulated"].as_array().unwrap() {
            let seed = s["run"]
                .as_str()
                .unwrap()
                .rsplit('-')
                .next()
                .unwrap()
                .to_string();
            r(
                &format!("curve_rms_seed_{seed}"),
                s["rms_difference"].as_f64().unwrap(),
            );
            r(
                &format!("curve_mid_seed_{seed}"),
                s["shape"][5].as_f64().unwrap(),
            );
        }
        r("curve_mid_lab", cv["lab_shape"][5].as_f64().unwrap());
    }
}

#[test]
fn the_prediction_is_the_study_table() {
    let st = rows("study/study.csv");
    let failed = st.iter().filter(|r| r["failed"] == "1").count();
    let ucs: Vec<f64> = st.iter().map(|r| num(r, "ucs_pa")).collect();
    measured::record("calibrate05.study_cases", st.len() as f64);
    measured::record("calibrate05.study_failed", failed as f64);
    measured::record(
        "calibrate05.study_ucs_min_mpa",
        ucs.iter().copied().fold(f64::INFINITY, f64::min) / 1e6,
    );
    measured::record(
        "calibrate05.study_ucs_max_mpa",
        ucs.iter().copied().fold(0.0, f64::max) / 1e6,
    );
    let ln: Vec<f64> = st
        .iter()
        .filter(|r| r["failed"] == "1")
        .map(|r| num(r, "failure_time_s").ln())
        .collect();
    if !ln.is_empty() {
        measured::record(
            "calibrate05.study_tf_geo_mean",
            (ln.iter().sum::<f64>() / ln.len() as f64).exp(),
        );
    }
}
