//! The `creep-law` command line, run as a binary: output format, values against closed forms
//! written out here by hand, fitting through files, and the bad-input messages.

mod measured;
use approx::assert_relative_eq;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_backfill-creep");

fn run(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(BIN).args(args).output().unwrap();
    (
        out.status.success(),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

const EQ7: [&str; 18] = [
    "--param",
    "E1=1000",
    "--param",
    "E2=2000",
    "--param",
    "eta2=2000",
    "--param",
    "E3=1500",
    "--param",
    "eta30=30000",
    "--param",
    "alpha=0.6",
    "--param",
    "eta40=2e6",
    "--param",
    "k=0.01",
    "--param",
    "sigma_f=2",
];
const EQ2: [&str; 14] = [
    "--param",
    "E1=1000",
    "--param",
    "E2=2000",
    "--param",
    "eta2=2000",
    "--param",
    "E3=1500",
    "--param",
    "eta3=30000",
    "--param",
    "eta4=2e6",
    "--param",
    "sigma_f=2",
];

fn eval(model: &str, params: &[&str], load: &[&str], times: &str) -> (bool, String, String) {
    let mut a = vec!["creep-law", "eval", "--model", model];
    a.extend_from_slice(params);
    a.extend_from_slice(load);
    a.extend_from_slice(&["--times", times]);
    run(&a)
}

fn rows(csv: &str) -> Vec<Vec<f64>> {
    csv.lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect()
}

/// Eq (7) with eq (4)'s t^alpha, by hand, S = 5 > sigma_f = 2.
fn eq7(t: f64) -> (f64, f64) {
    let s = 5.0;
    let x3 = 1500.0 * t.powf(0.6) / (30000.0 * 0.6);
    let e = s / 1000.0
        + s / 2000.0 * (1.0 - (-t).exp())
        + s / 1500.0 * (1.0 - (-x3).exp())
        + 3.0 / 2e6 * t * (0.01 * t).exp();
    let r = s / 2000.0 * (-t).exp()
        + s / 30000.0 * t.powf(-0.4) * (-x3).exp()
        + 3.0 / 2e6 * (1.0 + 0.01 * t) * (0.01 * t).exp();
    (e, r)
}

/// CSV header, 17 significant digits, `inf` for the t = 0 rate; values equal the hand-written
/// closed form to 1e-14 relative (both are a few ulp from exact; the printed 17 digits are
/// exact to 0.5 ulp).
#[test]
fn eval_prints_csv_with_17_digits() {
    let (ok, out, err) = eval("eq7", &EQ7, &["--stress", "5"], "0,0.001,1,10,100");
    assert!(ok, "{err}");
    let mut lines = out.lines();
    assert_eq!(lines.next(), Some("t,strain,strain_rate"));
    let first = lines.next().unwrap();
    assert!(first.ends_with(",inf"), "{first}");
    for field in out.lines().nth(2).unwrap().split(',') {
        let mantissa = field.split('e').next().unwrap().replace(['.', '-'], "");
        assert_eq!(mantissa.len(), 17, "{field}");
    }
    let mut worst = 0.0f64;
    for row in rows(&out) {
        let (e, r) = eq7(row[0]);
        worst = worst.max(((row[1] - e) / e).abs());
        assert!(
            approx::relative_eq!(row[1], e, max_relative = 1e-14),
            "t={}: {} vs {e}",
            row[0],
            row[1]
        );
        if row[0] > 0.0 {
            worst = worst.max(((row[2] - r) / r).abs());
            assert!(
                approx::relative_eq!(row[2], r, max_relative = 1e-14),
                "t={}: {} vs {r}",
                row[0],
                row[2]
            );
        }
    }
    println!("CLI eval vs hand closed form: max rel error {worst:.2e}");
    measured::record("creep_law_cli.eval", worst);
}

/// --stages: eq (2) two-stage Boltzmann superposition by hand (S = 1.5 then 5 from t = 50).
#[test]
fn eval_stages_superpose() {
    let (ok, out, err) = eval("eq2", &EQ2, &["--stages", "1.5@0,5@50"], "10,50,80");
    assert!(ok, "{err}");
    let mut worst = 0.0f64;
    let kv = |ds: f64, e: f64, eta: f64, tau: f64| ds / e * (1.0 - (-e * tau / eta).exp());
    for row in rows(&out) {
        let t = row[0];
        let mut e = kv(1.5, 2000.0, 2000.0, t) + kv(1.5, 1500.0, 30000.0, t);
        let s = if t >= 50.0 {
            e += kv(3.5, 2000.0, 2000.0, t - 50.0) + kv(3.5, 1500.0, 30000.0, t - 50.0);
            e += 3.0 / 2e6 * (t - 50.0);
            5.0
        } else {
            1.5
        };
        e += s / 1000.0;
        worst = worst.max(((row[1] - e) / e).abs());
        assert!(
            approx::relative_eq!(row[1], e, max_relative = 1e-14),
            "t={t}: {} vs {e}",
            row[1]
        );
    }
    println!("CLI eval --stages vs hand superposition: max rel error {worst:.2e}");
    measured::record("creep_law_cli.stages", worst);
}

fn write(name: &str, text: &str) -> String {
    let p = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

/// Fit through the CLI: JSON with every documented key; eq (2) data made by hand are
/// recovered to 1e-6 relative; a `stress` column gives joint curves and sigma_f.
#[test]
fn fit_prints_json_report() {
    let eq2 = |s: f64, t: f64| {
        s / 1000.0
            + s / 2000.0 * (1.0 - (-t).exp())
            + s / 1500.0 * (1.0 - (-t / 20.0).exp())
            + (s - 2.0f64).max(0.0) / 2e6 * t
    };
    let ts: Vec<f64> = (0..80)
        .map(|i| 0.05 * 4000f64.powf(i as f64 / 79.0))
        .collect();
    let mut one = String::from("t,strain,note\n");
    let mut many = String::from("stress,t,strain\n");
    for &t in &ts {
        one.push_str(&format!("{t:e},{:e},x\n", eq2(5.0, t)));
    }
    for s in [1.5, 3.5, 5.0] {
        for &t in &ts {
            many.push_str(&format!("{s},{t:e},{:e}\n", eq2(s, t)));
        }
    }
    let f1 = write("fit_one.csv", &one);
    let (ok, out, err) = run(&[
        "creep-law",
        "fit",
        &f1,
        "--model",
        "eq2",
        "--stress",
        "5",
        "--fix",
        "sigma_f=2",
        "--weights",
        "absolute",
    ]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for key in [
        "model",
        "params",
        "stderr",
        "correlation",
        "chi2",
        "r2",
        "rmse",
        "aic",
        "n",
    ] {
        assert!(v.get(key).is_some(), "missing {key}: {out}");
    }
    assert_eq!(v["model"], "eq2");
    assert_eq!(v["n"], 80);
    assert_eq!(v["stderr"]["sigma_f"], 0.0);
    let mut worst_fit = 0.0f64;
    for (n, want) in [
        ("E1", 1000.0),
        ("E2", 2000.0),
        ("eta2", 2000.0),
        ("E3", 1500.0),
        ("eta3", 30000.0),
        ("eta4", 2e6),
        ("sigma_f", 2.0),
    ] {
        let got = v["params"][n].as_f64().unwrap();
        worst_fit = worst_fit.max(((got - want) / want).abs());
        assert!(
            approx::relative_eq!(got, want, max_relative = 1e-6),
            "{n}: {got}"
        );
    }
    // one graded record (--stages): 1.5 then 5 from t = 50, by hand superposition
    let kv = |ds: f64, e: f64, eta: f64, tau: f64| ds / e * (1.0 - (-e * tau / eta).exp());
    let mut graded = String::from("t,strain\n");
    for &t in &ts {
        let mut e = kv(1.5, 2000.0, 2000.0, t) + kv(1.5, 1500.0, 30000.0, t);
        let s = if t >= 50.0 {
            e += kv(3.5, 2000.0, 2000.0, t - 50.0) + kv(3.5, 1500.0, 30000.0, t - 50.0);
            e += 3.0 / 2e6 * (t - 50.0);
            5.0
        } else {
            1.5
        };
        graded.push_str(&format!("{t:e},{:e}\n", e + s / 1000.0));
    }
    let fg = write("fit_graded.csv", &graded);
    let (ok, out, err) = run(&[
        "creep-law",
        "fit",
        &fg,
        "--model",
        "eq2",
        "--stages",
        "1.5@0,5@50",
        "--fix",
        "sigma_f=2",
    ]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let eta4 = v["params"]["eta4"].as_f64().unwrap();
    assert_relative_eq!(eta4, 2e6, max_relative = 1e-6);
    println!(
        "CLI fit: eq2 max rel parameter error {worst_fit:.2e}; graded eta4 {:.2e}",
        (eta4 / 2e6 - 1.0).abs()
    );
    measured::record("creep_law_cli.fit_eq2", worst_fit);
    measured::record("creep_law_cli.fit_graded_eta4", (eta4 / 2e6 - 1.0).abs());
    let f2 = write("fit_many.csv", &many);
    let (ok, out, err) = run(&["creep-law", "fit", &f2, "--model", "eq2"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let sf = v["params"]["sigma_f"].as_f64().unwrap();
    println!(
        "CLI fit, stress column: sigma_f rel error {:.2e}",
        (sf / 2.0 - 1.0).abs()
    );
    measured::record("creep_law_cli.fit_sigma_f", (sf / 2.0 - 1.0).abs());
    assert_relative_eq!(sf, 2.0, max_relative = 1e-6);
    // --stress alongside a stress column is not needed and does not change the fit
    let (ok, out2, err) = run(&["creep-law", "fit", &f2, "--model", "eq2", "--stress", "5"]);
    assert!(ok, "{err}");
    assert_eq!(out, out2);
}

fn fails_with(args: &[&str], needles: &[&str]) {
    let (ok, out, err) = run(args);
    assert!(!ok, "expected failure, got {out}");
    for n in needles {
        assert!(err.contains(n), "message {err:?} does not name {n:?}");
    }
}

#[test]
fn bad_input_is_named() {
    let base = ["creep-law", "eval", "--model", "eq2"];
    let with = |extra: &[&str]| -> Vec<String> {
        base.iter().chain(extra).map(|s| s.to_string()).collect()
    };
    let call = |v: Vec<String>, needles: &[&str]| {
        let r: Vec<&str> = v.iter().map(|s| s.as_str()).collect();
        fails_with(&r, needles)
    };
    // missing parameter
    call(
        with(&["--param", "E1=1", "--stress", "1", "--times", "1"]),
        &["missing", "E2"],
    );
    // unknown parameter
    let mut p: Vec<&str> = EQ2.to_vec();
    p.extend(["--param", "E9=3", "--stress", "1", "--times", "1"]);
    call(with(&p), &["E9", "unknown"]);
    // non-positive modulus
    let mut p: Vec<&str> = EQ2.to_vec();
    p[1] = "E1=-5";
    p.extend(["--stress", "1", "--times", "1"]);
    call(with(&p), &["E1", "(0, inf)"]);
    // non-positive viscosity
    let mut p: Vec<&str> = EQ2.to_vec();
    p[5] = "eta2=0";
    p.extend(["--stress", "1", "--times", "1"]);
    call(with(&p), &["eta2", "(0, inf)"]);
    // non-increasing times
    let mut p: Vec<&str> = EQ2.to_vec();
    p.extend(["--stress", "1", "--times", "1,3,2"]);
    call(with(&p), &["times", "increasing"]);
    // alpha outside (0, 1]
    for a in ["alpha=1.5", "alpha=0"] {
        let mut p = vec!["creep-law", "eval", "--model", "eq7"];
        let mut q = EQ7.to_vec();
        q[11] = a;
        p.extend(q);
        p.extend(["--stress", "1", "--times", "1"]);
        fails_with(&p, &["alpha", "(0, 1]"]);
    }
    // stages not starting at 0
    let mut p: Vec<&str> = EQ2.to_vec();
    p.extend(["--stages", "1@5", "--times", "1"]);
    call(with(&p), &["stages", "T1 = 0"]);
    // unreadable data
    fails_with(
        &[
            "creep-law",
            "fit",
            "/nonexistent/creep.csv",
            "--model",
            "eq2",
            "--stress",
            "1",
        ],
        &["/nonexistent/creep.csv"],
    );
    let f = write("bad_cols.csv", "time,eps\n1,2\n");
    fails_with(
        &["creep-law", "fit", &f, "--model", "eq2", "--stress", "1"],
        &["`t` column"],
    );
    let f = write("bad_num.csv", "t,strain\n1,0.1\n2,abc\n");
    fails_with(
        &["creep-law", "fit", &f, "--model", "eq2", "--stress", "1"],
        &["line 3", "strain", "abc"],
    );
    let f = write("bad_order.csv", "t,strain\n1,0.1\n0.5,0.2\n");
    fails_with(
        &[
            "creep-law",
            "fit",
            &f,
            "--model",
            "eq2",
            "--stress",
            "1",
            "--fix",
            "sigma_f=0",
        ],
        &["times", "increasing"],
    );
    // one stress level with sigma_f free
    let f = write("one_level.csv", "t,strain\n1,0.1\n2,0.2\n3,0.3\n");
    fails_with(
        &["creep-law", "fit", &f, "--model", "eq7", "--stress", "1"],
        &["sigma_f"],
    );
    // unknown model
    fails_with(
        &[
            "creep-law",
            "eval",
            "--model",
            "eq9",
            "--stress",
            "1",
            "--times",
            "1",
        ],
        &["eq9"],
    );
}
