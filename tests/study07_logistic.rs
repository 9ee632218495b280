//! The Firth logistic fit of the failure mode against the joint angle
//! (`backfill_creep::stats::logistic`, issue 29 point 2), against references it does not
//! use:
//! * its estimate against a Nelder-Mead search of the penalised log-likelihood written
//!   out here from its definition (`Σ y ln p + (1 − y) ln(1 − p) + ½ ln det XᵀWX`, in
//!   the unscaled covariate), on a data set with overlap and on a separated one;
//!   tolerance 1e-5 in each coefficient's relative size (the simplex stops at 1e-13 in
//!   l*, which for a curvature of order 10 leaves ~1e-7 in the coefficients);
//! * under separation symmetric about 45° (10-40° open, 50-80° not), the estimate is
//!   45° and its interval symmetric, by symmetry, to 1e-9 and 1e-6;
//! * coverage of the 95 % profile interval of the 50 % point over 400 simulated sweeps
//!   of the sweep's design (8 angles × 10 seeds, a known logistic with the 50 % point at
//!   35°): within 3 binomial standard errors of 0.95 (±0.033) for gentle transitions, at
//!   least 0.95 − 0.033 for sharp ones (see the test); a correct interval fails a
//!   two-sided bound about once in 370 draws, and the fixed seeds make it one draw.

mod measured;

use backfill_creep::rng::Rng;
use backfill_creep::stats::logistic::{fit, penalised_loglik};

/// The penalised log-likelihood from its definition, in x.
fn lstar(x: &[f64], y: &[bool], b0: f64, b1: f64) -> f64 {
    let (mut l, mut i00, mut i01, mut i11) = (0.0, 0.0, 0.0, 0.0);
    for (&xi, &yi) in x.iter().zip(y) {
        let p = 1.0 / (1.0 + (-(b0 + b1 * xi)).exp());
        l += if yi { p.ln() } else { (1.0 - p).ln() };
        let w = p * (1.0 - p);
        i00 += w;
        i01 += w * xi;
        i11 += w * xi * xi;
    }
    l + 0.5 * (i00 * i11 - i01 * i01).ln()
}

/// Nelder-Mead maximisation of `f` from `start` with initial steps `step`.
fn nelder_mead(f: impl Fn([f64; 2]) -> f64, start: [f64; 2], step: [f64; 2]) -> [f64; 2] {
    let mut s = [
        start,
        [start[0] + step[0], start[1]],
        [start[0], start[1] + step[1]],
    ];
    let mut v: Vec<f64> = s.iter().map(|p| -f(*p)).collect();
    for _ in 0..20_000 {
        let mut idx = [0usize, 1, 2];
        idx.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
        let (b, m, w) = (idx[0], idx[1], idx[2]);
        if (v[w] - v[b]).abs() < 1e-13 {
            return s[b];
        }
        let c = [(s[b][0] + s[m][0]) / 2.0, (s[b][1] + s[m][1]) / 2.0];
        let at = |t: f64| [c[0] + t * (s[w][0] - c[0]), c[1] + t * (s[w][1] - c[1])];
        let r = at(-1.0);
        let fr = -f(r);
        if fr < v[b] {
            let e = at(-2.0);
            let fe = -f(e);
            if fe < fr {
                (s[w], v[w]) = (e, fe);
            } else {
                (s[w], v[w]) = (r, fr);
            }
        } else if fr < v[m] {
            (s[w], v[w]) = (r, fr);
        } else {
            let k = at(0.5);
            let fk = -f(k);
            if fk < v[w] {
                (s[w], v[w]) = (k, fk);
            } else {
                for j in [m, w] {
                    s[j] = [(s[j][0] + s[b][0]) / 2.0, (s[j][1] + s[b][1]) / 2.0];
                    v[j] = -f(s[j]);
                }
            }
        }
    }
    let k = (0..3).min_by(|&a, &b| v[a].total_cmp(&v[b])).unwrap();
    s[k]
}

fn sweep_design() -> Vec<f64> {
    (1..=8)
        .flat_map(|a| std::iter::repeat_n(10.0 * a as f64, 10))
        .collect()
}

