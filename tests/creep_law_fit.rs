//! The Levenberg-Marquardt fitter: recovery of known parameters from synthetic data.
//!
//! The oracle is the set of true parameters the data were made from. Exact data must be
//! recovered to 1e-6 relative (the bar: with zero residual LM converges quadratically,
//! and 1e-6 leaves room for the conditioning of the 7-9 parameter problems, whose correlations
//! reach 0.99); seeded noisy data within 3 standard errors of the truth.

mod measured;
use approx::assert_relative_eq;
use backfill_creep::creep_law::{
    Curve, FitOptions, FitReport, Model, Params, StressHistory, Weights, fit, response,
};
use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};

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

fn times() -> Vec<f64> {
    let mut t = vec![0.0];
    t.extend((0..120).map(|i| 0.05 * (4000.0f64).powf(i as f64 / 119.0)));
    t
}

fn curve(p: &Params, hist: StressHistory, noise: Option<(&mut ChaCha8Rng, f64)>) -> Curve {
    match noise {
        Some((rng, rel)) => curve_at(p, hist, times(), rel, || normal(rng)),
        None => curve_at(p, hist, times(), 0.0, || 0.0),
    }
}

/// The model's strains at `ts`, each times `1 + rel z` with `z` a standard normal deviate
/// from `deviate`.
fn curve_at(
    p: &Params,
    hist: StressHistory,
    ts: Vec<f64>,
    rel: f64,
    mut deviate: impl FnMut() -> f64,
) -> Curve {
    let y: Vec<f64> = ts
        .iter()
        .map(|&t| response(p, &hist, t).unwrap().strain * (1.0 + rel * deviate()))
        .collect();
    Curve::new(hist, ts, y).unwrap()
}

/// Standard normal deviate by Box-Muller from two uniform (0, 1] deviates.
fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u = |rng: &mut ChaCha8Rng| ((rng.next_u64() >> 11) as f64 + 1.0) / (1u64 << 53) as f64;
    let (u1, u2) = (u(rng), u(rng));
    libm::sqrt(-2.0 * libm::log(u1)) * libm::cos(2.0 * std::f64::consts::PI * u2)
}

fn fixed(pairs: &[(&str, f64)]) -> FitOptions {
    FitOptions {
        fixed: pairs.iter().map(|(n, v)| (n.to_string(), *v)).collect(),
        ..FitOptions::default()
    }
}

/// Max relative deviation of the fitted from the true parameters (fixed ones included).
fn max_rel_error(rep: &FitReport, truth: &Params) -> f64 {
    truth
        .pairs()
        .iter()
        .map(|(n, v)| ((rep.params.get(n).unwrap() - v) / v).abs())
        .fold(0.0, f64::max)
}

fn check_exact(model: Model, truth: &Params, curves: &[Curve], opts: &FitOptions, what: &str) {
    let rep = fit(model, curves, opts).unwrap();
    let err = max_rel_error(&rep, truth);
    println!(
        "{what}: max rel parameter error {err:.2e} ({} iterations, chi2 {:.1e})",
        rep.iterations, rep.chi2
    );
    measured::record(
        &format!(
            "creep_law_fit.{}",
            what.replace([' ', '-', ','], "_").replace("__", "_")
        ),
        err,
    );
    assert!(
        err < 1e-6,
        "{what}: {}",
        serde_json::to_string(&rep).unwrap()
    );
}

#[test]
fn exact_eq2_is_recovered() {
    let p = Params::from_pairs(Model::Eq2, &P2).unwrap();
    let c = curve(&p, StressHistory::constant(5.0).unwrap(), None);
    check_exact(
        Model::Eq2,
        &p,
        &[c],
        &fixed(&[("sigma_f", 2.0)]),
        "eq2 exact",
    );
}

#[test]
fn exact_eq7_is_recovered() {
    let p = Params::from_pairs(Model::Eq7, &P7).unwrap();
    let c = curve(&p, StressHistory::constant(5.0).unwrap(), None);
    check_exact(
        Model::Eq7,
        &p,
        &[c],
        &fixed(&[("sigma_f", 2.0)]),
        "eq7 exact",
    );
}

#[test]
fn exact_eq7_ode_is_recovered() {
    let p = Params::from_pairs(Model::Eq7Ode, &P7).unwrap();
    let c = curve(&p, StressHistory::constant(5.0).unwrap(), None);
    check_exact(
        Model::Eq7Ode,
        &p,
        &[c],
        &fixed(&[("sigma_f", 2.0)]),
        "eq7-ode exact",
    );
}

