//! General statistics, a low leaf (it imports only [`crate::rng`]): sample summaries
//! with a 95 % t interval, Welch's t test of a difference of means, a one-sample t test,
//! percentile bootstrap intervals with a fixed seed (the crate's own generator), the
//! least-squares line with its covariance, the standard normal distribution, the runs
//! a two-sided test needs for a given power (two means, one mean, two proportions, one
//! proportion), the equivalence test of a difference of means (TOST), and
//! ([`logistic`]) Firth's logistic regression on one covariate with the profile interval
//! of its 50 % point. The studies ([`crate::study`]) and the PSC calibration
//! ([`crate::procedure::calibrate`]) use them.
//!
//! Student's t distribution is computed here from the regularised incomplete beta
//! function (continued fraction, modified Lentz; `ln Γ` from `libm`):
//! `P(T ≤ t) = 1 − ½ I_{ν/(ν+t²)}(ν/2, ½)` for `t ≥ 0`, and its quantile by bisection.
//! The unit tests check it against closed forms (ν = 1, 2, 3) and the Welch degrees of
//! freedom against a hand-computed example; the normal quantiles against printed
//! tables, the sample sizes against their closed forms, hand computations and Cohen's
//! table, the TOST against a hand computation at two degrees of freedom.

pub mod logistic;

use crate::rng::Rng;
use serde::Serialize;

/// Mean of `x` (NaN when empty).
pub fn mean(x: &[f64]) -> f64 {
    if x.is_empty() {
        return f64::NAN;
    }
    x.iter().sum::<f64>() / x.len() as f64
}

/// Sample standard deviation of `x` (divisor n − 1; NaN below two values).
pub fn sd(x: &[f64]) -> f64 {
    if x.len() < 2 {
        return f64::NAN;
    }
    let m = mean(x);
    (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (x.len() - 1) as f64).sqrt()
}

/// A sample: size, mean, standard deviation and the 95 % t interval of the mean.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Sample {
    /// Number of values.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (NaN below two values).
    pub sd: f64,
    /// Lower end of the 95 % interval of the mean, `mean − t₀.₉₇₅ sd/√n`.
    pub ci_lo: f64,
    /// Upper end.
    pub ci_hi: f64,
}

/// The sample of the finite values of `x`.
pub fn sample(x: &[f64]) -> Sample {
    let v: Vec<f64> = x.iter().copied().filter(|v| v.is_finite()).collect();
    let (m, s) = (mean(&v), sd(&v));
    let half = if v.len() >= 2 {
        t_quantile(0.975, (v.len() - 1) as f64) * s / (v.len() as f64).sqrt()
    } else {
        f64::NAN
    };
    Sample {
        n: v.len(),
        mean: m,
        sd: s,
        ci_lo: m - half,
        ci_hi: m + half,
    }
}

/// The regularised incomplete beta function `I_x(a, b)` for `a, b > 0`, `x` in [0, 1].
pub fn inc_beta(a: f64, b: f64, x: f64) -> f64 {
    if !(a > 0.0 && b > 0.0) || x.is_nan() {
        return f64::NAN;
    }
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = libm::lgamma(a + b) - libm::lgamma(a) - libm::lgamma(b)
        + a * libm::log(x)
        + b * libm::log(1.0 - x);
    let front = libm::exp(ln_front);
    // The continued fraction converges fast for x < (a + 1)/(a + b + 2); use the
    // symmetry I_x(a, b) = 1 − I_{1−x}(b, a) otherwise.
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_cf(a, b, x) / a
    } else {
        1.0 - front * beta_cf(b, a, 1.0 - x) / b
    }
}

/// The continued fraction of the incomplete beta function (modified Lentz).
fn beta_cf(a: f64, b: f64, x: f64) -> f64 {
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = away_from_zero(1.0 - qab * x / qap);
    d = 1.0 / d;
    let mut h = d;
    for m in 1..=10_000 {
        let m = m as f64;
        let m2 = 2.0 * m;
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        h *= lentz_step(aa, &mut c, &mut d);
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        let del = lentz_step(aa, &mut c, &mut d);
        h *= del;
        if (del - 1.0).abs() < 1e-16 {
            break;
        }
    }
    h
}

/// The smallest magnitude Lentz's method lets a numerator or denominator reach.
const TINY: f64 = 1e-300;

/// `x`, or [`TINY`] if `|x|` is below it.
fn away_from_zero(x: f64) -> f64 {
    if x.abs() < TINY { TINY } else { x }
}

/// One step of the modified Lentz method with partial numerator `aa`: the new `d` and
/// `c`, and the factor `d c` of the convergent.
fn lentz_step(aa: f64, c: &mut f64, d: &mut f64) -> f64 {
    *d = away_from_zero(1.0 + aa * *d);
    *c = away_from_zero(1.0 + aa / *c);
    *d = 1.0 / *d;
    *d * *c
}

