//! `calibrate-psc` from the command line (issue 13, point 3).
//!
//! * **Bad input** is refused before any genesis, naming the argument and the range.
//! * **A small calibration** (test resolution, seed 1, the β₂ grid 50, 55, 60 given, no
//!   verification), its target given as a lab creep record (`--lab`, issue 31: two
//!   tests whose line passes 1 d at 0.8 of the UCS): every trial is in trials.csv; the
//!   line and the β₂ at the target in calibration.json are recomputed here from
//!   trials.csv by the textbook least-squares formulas (the oracle: the same numbers by
//!   an independent computation, to 1e-9 relative, round-off of ~15 sums), and so are
//!   the lab step's β₂ and β₁ factor (its grid at the second lab fraction, 0.9, and
//!   the exact two-fraction solution of `ln t = a_i + b_i β₂ + c`, to 1e-8); the figure
//!   parses and draws the fit; run again into the same folder, every trial is read
//!   from its stored record and the fit is the same to the bit. The trials run the faster
//!   equilibrium option (`eq_wave_floor = "after_crack"`, criterion "both", given by
//!   `--scenario`): what is checked is the command's arithmetic and files, not the
//!   equilibrium setting, and the option is a third of the default's cycles.
//!
//! Cost: one test-resolution genesis and UCS, six creep runs on two threads (~1.5 min).

mod measured;

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_backfill-creep"))
}

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("bc-calibrate01-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[rstest::rstest]
#[case(&["--stress-fraction", "1.5"], "--stress-fraction", "accepted: (0, 1)")]
#[case(&["--stress-fraction", "0"], "--stress-fraction", "accepted: (0, 1)")]
#[case(&["--target-time", "soon"], "--target-time", "not a duration")]
#[case(&["--target-time=-1d"], "--target-time", "accepted: a finite duration > 0")]
#[case(&["--target-time", "infd"], "--target-time", "accepted: a finite duration > 0")]
#[case(&["--seeds", "0"], "--seeds", "accepted: 1 to 1000")]
#[case(&["--beta2=30,-2,40"], "--beta2 (value 2)", "accepted: 0 to 500")]
#[case(&["--jobs", "0"], "--jobs", "accepted: 1 to 256")]
#[case(&["--lab", "x.csv", "--stress-fraction", "0.7"], "--stress-fraction", "cannot be used with")]
#[case(&["--lab", "/nonexistent/lab.csv"], "lab.csv", "")]
#[case(&["--lab-curve", "examples/own-backfill/creep_curve_0.8.csv"], "--lab", "required")]
#[case(
    &["--lab", "examples/own-backfill/creep_tests.csv", "--lab-curve", "@curve-at-0.75"],
    "--lab-curve",
    "not among the lab record's"
)]
fn bad_input_is_refused_naming_the_argument(
    #[case] args: &[&str],
    #[case] field: &str,
    #[case] words: &str,
) {
    // Each case its own folder (the cases run in parallel).
    let out = out_dir(&format!("bad-{}", args.join("_").replace('/', "|")));
    // `@curve-at-0.75`: a lab creep curve at a fraction the lab record does not hold (the
    // worked example's 0.8 curve, relabelled), written beside the output folder.
    let curve = out.with_extension("curve_0.75.csv");
    let args: Vec<String> = args
        .iter()
        .map(|a| match *a {
            "@curve-at-0.75" => {
                let text =
                    std::fs::read_to_string("examples/own-backfill/creep_curve_0.8.csv").unwrap();
                std::fs::write(&curve, text.replace("\n0.8,", "\n0.75,")).unwrap();
                curve.display().to_string()
            }
            a => a.to_string(),
        })
        .collect();
    let o = bin()
        .args(["calibrate-psc", "--type", "I", "--resolution", "test"])
        .args(&args)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{args:?} was accepted");
    assert!(
        err.contains(field) && err.contains(words),
        "{args:?}: expected `{field}` and `{words}` in: {err}"
    );
    // Refused before any genesis: no specimen was built.
    assert!(!out.join("specimens").exists());
}