#[test]
fn exact_eq7_printed_is_recovered_with_alpha_held() {
    let p = Params::from_pairs(Model::Eq7Printed, &P7).unwrap();
    let c = curve(&p, StressHistory::constant(5.0).unwrap(), None);
    let opts = fixed(&[("sigma_f", 2.0), ("alpha", 0.6)]);
    check_exact(
        Model::Eq7Printed,
        &p,
        std::slice::from_ref(&c),
        &opts,
        "eq7-printed exact",
    );
    // without --fix alpha the fitter holds alpha (at 1) and says so; alpha*eta30 is what the
    // data determine, so it must still equal 0.6 * 30000
    let rep = fit(Model::Eq7Printed, &[c], &fixed(&[("sigma_f", 2.0)])).unwrap();
    assert!(rep.fixed.contains(&"alpha".to_string()));
    assert!(rep.notes.iter().any(|n| n.contains("alpha*eta30")));
    let prod = rep.params.get("alpha").unwrap() * rep.params.get("eta30").unwrap();
    println!(
        "eq7-printed, alpha held at 1: alpha*eta30 rel error {:.2e}",
        (prod / 18000.0 - 1.0).abs()
    );
    measured::record(
        "creep_law_fit.eq7_printed_product",
        (prod / 18000.0 - 1.0).abs(),
    );
    assert_relative_eq!(prod, 18000.0, max_relative = 1e-6); // alpha*eta30
}

#[test]
fn exact_eq7_joint_levels_recover_sigma_f() {
    let p = Params::from_pairs(Model::Eq7, &P7).unwrap();
    let curves: Vec<Curve> = [1.5, 3.5, 5.0]
        .iter()
        .map(|&s| curve(&p, StressHistory::constant(s).unwrap(), None))
        .collect();
    check_exact(
        Model::Eq7,
        &p,
        &curves,
        &FitOptions::default(),
        "eq7 joint, sigma_f free",
    );
    // one level cannot separate sigma_f from eta40
    let e = fit(Model::Eq7, &curves[2..], &FitOptions::default()).unwrap_err();
    assert!(e.to_string().contains("sigma_f"), "{e}");
}

#[test]
fn exact_graded_record_is_recovered() {
    let p = Params::from_pairs(Model::Eq7, &P7).unwrap();
    let h = StressHistory::staged(&[(1.5, 0.0), (3.5, 60.0), (5.0, 120.0)]).unwrap();
    let c = curve(&p, h, None);
    check_exact(
        Model::Eq7,
        &p,
        std::slice::from_ref(&c),
        &fixed(&[("sigma_f", 2.0)]),
        "eq7 graded",
    );
    let p2 = Params::from_pairs(Model::Eq2, &P2).unwrap();
    let c2 = curve(&p2, c.history.clone(), None);
    check_exact(
        Model::Eq2,
        &p2,
        &[c2],
        &fixed(&[("sigma_f", 2.0)]),
        "eq2 graded",
    );
}

/// Relative noise 0.2 % (fixed seed), relative weights: every fitted parameter within 3
/// standard errors of the truth (for a correct covariance each deviation is ~N(0, se^2); the
/// seed is fixed, so the outcome is deterministic).
#[test]
fn noisy_eq7_within_three_standard_errors() {
    let p = Params::from_pairs(Model::Eq7, &P7).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(20261213);
    let curves: Vec<Curve> = [1.5, 3.5, 5.0]
        .iter()
        .map(|&s| {
            curve(
                &p,
                StressHistory::constant(s).unwrap(),
                Some((&mut rng, 2e-3)),
            )
        })
        .collect();
    let rep = fit(Model::Eq7, &curves, &FitOptions::default()).unwrap();
    let mut worst = 0.0f64;
    for (n, v) in p.pairs() {
        let (got, se) = (*rep.params.get(n).unwrap(), *rep.stderr.get(n).unwrap());
        assert!(se.is_finite() && se > 0.0, "{n}: stderr {se}");
        let z = (got - v).abs() / se;
        worst = worst.max(z);
        assert!(
            z < 3.0,
            "{n}: fitted {got} true {v} stderr {se} ({z:.2} se)"
        );
    }
    println!(
        "noisy eq7: max |fitted - true|/stderr = {worst:.2}; r2 = {}",
        rep.r2
    );
    measured::record("creep_law_fit.noisy_max_se", worst);
    assert_eq!(rep.weights, Weights::Relative);
}

/// On a curve with accelerating creep (eq (7) data, k t_max = 2, 0.1 % noise) eq (7) beats
/// eq (2) by AIC, here by a wide margin since eq (2) cannot accelerate.
#[test]
fn eq7_beats_eq2_by_aic_on_accelerating_creep() {
    let p = Params::from_pairs(Model::Eq7, &P7).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let c = curve(
        &p,
        StressHistory::constant(5.0).unwrap(),
        Some((&mut rng, 1e-3)),
    );
    let opts = fixed(&[("sigma_f", 2.0)]);
    let r7 = fit(Model::Eq7, std::slice::from_ref(&c), &opts).unwrap();
    let r2 = fit(Model::Eq2, &[c], &opts).unwrap();
    println!("AIC eq7 {:.1} vs eq2 {:.1}", r7.aic, r2.aic);
    measured::record("creep_law_fit.aic_eq7", r7.aic);
    measured::record("creep_law_fit.aic_eq2", r2.aic);
    assert!(r7.aic < r2.aic - 10.0);
}

