//! `creep_law::fit_creep_record`, the fits the creep job reports: eq (2) and eq (7) on the
//! total strain from the end of loading, interval weights, sigma_f held at 0 for one stress
//! level, a second fit over the accelerating stage, and failures told in words.
//!
//! Oracles: synthetic curves from the closed forms of eq (2)/(7) with seeded noise (the true
//! parameters, and the identifiable viscoplastic rate `(sigma - sigma_f)/eta40`); model
//! selection by AIC on curves with and without acceleration; and a real creep curve
//! (`tests/data/creep_type_I_test_history.csv`, written by
//! `cargo run --release -- creep --type I --resolution test --out /tmp/x` at commit 924f861),
//! which eq (2) and eq (7) must describe.

mod measured;

use backfill_creep::creep_law::{
    Model, Params, StageBounds, StressHistory, fit_creep_record, response,
};
use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};

/// Eq (7) in MPa and h: total instantaneous strain 5e-3 at 5 MPa, Kelvin times 1 h and
/// ~20 h, k = 0.01/h, so k t reaches 2.5 at 250 h: accelerating creep.
const P7: [(&str, f64); 9] = [
    ("E1", 1000.0),
    ("E2", 2000.0),
    ("eta2", 2000.0),
    ("E3", 1500.0),
    ("eta30", 30000.0),
    ("alpha", 0.6),
    ("eta40", 2.0e6),
    ("k", 0.01),
    ("sigma_f", 2.0),
];
const P2: [(&str, f64); 7] = [
    ("E1", 1000.0),
    ("E2", 2000.0),
    ("eta2", 2000.0),
    ("E3", 1500.0),
    ("eta3", 30000.0),
    ("eta4", 2.0e6),
    ("sigma_f", 2.0),
];
const STRESS: f64 = 5.0;

/// Times sampled as the DEM samples them (PSC steps grow geometrically after the load, then
/// settle, then shorten before failure): 0, then 0.02 h x 1.5^i up to 12 % of the test (this
/// resolves the 1 h Kelvin time), an even grid to 88 %, and a dense one over the last 12 %.
fn times(t_end: f64) -> Vec<f64> {
    let mut t = vec![0.0];
    let mut g = 0.02;
    while g < 0.12 * t_end {
        t.push(g);
        g *= 1.5;
    }
    let from = t[t.len() - 1];
    t.extend((1..=60).map(|i| from + (0.88 * t_end - from) * i as f64 / 60.0));
    t.extend((1..=160).map(|i| t_end * (0.88 + 0.12 * i as f64 / 160.0)));
    t
}

/// Standard normal deviate by Box-Muller from two uniform (0, 1] deviates.
fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u = |rng: &mut ChaCha8Rng| ((rng.next_u64() >> 11) as f64 + 1.0) / (1u64 << 53) as f64;
    let (u1, u2) = (u(rng), u(rng));
    libm::sqrt(-2.0 * libm::log(u1)) * libm::cos(2.0 * std::f64::consts::PI * u2)
}

/// Strains of `p` at `ts` under STRESS, plus absolute Gaussian noise of `sd`.
fn strains(p: &Params, ts: &[f64], sd: f64, seed: u64) -> Vec<f64> {
    let h = StressHistory::constant(STRESS).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    ts.iter()
        .map(|&t| response(p, &h, t).unwrap().strain + sd * normal(&mut rng))
        .collect()
}

fn bounds(tertiary: f64) -> StageBounds {
    StageBounds {
        primary_end: None,
        tertiary_start: Some(tertiary),
    }
}

