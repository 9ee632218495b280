//! The shipped β₂ of each calibrated resolution is the one its shipped calibration found
//! (issue 13, point 3).
//!
//! `validation/calibration/` holds the record of the run that set the test resolution's
//! β₂:
//!
//! ```sh
//! backfill-creep calibrate-psc --type I --resolution test --stress-fraction 0.8 \
//!     --target-time 1d --seeds 3 --other-type --out out/calibrate-psc-type-I-test
//! ```
//!
//! and `validation/calibration-default/` the default resolution's (its command is in
//! VALIDATION.md, "PSC time scale"; its base scenario is `scenario.toml` there). Each has
//! the run's trials.csv, calibration.json and calibration.svg. This test reads each
//! record, recomputes the fit from its trials.csv by the textbook least-squares formulas
//! (1e-9 relative: round-off of ~15 sums), and checks that:
//! * the resolution preset's β₂ ([`Resolution::calibrated_beta2`]) is the verified value
//!   of the record;
//! * the calibration case (every seed at that β₂) has a geometric seed-mean t_f within
//!   2× of the target (the issue's bar), and the arithmetic mean is reported;
//! * VALIDATION.md's trial table of the record is its trials.csv, and every number
//!   VALIDATION.md quotes from the record is recorded for its check.

mod measured;

use backfill_creep::specimen::spec::Resolution;
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn shipped_beta2_is_the_calibrated_one() {
    check_record(
        Resolution::Test,
        "validation/calibration",
        "calibrate02",
        "calibration-trials",
    );
}

#[test]
fn default_resolution_beta2_is_its_calibrated_one() {
    check_record(
        Resolution::Default,
        "validation/calibration-default",
        "calibrate02.default",
        "calibration-trials-default",
    );
}