/// `P(T ≤ t)` for Student's t with `df > 0` degrees of freedom.
pub fn t_cdf(t: f64, df: f64) -> f64 {
    if t.is_nan() || df.is_nan() || df <= 0.0 {
        return f64::NAN;
    }
    if t.is_infinite() {
        return if t > 0.0 { 1.0 } else { 0.0 };
    }
    let tail = 0.5 * inc_beta(0.5 * df, 0.5, df / (df + t * t));
    if t >= 0.0 { 1.0 - tail } else { tail }
}

/// The `p` quantile of Student's t with `df` degrees of freedom (bisection on
/// [`t_cdf`] to 1e-12 relative).
pub fn t_quantile(p: f64, df: f64) -> f64 {
    if !(p > 0.0 && p < 1.0 && df > 0.0) {
        return f64::NAN;
    }
    if p < 0.5 {
        return -t_quantile(1.0 - p, df);
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    while t_cdf(hi, df) < p {
        hi *= 2.0;
        if hi > 1e300 {
            return f64::INFINITY;
        }
    }
    for _ in 0..2000 {
        let mid = 0.5 * (lo + hi);
        if t_cdf(mid, df) < p {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-12 * hi {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// A t test: statistic, degrees of freedom and p-values.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct TTest {
    /// The t statistic.
    pub t: f64,
    /// Degrees of freedom (Welch-Satterthwaite for two samples).
    pub df: f64,
    /// One-sided p-value of the alternative "greater" (second mean above the first;
    /// one sample: mean above μ₀).
    pub p_greater: f64,
    /// Two-sided p-value.
    pub p_two_sided: f64,
}

fn test_of(t: f64, df: f64) -> TTest {
    let c = t_cdf(t, df);
    TTest {
        t,
        df,
        p_greater: 1.0 - c,
        p_two_sided: 2.0 * c.min(1.0 - c),
    }
}

/// Welch's t test of `mean(b) − mean(a)` (finite values; none below two values each or
/// when both variances are zero).
pub fn welch(a: &[f64], b: &[f64]) -> Option<TTest> {
    let a: Vec<f64> = a.iter().copied().filter(|v| v.is_finite()).collect();
    let b: Vec<f64> = b.iter().copied().filter(|v| v.is_finite()).collect();
    if a.len() < 2 || b.len() < 2 {
        return None;
    }
    let (na, nb) = (a.len() as f64, b.len() as f64);
    let (va, vb) = (sd(&a).powi(2) / na, sd(&b).powi(2) / nb);
    if va + vb <= 0.0 {
        return None;
    }
    let t = (mean(&b) - mean(&a)) / (va + vb).sqrt();
    Some(test_of(t, welch_df(va, na, vb, nb)))
}

/// The Welch-Satterthwaite degrees of freedom from the squared standard errors
/// `va = s_a²/n_a`, `vb = s_b²/n_b` and the sizes.
pub fn welch_df(va: f64, na: f64, vb: f64, nb: f64) -> f64 {
    (va + vb).powi(2) / (va * va / (na - 1.0) + vb * vb / (nb - 1.0))
}

/// One-sample t test of `mean(x) > mu0` (finite values; none below two or for zero
/// variance).
pub fn one_sample(x: &[f64], mu0: f64) -> Option<TTest> {
    let x: Vec<f64> = x.iter().copied().filter(|v| v.is_finite()).collect();
    if x.len() < 2 {
        return None;
    }
    let s = sd(&x);
    if s <= 0.0 {
        return None;
    }
    let n = x.len() as f64;
    Some(test_of((mean(&x) - mu0) / (s / n.sqrt()), n - 1.0))
}

/// Percentile bootstrap interval (level `1 − alpha`) of `mean(b) − mean(a)` from
/// `resamples` resamples of each group with replacement, drawn from the crate's
/// generator seeded with `seed` (finite values; none if a group is empty).
pub fn bootstrap_diff(
    a: &[f64],
    b: &[f64],
    resamples: usize,
    seed: u64,
    alpha: f64,
) -> Option<(f64, f64)> {
    let a: Vec<f64> = a.iter().copied().filter(|v| v.is_finite()).collect();
    let b: Vec<f64> = b.iter().copied().filter(|v| v.is_finite()).collect();
    if a.is_empty() || b.is_empty() || resamples == 0 {
        return None;
    }
    let mut rng = Rng::new(seed);
    let mut d: Vec<f64> = (0..resamples)
        .map(|_| resample_mean(&b, &mut rng) - resample_mean(&a, &mut rng))
        .collect();
    Some(percentiles(&mut d, alpha))
}

/// Percentile bootstrap interval of `mean(x)` (as [`bootstrap_diff`]).
pub fn bootstrap_mean(x: &[f64], resamples: usize, seed: u64, alpha: f64) -> Option<(f64, f64)> {
    let x: Vec<f64> = x.iter().copied().filter(|v| v.is_finite()).collect();
    if x.is_empty() || resamples == 0 {
        return None;
    }
    let mut rng = Rng::new(seed);
    let mut d: Vec<f64> = (0..resamples)
        .map(|_| resample_mean(&x, &mut rng))
        .collect();
    Some(percentiles(&mut d, alpha))
}

fn resample_mean(x: &[f64], rng: &mut Rng) -> f64 {
    let n = x.len();
    let mut s = 0.0;
    for _ in 0..n {
        let k = ((rng.uniform() * n as f64) as usize).min(n - 1);
        s += x[k];
    }
    s / n as f64
}

/// The `alpha/2` and `1 − alpha/2` order statistics of `d` (nearest rank).
fn percentiles(d: &mut [f64], alpha: f64) -> (f64, f64) {
    d.sort_by(f64::total_cmp);
    let n = d.len();
    let at = |q: f64| d[((q * n as f64).ceil() as usize).clamp(1, n) - 1];
    (at(0.5 * alpha), at(1.0 - 0.5 * alpha))
}

/// The least-squares line `y = a + b x` and its covariance.
#[derive(Clone, Debug, Serialize)]
pub struct LineFit {
    /// Intercept a.
    pub intercept: f64,
    /// Slope b (per unit β₂ in the PSC calibration, where `−b` is the effective bond
    /// stress ratio ρ_eff).
    pub slope: f64,
    /// Standard error of the slope.
    pub slope_se: f64,
    /// Residual standard deviation of y (divisor n − 2; in the PSC calibration the seed
    /// scatter of ln t_f at fixed β₂).
    pub residual_sd: f64,
    /// Points fitted.
    pub n: usize,
    /// R², `1 − SSE/Syy` (1 when Syy = 0).
    pub r2: f64,
    /// Covariance of (a, b): [var a, cov ab, var b].
    pub covariance: [f64; 3],
    /// R² as the squared correlation `Sxy²/(Sxx Syy)` (1 when Syy = 0): the same number
    /// as [`LineFit::r2`] in exact arithmetic but not always in the last bit; the
    /// study's static-fatigue table reports this one. Not serialised.
    #[serde(skip)]
    pub r2_correlation: f64,
}

/// Ordinary least squares of `y` on `x` over `points`; none below two points or with
/// one x value. With two points the residual terms divide by n − 2 = 0 (not finite).
pub fn fit_line(points: &[(f64, f64)]) -> Option<LineFit> {
    let n = points.len();
    if n < 2 {
        return None;
    }
    let nf = n as f64;
    let mx = points.iter().map(|p| p.0).sum::<f64>() / nf;
    let my = points.iter().map(|p| p.1).sum::<f64>() / nf;
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let syy: f64 = points.iter().map(|p| (p.1 - my).powi(2)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let b = sxy / sxx;
    let a = my - b * mx;
    let sse: f64 = points.iter().map(|p| (p.1 - a - b * p.0).powi(2)).sum();
    let s2 = sse / (nf - 2.0);
    let var_b = s2 / sxx;
    let var_a = s2 * (1.0 / nf + mx * mx / sxx);
    let cov_ab = -mx * s2 / sxx;
    Some(LineFit {
        intercept: a,
        slope: b,
        slope_se: var_b.sqrt(),
        residual_sd: s2.sqrt(),
        n,
        r2: if syy > 0.0 { 1.0 - sse / syy } else { 1.0 },
        covariance: [var_a, cov_ab, var_b],
        r2_correlation: if syy > 0.0 {
            sxy * sxy / (sxx * syy)
        } else {
            1.0
        },
    })
}

impl LineFit {
    /// The x at which the line reaches `y`, and its standard error by the delta method.
    pub fn inverse(&self, y: f64) -> (f64, f64) {
        let x = (y - self.intercept) / self.slope;
        let [va, cab, vb] = self.covariance;
        let var = (va + x * x * vb + 2.0 * x * cab) / (self.slope * self.slope);
        (x, var.max(0.0).sqrt())
    }
}

/// `Φ(x)`, the standard normal distribution function, `½ erfc(−x/√2)` (`libm`).
pub fn normal_cdf(x: f64) -> f64 {
    0.5 * libm::erfc(-x / std::f64::consts::SQRT_2)
}

/// The `p` quantile of the standard normal (bisection on [`normal_cdf`] in the lower
/// half, where `erfc` keeps its relative precision, to 1e-15; the upper half by
/// symmetry). NaN outside (0, 1).
pub fn normal_quantile(p: f64) -> f64 {
    if !(p > 0.0 && p < 1.0) {
        return f64::NAN;
    }
    if p > 0.5 {
        return -normal_quantile(1.0 - p);
    }
    let (mut lo, mut hi) = (-40.0, 0.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if normal_cdf(mid) < p {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-15 {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// Runs per group that a two-sided test at level `alpha` needs for power `power` at a
/// given effect ([`n_two_means`], [`n_one_mean`]).
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct SampleSize {
    /// The normal approximation, a real number: `(z_{1−α/2} + z_{power})² V / Δ²`
    /// (infinite when Δ = 0, NaN when a variance is not finite).
    pub normal: f64,
    /// The same with the normal quantiles replaced by t quantiles at the degrees of
    /// freedom of that size (Welch-Satterthwaite for two groups, n − 1 for one),
    /// iterated to a fixed point and rounded up; at least 2. None when the normal size
    /// is not finite. Within one run of the exact noncentral-t size at the tabulated
    /// points (unit tests: Cohen's table).
    pub t_corrected: Option<u64>,
}

/// `(z_{1−α/2} + z_{power})²`.
fn z_factor(alpha: f64, power: f64) -> f64 {
    (normal_quantile(1.0 - 0.5 * alpha) + normal_quantile(power)).powi(2)
}

/// The t-corrected size: iterate `n ← (t_{1−α/2, ν(n)} + t_{power, ν(n)})² V / Δ²` from
/// the normal size `n0` (at least 2) to a fixed point, then round up.
fn t_corrected(n0: f64, v_over_d2: f64, alpha: f64, power: f64, df: impl Fn(f64) -> f64) -> u64 {
    let mut n = n0.max(2.0);
    for _ in 0..500 {
        let nu = df(n);
        let next = (t_quantile(1.0 - 0.5 * alpha, nu) + t_quantile(power, nu)).powi(2) * v_over_d2;
        let next = next.max(2.0);
        let done = (next - n).abs() < 1e-9;
        n = next;
        if done {
            break;
        }
    }
    (libm::ceil(n - 1e-9) as u64).max(2)
}

fn sample_size(
    normal: f64,
    v_over_d2: f64,
    alpha: f64,
    power: f64,
    df: impl Fn(f64) -> f64,
) -> SampleSize {
    SampleSize {
        normal,
        t_corrected: normal
            .is_finite()
            .then(|| t_corrected(normal, v_over_d2, alpha, power, df)),
    }
}

/// Runs per group (equal groups) for a two-sided test of a difference of means `diff`
/// between groups of variances `var_a`, `var_b` at level `alpha` with power `power`:
/// the normal approximation to Welch's test, `n = (z_{1−α/2} + z_{power})² (σ_a² +
/// σ_b²) / Δ²` (with equal variances `2 (z + z)² / d²`, d = Δ/σ), and its t correction.
pub fn n_two_means(diff: f64, var_a: f64, var_b: f64, alpha: f64, power: f64) -> SampleSize {
    let v = var_a + var_b;
    let v_over_d2 = v / (diff * diff);
    let normal = if !(v.is_finite() && diff.is_finite()) {
        f64::NAN
    } else if diff == 0.0 {
        f64::INFINITY
    } else {
        z_factor(alpha, power) * v_over_d2
    };
    let df = |n: f64| v * v * (n - 1.0) / (var_a * var_a + var_b * var_b);
    sample_size(normal, v_over_d2, alpha, power, df)
}

/// Runs for a two-sided one-sample test of a mean `diff` away from the null value, of
/// variance `var`: `n = (z_{1−α/2} + z_{power})² σ² / Δ²`, and its t correction (ν = n − 1).
pub fn n_one_mean(diff: f64, var: f64, alpha: f64, power: f64) -> SampleSize {
    let v_over_d2 = var / (diff * diff);
    let normal = if !(var.is_finite() && diff.is_finite()) {
        f64::NAN
    } else if diff == 0.0 {
        f64::INFINITY
    } else {
        z_factor(alpha, power) * v_over_d2
    };
    sample_size(normal, v_over_d2, alpha, power, |n| n - 1.0)
}

/// Runs per group (equal groups) for the two-sided test of two proportions `p1`, `p2` at
/// level `alpha` with power `power`, the standard formula without continuity correction:
/// `n = [z_{1−α/2} √(2 p̄ q̄) + z_{power} √(p₁q₁ + p₂q₂)]² / (p₁ − p₂)²`, `p̄ = (p₁ + p₂)/2`,
/// `q = 1 − p`. Infinite when `p1 = p2`; NaN outside [0, 1].
pub fn n_two_proportions(p1: f64, p2: f64, alpha: f64, power: f64) -> f64 {
    if !((0.0..=1.0).contains(&p1) && (0.0..=1.0).contains(&p2)) {
        return f64::NAN;
    }
    if p1 == p2 {
        return f64::INFINITY;
    }
    let pm = 0.5 * (p1 + p2);
    let a = normal_quantile(1.0 - 0.5 * alpha) * (2.0 * pm * (1.0 - pm)).sqrt();
    let b = normal_quantile(power) * (p1 * (1.0 - p1) + p2 * (1.0 - p2)).sqrt();
    (a + b).powi(2) / (p1 - p2).powi(2)
}

/// Runs for the two-sided test of one proportion `p` against `p0` at level `alpha` with
/// power `power` (normal approximation): `n = [z_{1−α/2} √(p₀q₀) + z_{power} √(p q)]² /
/// (p − p₀)²`. Infinite when `p = p0`; NaN outside [0, 1] or for `p0` not in (0, 1).
pub fn n_one_proportion(p: f64, p0: f64, alpha: f64, power: f64) -> f64 {
    if !((0.0..=1.0).contains(&p) && p0 > 0.0 && p0 < 1.0) {
        return f64::NAN;
    }
    if p == p0 {
        return f64::INFINITY;
    }
    let a = normal_quantile(1.0 - 0.5 * alpha) * (p0 * (1.0 - p0)).sqrt();
    let b = normal_quantile(power) * (p * (1.0 - p)).sqrt();
    (a + b).powi(2) / (p - p0).powi(2)
}

/// An equivalence test of `mean(b) − mean(a)` by two one-sided tests (TOST, Welch's
/// standard error and degrees of freedom) with margin δ: H₀ `Δ ≤ −δ` or `Δ ≥ δ` against
/// `|Δ| < δ`.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Tost {
    /// The observed difference `mean(b) − mean(a)`.
    pub diff: f64,
    /// Its standard error `√(s_a²/n_a + s_b²/n_b)`.
    pub se: f64,
    /// Welch-Satterthwaite degrees of freedom.
    pub df: f64,
    /// The margin δ.
    pub margin: f64,
    /// p of the lower test (H₀ `Δ ≤ −δ`): `1 − T((Δ + δ)/se)`.
    pub p_lower: f64,
    /// p of the upper test (H₀ `Δ ≥ δ`): `T((Δ − δ)/se)`.
    pub p_upper: f64,
    /// The TOST p-value, the larger of the two.
    pub p: f64,
    /// The level the test was read at.
    pub alpha: f64,
    /// `p < alpha`: no difference as large as δ.
    pub equivalent: bool,
    /// The smallest margin the test accepts at `alpha`: `|Δ| + t_{1−α, ν} se` (the
    /// farther end of the 1 − 2α interval of Δ): "no difference larger than this".
    pub bound: f64,
}

/// TOST from the two groups' summaries (sizes at least 2, not both variances zero,
/// margin positive); none otherwise.
pub fn tost_summary(a: &Sample, b: &Sample, margin: f64, alpha: f64) -> Option<Tost> {
    let positive = |x: f64| x.is_finite() && x > 0.0;
    if a.n < 2 || b.n < 2 || !positive(margin) || !(positive(alpha) && alpha < 0.5) {
        return None;
    }
    let (na, nb) = (a.n as f64, b.n as f64);
    let (va, vb) = (a.sd * a.sd / na, b.sd * b.sd / nb);
    if !positive(va + vb) {
        return None;
    }
    let se = (va + vb).sqrt();
    let df = welch_df(va, na, vb, nb);
    let diff = b.mean - a.mean;
    let p_lower = 1.0 - t_cdf((diff + margin) / se, df);
    let p_upper = t_cdf((diff - margin) / se, df);
    let p = p_lower.max(p_upper);
    Some(Tost {
        diff,
        se,
        df,
        margin,
        p_lower,
        p_upper,
        p,
        alpha,
        equivalent: p < alpha,
        bound: diff.abs() + t_quantile(1.0 - alpha, df) * se,
    })
}

/// TOST of `mean(b) − mean(a)` over the finite values (as [`tost_summary`]).
pub fn tost(a: &[f64], b: &[f64], margin: f64, alpha: f64) -> Option<Tost> {
    tost_summary(&sample(a), &sample(b), margin, alpha)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn incomplete_beta_matches_closed_forms() {
        for &x in &[0.01, 0.2, 0.5, 0.77, 0.99] {
            for &a in &[0.5, 1.0, 2.5, 7.0] {
                // I_x(a, 1) = x^a and I_x(1, b) = 1 − (1 − x)^b.
                assert!((inc_beta(a, 1.0, x) - x.powf(a)).abs() < 1e-14);
                assert!((inc_beta(1.0, a, x) - (1.0 - (1.0 - x).powf(a))).abs() < 1e-14);
            }
        }
        for &a in &[0.5, 3.0, 20.0] {
            assert!((inc_beta(a, a, 0.5) - 0.5).abs() < 1e-14);
        }
    }

    #[test]
    fn t_cdf_matches_closed_forms() {
        for &t in &[-30.0, -2.5, -0.3, 0.0, 0.7, 1.96, 4.0, 100.0] {
            let t: f64 = t;
            // ν = 1: the Cauchy distribution.
            let c1 = 0.5 + t.atan() / PI;
            // ν = 2: 1/2 + t / (2 sqrt(2 + t²)).
            let c2 = 0.5 + t / (2.0 * (2.0 + t * t).sqrt());
            // ν = 3: 1/2 + [t/(√3 (1 + t²/3)) + atan(t/√3)] / π.
            let s3 = 3f64.sqrt();
            let c3 = 0.5 + (t / (s3 * (1.0 + t * t / 3.0)) + (t / s3).atan()) / PI;
            assert!((t_cdf(t, 1.0) - c1).abs() < 1e-13, "{t}");
            assert!((t_cdf(t, 2.0) - c2).abs() < 1e-13, "{t}");
            assert!((t_cdf(t, 3.0) - c3).abs() < 1e-13, "{t}");
        }
    }

    #[test]
    fn t_quantiles_match_closed_forms_and_tables() {
        // ν = 1: tan(π (p − 1/2)); ν = 2: (2p − 1)/sqrt(2 p (1 − p)).
        let p: f64 = 0.975;
        assert!((t_quantile(p, 1.0) - (PI * (p - 0.5)).tan()).abs() < 1e-9);
        let q2 = (2.0 * p - 1.0) / (2.0 * p * (1.0 - p)).sqrt();
        assert!((t_quantile(p, 2.0) - q2).abs() < 1e-10);
        // Printed tables: t₀.₉₇₅ for ν = 4 is 2.776, for ν = 30 2.042.
        assert!((t_quantile(p, 4.0) - 2.776).abs() < 5e-4);
        assert!((t_quantile(p, 30.0) - 2.042).abs() < 5e-4);
        assert!((t_quantile(0.025, 4.0) + t_quantile(0.975, 4.0)).abs() < 1e-12);
    }

    #[test]
    fn welch_on_a_hand_example() {
        // a: mean 5/2, s² = 5/3, s²/n = 5/12; b: mean 6, s² = 10, s²/n = 2.
        // t = 3.5 / sqrt(29/12); df = (29/12)² / ((5/12)²/3 + 2²/4) = 2523/457.
        let a = [1.0, 2.0, 3.0, 4.0];
        let b = [2.0, 4.0, 6.0, 8.0, 10.0];
        let w = welch(&a, &b).unwrap();
        assert!((w.df - 2523.0 / 457.0).abs() < 1e-12, "{}", w.df);
        assert!((w.t - 3.5 / (29.0f64 / 12.0).sqrt()).abs() < 1e-12);
        assert!((w.p_greater - (1.0 - t_cdf(w.t, w.df))).abs() < 1e-15);
        assert!((w.p_two_sided - 2.0 * w.p_greater).abs() < 1e-15);
        assert!(welch(&[1.0], &b).is_none());
        let o = one_sample(&[1.0, 2.0, 3.0], 0.0).unwrap();
        // mean 2, s = 1, t = 2 √3, df 2.
        assert!((o.t - 2.0 * 3f64.sqrt()).abs() < 1e-12 && o.df == 2.0);
    }

    #[test]
    fn sample_interval_and_bootstrap_are_as_defined() {
        let s = sample(&[1.0, 2.0, 3.0, f64::NAN]);
        assert_eq!(s.n, 3);
        assert!((s.mean - 2.0).abs() < 1e-15 && (s.sd - 1.0).abs() < 1e-15);
        let half = t_quantile(0.975, 2.0) / 3f64.sqrt();
        assert!((s.ci_hi - 2.0 - half).abs() < 1e-12);
        // Constant groups: every resample gives the same difference.
        let d = bootstrap_diff(&[1.0, 1.0], &[3.0, 3.0, 3.0], 200, 7, 0.05).unwrap();
        assert_eq!(d, (2.0, 2.0));
        // Fixed seed: repeatable.
        let x = [0.3, 1.2, 2.2, 0.1, 5.0];
        assert_eq!(
            bootstrap_mean(&x, 500, 3, 0.05),
            bootstrap_mean(&x, 500, 3, 0.05)
        );
        let (lo, hi) = bootstrap_mean(&x, 2000, 3, 0.05).unwrap();
        assert!(lo < mean(&x) && mean(&x) < hi);
        let f = fit_line(&[(0.0, 1.0), (1.0, 3.0), (2.0, 5.0)]).unwrap();
        let (a, b, r2) = (f.intercept, f.slope, f.r2_correlation);
        assert!((a - 1.0).abs() < 1e-15 && (b - 2.0).abs() < 1e-15 && (r2 - 1.0).abs() < 1e-15);
    }

    #[test]
    fn line_fit_recovers_an_exact_line_and_its_inverse() {
        let pts: Vec<(f64, f64)> = (0..6).map(|k| (k as f64, 3.0 - 0.5 * k as f64)).collect();
        let f = fit_line(&pts).unwrap();
        assert!((f.slope + 0.5).abs() < 1e-14 && (f.intercept - 3.0).abs() < 1e-14);
        let (x, se) = f.inverse(1.0);
        assert!((x - 4.0).abs() < 1e-13 && se < 1e-12);
    }

    #[test]
    fn line_fit_standard_errors_match_the_textbook_formula() {
        // y = 1, 2, 2, 4 at x = 0..3: b = 0.9, a = 0.9, SSE = 0.7, s² = 0.35, Sxx = 5.
        let pts = [(0.0, 1.0), (1.0, 2.0), (2.0, 2.0), (3.0, 4.0)];
        let f = fit_line(&pts).unwrap();
        assert!((f.slope - 0.9).abs() < 1e-14);
        assert!((f.intercept - 0.9).abs() < 1e-14);
        assert!((f.slope_se - (0.35f64 / 5.0).sqrt()).abs() < 1e-14);
        let var_a = 0.35 * (0.25 + 2.25 / 5.0);
        assert!((f.covariance[0] - var_a).abs() < 1e-14);
        assert!((f.covariance[1] + 1.5 * 0.35 / 5.0).abs() < 1e-14);
    }

    #[test]
    fn normal_quantiles_match_the_tables() {
        // Printed tables (to 16 digits): z₀.₉₇₅, z₀.₈, z₀.₉₅, z₀.₉₉₅.
        for (p, z) in [
            (0.975, 1.959_963_984_540_054),
            (0.8, 0.841_621_233_572_914_3),
            (0.95, 1.644_853_626_951_472_2),
            (0.995, 2.575_829_303_548_901),
        ] {
            assert!((normal_quantile(p) - z).abs() < 1e-12, "{p}");
            assert!((normal_quantile(1.0 - p) + z).abs() < 1e-12, "{p}");
            assert!((normal_cdf(z) - p).abs() < 1e-14, "{p}");
        }
        assert!(normal_quantile(0.5).abs() < 1e-15);
        assert!(normal_quantile(0.0).is_nan() && normal_quantile(1.0).is_nan());
    }

    #[test]
    fn two_means_sample_size_matches_the_closed_form_and_cohens_table() {
        // Closed form at d = 1 (σ = 1 in both groups, Δ = 1): n = 2 (z₀.₉₇₅ + z₀.₈)² =
        // 2 (1.959964 + 0.841621)² = 15.698.
        let z = 1.959_963_984_540_054 + 0.841_621_233_572_914_3;
        let s = n_two_means(1.0, 1.0, 1.0, 0.05, 0.8);
        assert!((s.normal - 2.0 * z * z).abs() < 1e-10, "{}", s.normal);
        assert!((s.normal - 15.698).abs() < 1e-3);
        // Scale free: Δ = 3, σ = 3 is d = 1 again; unequal variances add.
        let s3 = n_two_means(-3.0, 9.0, 9.0, 0.05, 0.8);
        assert!((s3.normal - s.normal).abs() < 1e-10);
        let u = n_two_means(2.0, 1.0, 3.0, 0.05, 0.8);
        assert!((u.normal - z * z * 4.0 / 4.0).abs() < 1e-10);
        // Cohen (1988), Table 2.4.1, two-tailed α = 0.05, power 0.80: n per group 17 at
        // d = 1.0, 26 at d = 0.8, 64 at d = 0.5 (the exact noncentral-t sizes: power
        // 0.807, 0.807, 0.801 there and 0.781, 0.791, 0.795 one run below); the
        // t-corrected approximation gives the same integers.
        for (d, n) in [(1.0, 17), (0.8, 26), (0.5, 64)] {
            let s = n_two_means(d, 1.0, 1.0, 0.05, 0.8);
            assert_eq!(s.t_corrected, Some(n), "d = {d}: {s:?}");
        }
        // No effect: no size suffices.
        let z0 = n_two_means(0.0, 1.0, 1.0, 0.05, 0.8);
        assert!(z0.normal.is_infinite() && z0.t_corrected.is_none());
        assert!(n_two_means(1.0, f64::NAN, 1.0, 0.05, 0.8).normal.is_nan());
    }

    #[test]
    fn one_mean_sample_size_matches_the_closed_form() {
        // n = (z₀.₉₇₅ + z₀.₈)² σ²/Δ² = 7.849 at Δ = σ; t-corrected 10, the exact
        // noncentral-t size at d = 1 (power 0.803 at n = 10, 0.748 at 9; by quadrature of
        // the noncentral t, done by hand for this check).
        let z = 1.959_963_984_540_054 + 0.841_621_233_572_914_3;
        let s = n_one_mean(0.5, 0.25, 0.05, 0.8);
        assert!((s.normal - z * z).abs() < 1e-10);
        assert_eq!(s.t_corrected, Some(10));
    }

    #[test]
    fn proportion_sample_sizes_match_hand_computations() {
        // 0.6 against 0.4: p̄ = 0.5, √(2 p̄ q̄) = √0.5, √(p₁q₁ + p₂q₂) = √0.48;
        // n = (1.959964 √0.5 + 0.841621 √0.48)² / 0.04 = (1.385904 + 0.583087)² / 0.04
        // = 96.92 per group (97, the textbook uncorrected value).
        let n = n_two_proportions(0.6, 0.4, 0.05, 0.8);
        let h = (1.959_963_984_540_054 * 0.5f64.sqrt() + 0.841_621_233_572_914_3 * 0.48f64.sqrt())
            .powi(2)
            / 0.04;
        assert!((n - h).abs() < 1e-10 && (n - 96.92).abs() < 5e-3, "{n}");
        assert_eq!(n_two_proportions(0.4, 0.6, 0.05, 0.8), n);
        // 1 against 0.6 (a group with no variance): (1.959964 √0.32 + 0.841621 √0.24)²
        // / 0.16 = (1.108725 + 0.412309)² / 0.16 = 14.46.
        let n = n_two_proportions(1.0, 0.6, 0.05, 0.8);
        assert!((n - 14.46).abs() < 5e-3, "{n}");
        assert!(n_two_proportions(0.3, 0.3, 0.05, 0.8).is_infinite());
        assert!(n_two_proportions(1.2, 0.3, 0.05, 0.8).is_nan());
        // One proportion 0.75 against 0.5: (1.959964 × 0.5 + 0.841621 √0.1875)² / 0.0625
        // = (0.979982 + 0.364432)² / 0.0625 = 28.92.
        let n = n_one_proportion(0.75, 0.5, 0.05, 0.8);
        assert!((n - 28.92).abs() < 5e-3, "{n}");
        assert!(n_one_proportion(0.5, 0.5, 0.05, 0.8).is_infinite());
    }

    #[test]
    fn tost_on_a_hand_example() {
        // a = {0, 2}, b = {1, 3}: Δ = 1, s² = 2 each, s²/n = 1 each, se = √2, df =
        // 2² / (1 + 1) = 2, where T(t) = 1/2 + t / (2 √(2 + t²)). Margin 3:
        // lower t = 4/√2 = 2√2, p = 1/2 − 2√2/(2 √10) = 1/2 − 1/√5 = 0.052786;
        // upper t = −2/√2 = −√2, p = 1/2 − √2/4 = 0.146447; TOST p = 0.146447.
        let t = tost(&[0.0, 2.0], &[1.0, 3.0], 3.0, 0.05).unwrap();
        assert!((t.diff - 1.0).abs() < 1e-15 && (t.se - 2f64.sqrt()).abs() < 1e-15);
        assert!((t.df - 2.0).abs() < 1e-12);
        assert!(
            (t.p_lower - (0.5 - 1.0 / 5f64.sqrt())).abs() < 1e-12,
            "{t:?}"
        );
        assert!(
            (t.p_upper - (0.5 - 2f64.sqrt() / 4.0)).abs() < 1e-12,
            "{t:?}"
        );
        assert_eq!(t.p, t.p_upper);
        assert!(!t.equivalent);
        // The bound: |Δ| + t₀.₉₅,₂ se, t₀.₉₅,₂ = (2p − 1)/√(2p(1 − p)) = 0.9/√0.095:
        // 1 + √2 × 2.919986 = 5.129483. At that margin the TOST p is α exactly; above it
        // the two groups are equivalent.
        let q = 0.9 / 0.095f64.sqrt();
        assert!(
            (t.bound - (1.0 + 2f64.sqrt() * q)).abs() < 1e-9,
            "{}",
            t.bound
        );
        let at = tost(&[0.0, 2.0], &[1.0, 3.0], t.bound, 0.05).unwrap();
        assert!((at.p - 0.05).abs() < 1e-9, "{}", at.p);
        assert!(
            tost(&[0.0, 2.0], &[1.0, 3.0], t.bound * 1.01, 0.05)
                .unwrap()
                .equivalent
        );
        assert!(tost(&[0.0, 2.0], &[1.0, 3.0], 0.0, 0.05).is_none());
        assert!(tost(&[0.0], &[1.0, 3.0], 1.0, 0.05).is_none());
    }
}