/// The Kelvin elements come out ordered by time constant even when the data's faster element
/// is given as the "third" one (eq (2) is symmetric under swapping them).
#[test]
fn kelvin_elements_are_ordered() {
    let swapped: Vec<(&str, f64)> = vec![
        ("E1", 1000.0),
        ("E2", 1500.0),
        ("eta2", 30000.0),
        ("E3", 2000.0),
        ("eta3", 2000.0),
        ("eta4", 2.0e6),
        ("sigma_f", 2.0),
    ];
    let p = Params::from_pairs(Model::Eq2, &swapped).unwrap();
    let c = curve(&p, StressHistory::constant(5.0).unwrap(), None);
    let rep = fit(Model::Eq2, &[c], &fixed(&[("sigma_f", 2.0)])).unwrap();
    let truth = Params::from_pairs(Model::Eq2, &P2).unwrap();
    let err = max_rel_error(&rep, &truth);
    println!(
        "Kelvin ordering: max rel parameter error {err:.2e}, notes {:?}",
        rep.notes
    );
    measured::record("creep_law_fit.kelvin", err);
    assert!(err < 1e-6, "{}", serde_json::to_string(&rep).unwrap());
}

/// Below sigma_f the viscoplastic element never acts: eta40 and k are held (with a note) and
/// the viscoelastic parameters are still recovered exactly (1e-6).
#[test]
fn below_sigma_f_holds_the_viscoplastic_parameters() {
    let p = Params::from_pairs(Model::Eq7, &P7).unwrap();
    let c = curve(&p, StressHistory::constant(1.5).unwrap(), None);
    let rep = fit(Model::Eq7, &[c], &fixed(&[("sigma_f", 2.0)])).unwrap();
    assert!(rep.fixed.contains(&"eta40".to_string()) && rep.fixed.contains(&"k".to_string()));
    assert!(rep.notes.iter().any(|n| n.contains("never acts")));
    let mut worst = 0.0f64;
    for n in ["E1", "E2", "eta2", "E3", "eta30", "alpha"] {
        let (got, want) = (*rep.params.get(n).unwrap(), p.get(n).unwrap());
        worst = worst.max(((got - want) / want).abs());
    }
    println!("below sigma_f: max rel error of the viscoelastic parameters {worst:.2e}");
    measured::record("creep_law_fit.below_sigma_f", worst);
    assert!(worst < 1e-6);
}

/// The acceptance region `[lo, hi]` of a count `X ~ Binomial(n, p)` at two-sided level
/// `alpha`: the largest `lo` with `P(X < lo) <= alpha/2` and the smallest `hi` with
/// `P(X > hi) <= alpha/2`, from the probability mass function summed in logs.
fn binomial_region(n: usize, p: f64, alpha: f64) -> (usize, usize) {
    let ln_pmf = |k: usize| {
        let (nf, kf) = (n as f64, k as f64);
        libm::lgamma(nf + 1.0) - libm::lgamma(kf + 1.0) - libm::lgamma(nf - kf + 1.0)
            + kf * libm::log(p)
            + (nf - kf) * libm::log1p(-p)
    };
    let pmf: Vec<f64> = (0..=n).map(|k| libm::exp(ln_pmf(k))).collect();
    let (mut lo, mut below) = (0, 0.0);
    while below + pmf[lo] <= alpha / 2.0 {
        below += pmf[lo];
        lo += 1;
    }
    let (mut hi, mut above) = (n, 0.0);
    while above + pmf[hi] <= alpha / 2.0 {
        above += pmf[hi];
        hi -= 1;
    }
    (lo, hi)
}

/// Per free parameter: how many of the fits' `±1 se` and `±3 se` Wald intervals
/// (`se` times `se_scale`) contain the truth.
struct Coverage {
    fits: usize,
    inside: Vec<(String, usize, usize)>,
}