/// Check one resolution's record in `dir`: its numbers go to `keys.*`, its trial table
/// in VALIDATION.md sits between `<!--marker-->` and `<!--/marker-->`.
fn check_record(resolution: Resolution, dir: &str, keys: &str, marker: &str) {
    let record = root().join(dir);
    let shipped = resolution.calibrated_beta2();
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(record.join("calibration.json")).unwrap())
            .unwrap();
    assert_eq!(
        j["resolution"].as_str(),
        Some(format!("{resolution:?}").to_lowercase().as_str()),
        "the record of {dir} is not at the {resolution:?} resolution"
    );
    let target = j["target_time_s"].as_f64().unwrap();
    let verified = j["beta2_verified"]
        .as_f64()
        .expect("the record found a beta2");
    assert_eq!(
        shipped, verified,
        "the {resolution:?} preset must ship the calibrated beta2"
    );

    // The fit, recomputed from trials.csv.
    let mut rd = csv::Reader::from_path(record.join("trials.csv")).unwrap();
    let head: Vec<String> = rd.headers().unwrap().iter().map(String::from).collect();
    let col = |n: &str| head.iter().position(|h| h == n).unwrap();
    let mut grid = Vec::new();
    let mut verify = Vec::new();
    let mut other = Vec::new();
    for r in rd.records() {
        let r = r.unwrap();
        let tf: Option<f64> = r[col("failure_time_s")].parse().ok();
        let b: f64 = r[col("beta2")].parse().unwrap();
        match &r[col("role")] {
            "grid" => grid.extend(tf.map(|t| (b, t.ln()))),
            "verify" => verify.push(tf.expect("a verification trial failed to fail")),
            "other-type" => other.extend(tf),
            _ => {}
        }
    }
    let n = grid.len() as f64;
    let (sx, sy) = grid.iter().fold((0.0, 0.0), |s, p| (s.0 + p.0, s.1 + p.1));
    let (sxx, sxy) = grid
        .iter()
        .fold((0.0, 0.0), |s, p| (s.0 + p.0 * p.0, s.1 + p.0 * p.1));
    let b = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    let a = (sy - b * sx) / n;
    let sd = (grid
        .iter()
        .map(|p| (p.1 - a - b * p.0).powi(2))
        .sum::<f64>()
        / (n - 2.0))
        .sqrt();
    let rel = |x: f64, y: f64| (x - y).abs() / y.abs();
    assert!(rel(j["fit"]["slope"].as_f64().unwrap(), b) < 1e-9);
    assert!(rel(j["fit"]["intercept"].as_f64().unwrap(), a) < 1e-9);
    let star = (target.ln() - a) / b;
    assert!(rel(j["beta2_at_target"].as_f64().unwrap(), star) < 1e-9);
    assert!((verified - (star * 10.0).round() / 10.0).abs() < 1e-12);

    let geo = |v: &[f64]| (v.iter().map(|t| t.ln()).sum::<f64>() / v.len() as f64).exp();
    let g = geo(&verify);
    let m = verify.iter().sum::<f64>() / verify.len() as f64;
    eprintln!(
        "beta2* {star:.2}, slope {b:.4}, residual sd {sd:.3}; verification: geometric mean \
         {g:.3e} s (x{:.2}), arithmetic {m:.3e} s (x{:.2}) of the target {target:e} s",
        g / target,
        m / target
    );
    for (k, v) in [
        (&format!("{keys}.beta2_star"), star),
        (&format!("{keys}.beta2_se"), j["beta2_se"].as_f64().unwrap()),
        (
            &format!("{keys}.beta2_scatter"),
            j["beta2_seed_scatter"].as_f64().unwrap(),
        ),
        (&format!("{keys}.slope"), b),
        (
            &format!("{keys}.slope_se"),
            j["fit"]["slope_se"].as_f64().unwrap(),
        ),
        (&format!("{keys}.residual_sd"), sd),
        (&format!("{keys}.r2"), j["fit"]["r2"].as_f64().unwrap()),
        (&format!("{keys}.verify_geo_over_target"), g / target),
        (&format!("{keys}.verify_mean_over_target"), m / target),
        (
            &format!("{keys}.verify_min_s"),
            verify.iter().copied().fold(f64::INFINITY, f64::min),
        ),
        (
            &format!("{keys}.verify_max_s"),
            verify.iter().copied().fold(0.0, f64::max),
        ),
    ] {
        measured::record(k, v);
    }
    if !other.is_empty() {
        measured::record(
            &format!("{keys}.other_geo_over_target"),
            geo(&other) / target,
        );
        measured::record(&format!("{keys}.other_failed"), other.len() as f64);
    }
    measured::record(
        &format!("{keys}.wall_time_s"),
        j["wall_time_s"].as_f64().unwrap(),
    );
    // VALIDATION.md's trial table is the record's trials.csv (4 significant digits).
    let doc = std::fs::read_to_string(root().join("VALIDATION.md")).unwrap();
    let start = doc
        .find(&format!("<!--{marker}-->"))
        .expect("table start marker");
    let end = doc
        .find(&format!("<!--/{marker}-->"))
        .expect("table end marker");
    let rows: Vec<Vec<String>> = doc[start..end]
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| role") && !l.starts_with("| ---"))
        .map(|l| {
            l.trim_matches('|')
                .split('|')
                .map(|c| c.trim().to_string())
                .collect()
        })
        .collect();
    let mut rd = csv::Reader::from_path(record.join("trials.csv")).unwrap();
    let recs: Vec<csv::StringRecord> = rd.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), recs.len(), "one table row per trial");
    for (row, r) in rows.iter().zip(&recs) {
        assert_eq!(row[0], &r[col("role")]);
        assert_eq!(row[1], &r[col("type")]);
        assert_eq!(
            row[2].parse::<f64>().unwrap(),
            r[col("beta2")].parse::<f64>().unwrap()
        );
        assert_eq!(row[3], &r[col("seed")]);
        let tf: f64 = r[col("failure_time_s")].parse().unwrap();
        let shown: f64 = row[4].parse().unwrap();
        assert!(rel(shown, tf) < 5e-4, "{row:?} vs {tf}");
    }

    assert!(
        (0.5..=2.0).contains(&(g / target)),
        "the calibration case's geometric seed-mean t_f {g:e} s is not within 2x of {target:e} s"
    );
}