/// Noisy eq (7) data (noise 2e-6, 0.1 % of the creep strain of ~2e-3): every fitted
/// parameter but the held sigma_f and the conditional eta40 within 3 standard errors of the
/// truth, and the identifiable rate `(sigma - sigma_f)/eta40` likewise (a correct covariance
/// puts each deviation ~N(0, se^2); the seed is fixed). Also recorded: the relative error of
/// the rate.
#[test]
fn eq7_parameters_and_viscoplastic_rate_are_recovered_from_a_noisy_curve() {
    let p = Params::from_pairs(Model::Eq7, &P7).unwrap();
    let ts = times(250.0);
    let ys = strains(&p, &ts, 2e-6, 11);
    let h = StressHistory::constant(STRESS).unwrap();
    let rep = fit_creep_record(&ts, &ys, &h, &bounds(220.0));
    let law = rep.law(Model::Eq7).unwrap();
    let whole = law
        .whole
        .as_ref()
        .unwrap_or_else(|| panic!("{:?}", law.whole_failure));
    let mut worst = 0.0f64;
    for n in ["E1", "E2", "eta2", "E3", "eta30", "alpha", "k"] {
        let (got, se) = (*whole.params.get(n).unwrap(), *whole.stderr.get(n).unwrap());
        let z = (got - p.get(n).unwrap()).abs() / se;
        worst = worst.max(z);
        assert!(z < 3.0, "{n}: {got} +- {se}, true {}", p.get(n).unwrap());
    }
    assert_eq!(*whole.params.get("sigma_f").unwrap(), 0.0);
    let rate = law.viscoplastic_rate.unwrap();
    let truth = (STRESS - 2.0) / 2.0e6;
    let z = (rate.value - truth).abs() / rate.stderr;
    assert!(z < 3.0, "rate {rate:?}, true {truth}");
    println!("eq7 recovery: max |fit - true|/se {worst:.2}, rate {z:.2} se");
    measured::record(
        "creep_law_record.eq7_rate_rel_error",
        (rate.value / truth - 1.0).abs(),
    );
    measured::record("creep_law_record.eq7_max_z", worst.max(z));
    assert!(rep.failures().is_empty(), "{:?}", rep.failures());
}

/// Model selection: on accelerating eq (7) data eq (7) wins the accelerating-stage AIC by
/// more than 10 (strong evidence; eq (2) cannot accelerate); on stationary eq (2) data
/// (sigma > sigma_f, no acceleration) eq (2) is not worse than eq (7), over the whole curve
/// and over the same late window (eq (7) can only match it by k -> 0, alpha -> 1, and pays 2
/// per extra parameter; allowed 1 of slack for the noise).
#[test]
fn eq7_wins_on_an_accelerating_curve_and_eq2_is_not_worse_on_a_stationary_one() {
    let h = StressHistory::constant(STRESS).unwrap();
    let ts = times(250.0);
    let p7 = Params::from_pairs(Model::Eq7, &P7).unwrap();
    let rep = fit_creep_record(&ts, &strains(&p7, &ts, 2e-6, 3), &h, &bounds(220.0));
    let (a2, a7) = (
        rep.law(Model::Eq2).unwrap().accelerating.as_ref().unwrap(),
        rep.law(Model::Eq7).unwrap().accelerating.as_ref().unwrap(),
    );
    println!("accelerating: AIC eq7 {:.1}, eq2 {:.1}", a7.aic, a2.aic);
    assert!(a7.aic < a2.aic - 10.0);
    let verdict = rep.accelerating_verdict.as_deref().unwrap();
    assert!(verdict.starts_with("eq (7) describes"), "{verdict}");
    measured::record("creep_law_record.accelerating_daic", a2.aic - a7.aic);

    let p2 = Params::from_pairs(Model::Eq2, &P2).unwrap();
    let rep = fit_creep_record(&ts, &strains(&p2, &ts, 2e-6, 4), &h, &bounds(220.0));
    let w2 = rep.law(Model::Eq2).unwrap();
    let w7 = rep.law(Model::Eq7).unwrap();
    let (whole2, whole7) = (w2.whole.as_ref().unwrap(), w7.whole.as_ref().unwrap());
    let (acc2, acc7) = (
        w2.accelerating.as_ref().unwrap(),
        w7.accelerating.as_ref().unwrap(),
    );
    println!(
        "stationary: whole AIC eq2 {:.1} eq7 {:.1}; window eq2 {:.1} eq7 {:.1}",
        whole2.aic, whole7.aic, acc2.aic, acc7.aic
    );
    assert!(whole2.aic <= whole7.aic + 1.0);
    assert!(acc2.aic <= acc7.aic + 1.0);
    measured::record("creep_law_record.stationary_daic", whole7.aic - whole2.aic);
}