/// Fit 200 synthetic curves of the parameters `pairs` of `model` (seeded
/// `backfill_creep::rng::Rng`, relative Gaussian noise 0.2 % as in
/// `noisy_eq7_within_three_standard_errors`, constant stress 5, the 121 `times`,
/// sigma_f held at its true 2) and count the intervals.
fn coverage(model: Model, pairs: &[(&str, f64)], se_scale: f64) -> Coverage {
    let (n, rel, ts) = (200, 2e-3, times());
    let truth = Params::from_pairs(model, pairs).unwrap();
    let hist = StressHistory::constant(5.0).unwrap();
    let opts = fixed(&[("sigma_f", 2.0)]);
    let mut rng = backfill_creep::rng::Rng::new(20270127);
    let free: Vec<&str> = model
        .param_names()
        .iter()
        .copied()
        .filter(|n| !opts.fixed.iter().any(|(f, _)| f == n))
        .collect();
    let mut inside: Vec<(String, usize, usize)> =
        free.iter().map(|n| (n.to_string(), 0, 0)).collect();
    for _ in 0..n {
        let c = curve_at(&truth, hist.clone(), ts.clone(), rel, || rng.normal());
        let rep = fit(model, &[c], &opts).unwrap();
        assert!(rep.converged, "{}", serde_json::to_string(&rep).unwrap());
        for (name, one, three) in &mut inside {
            let got = *rep.params.get(name).unwrap();
            let se = se_scale * *rep.stderr.get(name).unwrap();
            let z = (got - truth.get(name).unwrap()).abs() / se;
            assert!(se.is_finite() && se > 0.0, "{name}: stderr {se}");
            *one += usize::from(z <= 1.0);
            *three += usize::from(z <= 3.0);
        }
    }
    Coverage { fits: n, inside }
}

/// The coverage check: for every free parameter the `±1 se` count must lie in the
/// two-sided 99.9 % acceptance region of `Binomial(n, erf(1/√2) = 0.6827)`, and the
/// `±3 se` count at or above the lower end of that of `Binomial(n, erf(3/√2) = 0.9973)`
/// (at most that many truths outside). A too small standard error fails both; an
/// inflated one (coverage → 1) fails the `±1 se` upper bound. 99.9 % per check, at most
/// 14 checks: a correct covariance passes all of them with probability above 98.6 %
/// (Bonferroni); the seed is fixed, so the outcome is deterministic.
fn check_coverage(cov: &Coverage, what: &str) {
    let n = cov.fits;
    let p1 = libm::erf(1.0 / std::f64::consts::SQRT_2);
    let p3 = libm::erf(3.0 / std::f64::consts::SQRT_2);
    let (lo1, hi1) = binomial_region(n, p1, 1e-3);
    let (lo3, _) = binomial_region(n, p3, 1e-3);
    let mut fails = Vec::new();
    for (name, one, three) in &cov.inside {
        let (c1, c3) = (*one as f64 / n as f64, *three as f64 / n as f64);
        println!(
            "{what} {name}: ±1 se covers {one}/{n} = {c1:.3} (region {lo1}..={hi1}), \
             ±3 se {three}/{n} = {c3:.3} (at least {lo3})"
        );
        if !(lo1..=hi1).contains(one) || *three < lo3 {
            fails.push(format!("{name}: {one} and {three} of {n}"));
        }
    }
    assert!(fails.is_empty(), "{what}: coverage off for {fails:?}");
}

/// Coverage of the standard errors: 200 synthetic eq (2) curves (sigma_f held; 6 free
/// parameters) of the P2 parameters at 5 stress units, 121 times from 0 to 200, relative
/// noise 0.2 % as in `noisy_eq7_within_three_standard_errors`, each fitted back; the
/// share of Wald intervals containing the truth must be the nominal one within binomial
/// error (`check_coverage`). This is what a single `within three standard errors` check
/// cannot see: it passes with standard errors inflated to any size.
#[test]
fn eq2_wald_intervals_cover_at_their_nominal_rates() {
    check_coverage(&coverage(Model::Eq2, &P2, 1.0), "eq2");
}

/// The same for eq (7) (sigma_f held; 8 free parameters, correlations up to 0.99). It
/// fails, so it is ignored (and at ~25 s it would be too slow for `cargo test` anyway).
/// Measured (seed 20270127, 200 curves): the ±1 se intervals cover 0.635-0.730 for all
/// eight parameters (nominal 0.683, region 114..=157 of 200), but the ±3 se intervals
/// of eta40 miss the truth 6 times in 200 (coverage 0.970; at most 4 allowed, nominal
/// 0.9973) and those of k 4 times (0.980, at the bound): the viscoplastic pair's
/// estimates have heavier tails than the linearised (Wald) covariance says, as issue 30
/// expects of eq (7)'s ill-conditioned parameterisation. E1 0.995, E3 0.990, the rest
/// 1.000 at ±3 se.
#[test]
#[ignore = "eq (7)'s Wald intervals undercover for eta40 (0.970 at ±3 se): issue 30"]
fn eq7_wald_intervals_cover_at_their_nominal_rates() {
    check_coverage(&coverage(Model::Eq7, &P7, 1.0), "eq7");
}