#[test]
fn firth_estimate_maximises_the_penalised_likelihood() {
    let x = sweep_design();
    // With overlap: opening at small angles, mixed at 30-50.
    let opens = |a: f64, k: usize| a < 30.0 || (a < 60.0 && k % (a as usize / 10) == 0);
    let y: Vec<bool> = x.iter().enumerate().map(|(k, &a)| opens(a, k)).collect();
    // Separated: opening below 45 only (4 angles each side: symmetric about 45°).
    let ys: Vec<bool> = x.iter().map(|&a| a < 45.0).collect();
    let mut worst: f64 = 0.0;
    for (yy, label) in [(&y, "overlap"), (&ys, "separated")] {
        let f = fit(&x, yy).expect("a fit");
        let nm = nelder_mead(|b| lstar(&x, yy, b[0], b[1]), [0.0, 0.0], [1.0, 0.05]);
        let e0 = (f.b0 - nm[0]).abs() / nm[0].abs().max(1.0);
        let e1 = (f.b1 - nm[1]).abs() / nm[1].abs();
        eprintln!(
            "{label}: b = ({}, {}) against Nelder-Mead ({}, {}); x50 {} [{:?}, {:?}], separated {}",
            f.b0, f.b1, nm[0], nm[1], f.x50, f.x50_low, f.x50_high, f.separated
        );
        assert!(e0 <= 1e-5 && e1 <= 1e-5, "{label}: {e0:e} {e1:e}");
        assert!(lstar(&x, yy, f.b0, f.b1) >= lstar(&x, yy, nm[0], nm[1]) - 1e-9);
        // The library's own l* differs from the definition's by the constant of the
        // covariate's scaling only; here the same x: equal.
        assert!((penalised_loglik(&x, yy, f.b0, f.b1) - lstar(&x, yy, f.b0, f.b1)).abs() < 1e-9);
        worst = worst.max(e0).max(e1);
    }
    let f = fit(&x, &ys).unwrap();
    assert!(f.separated);
    assert!(
        (f.x50 - 45.0).abs() < 1e-9,
        "separated at 40|50: x50 {}",
        f.x50
    );
    let (lo, hi) = (f.x50_low.expect("closed"), f.x50_high.expect("closed"));
    assert!(
        (lo - 45.0 + (hi - 45.0)).abs() < 1e-6,
        "a symmetric interval: [{lo}, {hi}]"
    );
    measured::record("study07.firth_vs_nelder_mead", worst);
}

/// Coverage of the 50 % point's interval over 400 simulated sweeps at logit slope
/// `slope` per degree; (rate, fits).
fn coverage(slope: f64, seed: u64) -> (f64, usize) {
    let x = sweep_design();
    let x50 = 35.0;
    let mut rng = Rng::new(seed);
    let (mut covered, mut n) = (0usize, 0usize);
    for _ in 0..400 {
        let y: Vec<bool> = x
            .iter()
            .map(|&a| rng.uniform() < 1.0 / (1.0 + (-(slope * (a - x50))).exp()))
            .collect();
        let Some(f) = fit(&x, &y) else { continue };
        n += 1;
        let lo = f.x50_low.unwrap_or(f64::NEG_INFINITY);
        let hi = f.x50_high.unwrap_or(f64::INFINITY);
        covered += usize::from(lo <= x50 && x50 <= hi);
    }
    (covered as f64 / n as f64, n)
}

/// Gentle transitions (10-90 % over ±22° and ±11°): the likelihood is regular and the
/// coverage is nominal within 3 binomial standard errors.
#[test]
fn profile_interval_covers_the_truth_at_the_nominal_rate() {
    for (k, slope) in [-0.1, -0.2].into_iter().enumerate() {
        let (rate, n) = coverage(slope, 20261222 + k as u64);
        eprintln!("slope {slope}/deg: coverage {rate} over {n} sweeps");
        measured::record(&format!("study07.coverage_slope_{}", -slope), rate);
        assert!(n >= 390, "{n} fits");
        assert!(
            (rate - 0.95).abs() <= 0.033,
            "slope {slope}: coverage {rate}"
        );
    }
}

/// Sharp transitions (±5.5° and ±2.2°, narrower than the 10° spacing): most sweeps are
/// (nearly) separated and the interval spans the gap between two tested angles, which
/// holds the truth, so the coverage may only exceed the nominal rate.
#[test]
fn profile_interval_is_conservative_at_sharp_transitions() {
    for (k, slope) in [-0.4, -1.0].into_iter().enumerate() {
        let (rate, n) = coverage(slope, 20261224 + k as u64);
        eprintln!("slope {slope}/deg: coverage {rate} over {n} sweeps");
        measured::record(&format!("study07.coverage_slope_{}", -slope), rate);
        assert!(n >= 390, "{n} fits");
        assert!(rate >= 0.95 - 0.033, "slope {slope}: coverage {rate}");
    }
}