/// Failures are sentences naming the law and the reason, and never a panic.
#[test]
fn failures_say_why_in_words() {
    let h = StressHistory::constant(STRESS).unwrap();
    let p7 = Params::from_pairs(Model::Eq7, &P7).unwrap();
    let ts = times(250.0);
    let ys = strains(&p7, &ts, 0.0, 1);
    // no accelerating stage detected
    let rep = fit_creep_record(&ts, &ys, &h, &StageBounds::default());
    let m = rep
        .law(Model::Eq7)
        .unwrap()
        .accelerating_failure
        .clone()
        .unwrap();
    assert_eq!(
        m,
        "eq (7) not fitted to the accelerating stage: the stage detection found no \
         accelerating stage before failure"
    );
    assert!(rep.law(Model::Eq7).unwrap().whole.is_some());
    assert!(rep.accelerating_verdict.is_none());
    // an accelerating stage of 3 points
    let rep = fit_creep_record(&ts, &ys, &h, &bounds(ts[ts.len() - 3]));
    let m = rep
        .law(Model::Eq2)
        .unwrap()
        .accelerating_failure
        .clone()
        .unwrap();
    assert!(
        m.starts_with("eq (2) not fitted to the accelerating stage: only 3 points"),
        "{m}"
    );
    // a curve too short for the whole fit: both parts fail, each saying why
    let rep = fit_creep_record(&ts[..4], &ys[..4], &h, &bounds(ts[1]));
    let m = rep.law(Model::Eq7).unwrap().whole_failure.clone().unwrap();
    assert!(
        m.starts_with("eq (7) not fitted: the creep curve has 4 points"),
        "{m}"
    );
    assert_eq!(rep.failures().len(), 4, "{:?}", rep.failures());
    // bad data: times not increasing
    let mut bad = ts.clone();
    bad[5] = bad[4];
    let rep = fit_creep_record(&bad, &ys, &h, &bounds(220.0));
    let m = rep.law(Model::Eq2).unwrap().whole_failure.clone().unwrap();
    assert!(m.contains("strictly increasing"), "{m}");
    let json = serde_json::to_string(&rep).unwrap();
    assert!(json.contains("whole_failure"));
}

/// A real creep curve: the test-resolution Type-I run (one stage at 0.8 UCS, 895 equilibria
/// up to the last before failure). Its accelerating stage starts where that run's stage
/// detection put it (summary.json `tertiary_start_s`, an input here). Both laws must be
/// fitted, over the whole curve and over the accelerating stage, and eq (7), the law meant
/// for this shape, must describe it: R² above 0.9 in both (two thirds of the creep strain
/// come in the last tenth of the time; a law without acceleration leaves R² far lower). What
/// eq (2) achieves is recorded, not asserted: it is a finding, not a requirement. The
/// numbers are recorded for VALIDATION.md.
#[test]
fn both_laws_fit_the_test_type_i_creep_curve() {
    // The servo target of the run (0.8 x UCS 7.0906 MPa), as in its summary.json.
    let rep = fit_record_file(
        "creep_type_I_test_history.csv",
        5_672_494.671583038,
        2_086_030_075.621_033_4,
    );
    println!("{}", serde_json::to_string_pretty(&rep).unwrap());
    assert!(rep.failures().is_empty(), "{:?}", rep.failures());
    for law in &rep.laws {
        let (w, a) = (
            law.whole.as_ref().unwrap(),
            law.accelerating.as_ref().unwrap(),
        );
        let key = if law.model == Model::Eq2 {
            "eq2"
        } else {
            "eq7"
        };
        measured::record(&format!("creep_law_record.real_{key}_whole_r2"), w.r2);
        measured::record(&format!("creep_law_record.real_{key}_whole_rmse"), w.rmse);
        measured::record(&format!("creep_law_record.real_{key}_acc_aic"), a.aic);
        measured::record(&format!("creep_law_record.real_{key}_acc_rmse"), a.rmse);
        measured::record(&format!("creep_law_record.real_{key}_acc_r2"), a.r2);
        if law.model == Model::Eq7 {
            assert!(w.r2 > 0.9, "{key} whole r2 {}", w.r2);
            assert!(a.r2 > 0.9, "{key} accelerating r2 {}", a.r2);
        }
    }
    println!("{:?}", rep.accelerating_verdict);
    assert!(rep.accelerating_verdict.is_some());
}

/// The creep rows of a history file (columns PSC time, stage, stress, axial strain), up
/// to the last equilibrium (the last row is the lost one); a repeated time keeps its
/// first row.
fn read_record(path: &std::path::Path) -> (Vec<f64>, Vec<f64>) {
    let mut rdr = csv::Reader::from_path(path).unwrap();
    let (mut ts, mut ys) = (Vec::new(), Vec::new());
    let rows: Vec<csv::StringRecord> = rdr.records().map(|r| r.unwrap()).collect();
    for r in &rows[..rows.len() - 1] {
        if &r[1] == "0" {
            continue;
        }
        let t: f64 = r[0].parse().unwrap();
        if ts.last().is_some_and(|&l| t <= l) {
            continue;
        }
        ts.push(t);
        ys.push(r[3].parse::<f64>().unwrap());
    }
    (ts, ys)
}