/// Least squares of y on x by the textbook formulas: (a, b, residual sd).
fn least_squares(pts: &[(f64, f64)]) -> (f64, f64, f64) {
    let n = pts.len() as f64;
    let (sx, sy) = pts.iter().fold((0.0, 0.0), |s, p| (s.0 + p.0, s.1 + p.1));
    let (sxx, sxy) = pts
        .iter()
        .fold((0.0, 0.0), |s, p| (s.0 + p.0 * p.0, s.1 + p.0 * p.1));
    let b = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    let a = (sy - b * sx) / n;
    let sse: f64 = pts.iter().map(|p| (p.1 - a - b * p.0).powi(2)).sum();
    (a, b, (sse / (n - 2.0)).sqrt())
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn small_calibration_fits_its_trials() {
    let out = out_dir("small");
    std::fs::create_dir_all(&out).unwrap();
    let scenario = out.join("fast.toml");
    // The shipped default scenario with the faster equilibrium option, a coarser PSC step
    // (psc.fis divisor 2, about half the corrosion steps) and the UCS test and the load
    // at 0.3 /s instead of 0.1 /s: what is checked is the command's arithmetic and files,
    // not the equilibrium, the step control or the rates.
    let base = read(&Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/creep_default.toml"));
    let fast = base
        .replacen(
            "eq_wave_floor = \"every\"",
            "eq_wave_floor = \"after_crack\"",
            1,
        )
        .replacen("criterion = \"average\"", "criterion = \"both\"", 1)
        .replacen(
            "control = { mode = \"psc_fis\", divisor = 4, growth = 2.0 }",
            "control = { mode = \"psc_fis\", divisor = 2, growth = 2.0 }",
            1,
        )
        .replace("strain_rate_per_s = 0.1", "strain_rate_per_s = 0.3");
    assert!(
        base.contains("eq_wave_floor = \"every\"")
            && base.contains("criterion = \"average\"")
            && base.contains("control = { mode = \"psc_fis\", divisor = 4, growth = 2.0 }")
            && base.matches("strain_rate_per_s = 0.1").count() == 2,
        "examples/creep_default.toml no longer has the four settings"
    );
    std::fs::write(&scenario, fast).unwrap();
    // The target as a lab record (issue 31): two tests, at 0.8 of the UCS in 1 d (the
    // reference: the lower middle fraction, where the line passes 1 d) and at 0.9 in
    // e⁻³ d, so the lab line's slope is −30 per unit fraction. No verification: the
    // lab step adds only the grid at 0.9, and β₂ and β₁ from the two grid lines,
    // checked below.
    let lab_file = out.join("lab.csv");
    std::fs::write(
        &lab_file,
        format!(
            "stress_fraction,time_to_failure_s\n0.8,86400\n0.9,{:e}\n",
            86_400f64 * (-3f64).exp()
        ),
    )
    .unwrap();
    let run = || {
        bin()
            .args([
                "calibrate-psc",
                "--type",
                "I",
                "--resolution",
                "test",
                "--seeds",
                "1",
                "--beta2",
                "50,55,60",
                "--no-verify",
                // Three trials per batch: on 2 cores three threads end a batch sooner
                // than two rounds of two (the results do not depend on the threads).
                "--jobs",
                "3",
            ])
            .arg("--scenario")
            .arg(&scenario)
            .arg("--lab")
            .arg(&lab_file)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap()
    };
    let o = run();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");

    let mut rd = csv::Reader::from_path(out.join("trials.csv")).unwrap();
    let head: Vec<String> = rd.headers().unwrap().iter().map(String::from).collect();
    let col = |n: &str| head.iter().position(|h| h == n).unwrap();
    // The grid at the reference fraction 0.8, and the lab step's grid at 0.9.
    let (mut pts, mut pts_09) = (Vec::new(), Vec::new());
    for r in rd.records() {
        let r = r.unwrap();
        let f: f64 = r[col("stress_fraction")].parse().unwrap();
        let role = &r[col("role")];
        assert!(
            (role == "grid" && f == 0.8) || (role == "lab-grid" && f == 0.9),
            "{role} at {f}"
        );
        assert_eq!(&r[col("status")], "failed", "every grid trial fails");
        let b: f64 = r[col("beta2")].parse().unwrap();
        let tf: f64 = r[col("failure_time_s")].parse().unwrap();
        let ln: f64 = r[col("ln_failure_time")].parse().unwrap();
        assert!((ln - tf.ln()).abs() < 1e-12);
        if f == 0.8 { &mut pts } else { &mut pts_09 }.push((b, tf.ln()));
    }
    for p in [&pts, &pts_09] {
        let mut betas: Vec<f64> = p.iter().map(|p| p.0).collect();
        betas.sort_by(f64::total_cmp);
        assert_eq!(betas, vec![50.0, 55.0, 60.0]);
    }

    let (a, b, sd) = least_squares(&pts);
    let j: serde_json::Value = serde_json::from_str(&read(&out.join("calibration.json"))).unwrap();
    let rel = |x: f64, y: f64| (x - y).abs() / y.abs().max(1e-300);
    let fit = &j["fit"];
    assert!(rel(fit["slope"].as_f64().unwrap(), b) < 1e-9, "{fit}");
    assert!(rel(fit["intercept"].as_f64().unwrap(), a) < 1e-9, "{fit}");
    assert!((fit["residual_sd"].as_f64().unwrap() - sd).abs() < 1e-9);
    let target = 86_400f64;
    let beta_star = (target.ln() - a) / b;
    let got = j["beta2_at_target"].as_f64().unwrap();
    assert!(rel(got, beta_star) < 1e-9, "{got} vs {beta_star}");
    assert!(b < 0.0, "t_f must fall as beta2 rises: slope {b}");
    // The lab step: with two fractions the model ln t = a_i + b_i β₂ + c through both
    // lab times is exact: β₂ = ((y₁ − a₁) − (y₂ − a₂))/(b₁ − b₂), c = y₁ − a₁ − b₁ β₂,
    // and the factor on β₁ is e^{−c}; at the β₂ rounded to 0.1, c is the mean of
    // y_i − a_i − b_i β₂ᵥ.
    let l = &j["lab"];
    assert_eq!(l["reference_fraction"].as_f64().unwrap(), 0.8);
    assert!(rel(l["reference_time_s"].as_f64().unwrap(), 86_400.0) < 1e-12);
    let slope_lab = l["line"]["fit"]["slope"].as_f64().unwrap();
    assert!(rel(slope_lab, -30.0) < 1e-9, "{slope_lab}");
    let (a9, b9, _) = least_squares(&pts_09);
    let (y8, y9) = (86_400f64.ln(), 86_400f64.ln() - 3.0);
    let beta2_lab = ((y8 - a) - (y9 - a9)) / (b - b9);
    let c = y8 - a - b * beta2_lab;
    let f = &l["fitted"];
    assert!(rel(f["beta2"].as_f64().unwrap(), beta2_lab) < 1e-8, "{f}");
    assert!(
        (f["ln_beta1_scale"].as_f64().unwrap() + c).abs() < 1e-8,
        "{f}"
    );
    assert!(f["residual_sd"].is_null(), "two tests: an exact fit");
    assert_eq!(
        l["grid_rounds"].as_u64().unwrap(),
        1,
        "a given grid is not re-centred"
    );
    if (0.0..=500.0).contains(&beta2_lab) {
        let bv = (beta2_lab * 10.0).round() / 10.0;
        assert_eq!(l["beta2_verified"].as_f64().unwrap(), bv);
        let cv = ((y8 - a - b * bv) + (y9 - a9 - b9 * bv)) / 2.0;
        let sv = (-cv).exp();
        assert!(rel(l["beta1_scale_verified"].as_f64().unwrap(), sv) < 1e-8);
        // calibrated_scenario.toml: the base scenario with the verified pair in its
        // overrides, loadable as a creep scenario; its specimen's β₁ is Table 1's × the
        // factor.
        let cs =
            backfill_creep::io::input::creep_scenario::load(&out.join("calibrated_scenario.toml"))
                .unwrap();
        let spec = cs.specimen_spec("calibrated").unwrap().unwrap();
        let table1 = backfill_creep::specimen::spec::SpecimenSpec::preset(
            backfill_creep::specimen::spec::SpecimenType::I,
            backfill_creep::specimen::spec::Resolution::Test,
        );
        for (got, base) in [
            (&spec.cement_bond, &table1.cement_bond),
            (&spec.phyllite_bond, &table1.phyllite_bond),
        ] {
            let (g, b0) = (got.psc.unwrap(), base.psc.unwrap());
            assert_eq!(g.beta2, bv);
            assert!(rel(g.beta1_m_s, b0.beta1_m_s * sv) < 1e-8, "{g:?}");
        }
    } else {
        assert!(l["beta2_verified"].is_null());
        assert!(l["note"].as_str().unwrap().contains("outside 0 to 500"));
    }
    assert!(
        l["verification"].as_array().unwrap().is_empty(),
        "--no-verify"
    );
    measured::record(
        "calibrate01.lab_beta2_test_seed1",
        f["beta2"].as_f64().unwrap(),
    );
    measured::record("calibrate01.slope_test_seed1", b);
    measured::record("calibrate01.beta2_test_seed1", got);
    measured::record("calibrate01.residual_sd_test_seed1", sd);

    // The figure: an SVG with the fitted line's legend entry.
    let svg = read(&out.join("calibration.svg"));
    let doc = roxmltree::Document::parse(&svg).unwrap();
    assert!(
        doc.descendants().any(|n| n
            .text()
            .is_some_and(|t| t.trim().starts_with("fit: ln t_f"))),
        "no fitted line in calibration.svg"
    );

    // Run again into the same folder: every trial is taken from its trial.json (same
    // scenario, same build), and the calibration is the same to the bit.
    let o = run();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert_eq!(
        err.matches("done in an earlier sitting").count(),
        6,
        "{err}"
    );
    let j2: serde_json::Value = serde_json::from_str(&read(&out.join("calibration.json"))).unwrap();
    assert_eq!(j2["lab"]["fitted"], j["lab"]["fitted"]);
    assert_eq!(j2["fit"], j["fit"]);
}