/// `fit_creep_record` on the record `tests/data/<name>` at the constant `stress` (Pa),
/// its accelerating stage from `tertiary` (s).
fn fit_record_file(
    name: &str,
    stress: f64,
    tertiary: f64,
) -> backfill_creep::creep_law::CreepFitReport {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name);
    let (ts, ys) = read_record(&path);
    let h = StressHistory::constant(stress).unwrap();
    fit_creep_record(&ts, &ys, &h, &bounds(tertiary))
}

/// A default-resolution creep curve (`tests/data/creep_type_I_default_history.csv`: the
/// load and creep rows of `creep --type I` with `creep.eq_wave_floor = "after_crack"`,
/// β₂ = 54.8; 4 353 equilibria over 1.14e6 s, its accelerating stage from 1.03e6 s as its
/// stage detection found). Regression: at these times eq (7)'s accelerating-stage fit
/// walked to where exp(k t) is finite but its derivative in k is not, and every start was
/// lost ("the model is not finite at the start values"). Now every fit of both laws must
/// succeed with finite parameters and statistics; its R² is recorded, not asserted.
#[test]
fn both_laws_fit_a_default_resolution_creep_curve() {
    let rep = fit_record_file(
        "creep_type_I_default_history.csv",
        5_581_096.195_652_464,
        1_028_676.013_522_144_6,
    );
    assert!(rep.failures().is_empty(), "{:?}", rep.failures());
    for law in &rep.laws {
        for f in [
            law.whole.as_ref().unwrap(),
            law.accelerating.as_ref().unwrap(),
        ] {
            assert!(
                f.params.0.iter().all(|(_, v)| v.is_finite()),
                "{:?}",
                f.params
            );
            assert!(f.r2.is_finite() && f.aic.is_finite() && f.rmse.is_finite());
        }
        let key = if law.model == Model::Eq2 {
            "eq2"
        } else {
            "eq7"
        };
        let a = law.accelerating.as_ref().unwrap();
        measured::record(&format!("creep_law_record.default_{key}_acc_r2"), a.r2);
        measured::record(&format!("creep_law_record.default_{key}_acc_aic"), a.aic);
    }
    println!("{:?}", rep.accelerating_verdict);
    assert!(rep.accelerating_verdict.is_some());
}

/// A graded record (3 then 5 MPa from 100 h; eq (7) data, noise 2e-6): sigma_f is fitted,
/// not held, and recovered within 3 standard errors of the truth (2 MPa), as is eta40, which
/// a graded record makes identifiable.
#[test]
fn a_graded_record_fits_sigma_f() {
    let p = Params::from_pairs(Model::Eq7, &P7).unwrap();
    let h = StressHistory::staged(&[(3.0, 0.0), (STRESS, 100.0)]).unwrap();
    let ts = times(250.0);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let ys: Vec<f64> = ts
        .iter()
        .map(|&t| response(&p, &h, t).unwrap().strain + 2e-6 * normal(&mut rng))
        .collect();
    let rep = fit_creep_record(&ts, &ys, &h, &bounds(220.0));
    assert!(
        rep.sigma_f_rule.starts_with("fitted"),
        "{}",
        rep.sigma_f_rule
    );
    let whole = rep.law(Model::Eq7).unwrap().whole.as_ref().unwrap();
    let mut worst = 0.0f64;
    for n in ["sigma_f", "eta40", "k", "E1"] {
        let (got, se) = (*whole.params.get(n).unwrap(), *whole.stderr.get(n).unwrap());
        let z = (got - p.get(n).unwrap()).abs() / se;
        worst = worst.max(z);
        assert!(z < 3.0, "{n}: {got} +- {se}, true {}", p.get(n).unwrap());
    }
    println!(
        "graded: sigma_f {} +- {}",
        whole.params.get("sigma_f").unwrap(),
        whole.stderr.get("sigma_f").unwrap()
    );
    measured::record("creep_law_record.graded_max_z", worst);
}
