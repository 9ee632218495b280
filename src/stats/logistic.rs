//! Logistic regression of a binary outcome on one covariate, by Firth's penalised
//! likelihood, and the 50 % point with its profile-likelihood interval (issue 29: the
//! failure mode against the joint angle, and the angle where it changes).
//!
//! Model: `P(y = 1 | x) = 1 / (1 + exp(−(β₀ + β₁ z)))`, `z = (x − x̄)/s` (centred and
//! scaled for conditioning; reported back in x). Firth (1993) maximises
//! `l*(β) = l(β) + ½ ln det I(β)`, with `l` the binomial log-likelihood and
//! `I = Xᵀ W X`, `W = diag(p(1 − p))` (Jeffreys' prior as a penalty): its estimate is
//! finite under complete separation, which a sweep with a sharp transition and ten
//! seeds per angle is likely to show, where the plain maximum-likelihood slope is
//! infinite. The estimate solves the modified score equations
//! `Xᵀ (y − p + h (½ − p)) = 0`, `h` the leverages of `W^½ X I⁻¹ Xᵀ W^½`; it is
//! found by Newton steps on `l*` with step halving.
//!
//! The transition `x₅₀ = x̄ − s β₀/β₁` gets a profile penalised-likelihood interval
//! (Heinze & Schemper 2002, who recommend it over Wald's with separation): with
//! `β₀ = −β₁ z₅₀`, `l*_p(z₅₀) = max over β₁ of l*`, and the 95 % interval is where
//! `2 (l*(β̂) − l*_p) ≤ χ²₁(0.95) = 3.841`. An end the profile does not reach within
//! the search range (`±4` times the covariate's span beyond its ends) is reported as
//! open (`None`).

/// The fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogisticFit {
    /// Intercept in x: `logit p = b0 + b1 x`.
    pub b0: f64,
    /// Slope in x, per unit of x.
    pub b1: f64,
    /// The 50 % point `−b0/b1`, in x.
    pub x50: f64,
    /// Lower end of its 95 % profile interval (None: open below).
    pub x50_low: Option<f64>,
    /// Upper end (None: open above).
    pub x50_high: Option<f64>,
    /// Penalised log-likelihood at the estimate.
    pub penalised_loglik: f64,
    /// The outcomes are completely separated by x (the plain MLE would not exist).
    pub separated: bool,
    /// Newton iterations.
    pub iterations: usize,
}

/// `χ²₁` 0.95 quantile (`1.959964²`).
const CHI2_1_95: f64 = 3.841_458_820_694_124;

fn sigmoid(t: f64) -> f64 {
    if t >= 0.0 {
        1.0 / (1.0 + libm::exp(-t))
    } else {
        let e = libm::exp(t);
        e / (1.0 + e)
    }
}

/// `ln(1 + e^t)`, without overflow.
fn log1pexp(t: f64) -> f64 {
    if t > 0.0 {
        t + libm::log1p(libm::exp(-t))
    } else {
        libm::log1p(libm::exp(t))
    }
}

/// `l*(β)` on the scaled covariate, and the pieces of a Newton step: the modified score
/// and the information.
struct Eval {
    pen: f64,
    score: [f64; 2],
    info: [[f64; 2]; 2],
}

fn eval(z: &[f64], y: &[bool], b: [f64; 2]) -> Eval {
    let (ll, info) = loglik_and_information(z, y, b);
    let det = info[0][0] * info[1][1] - info[0][1] * info[0][1];
    let mut score = [0.0; 2];
    if det > 0.0 {
        let inv = [
            [info[1][1] / det, -info[0][1] / det],
            [-info[0][1] / det, info[0][0] / det],
        ];
        for (&zi, &yi) in z.iter().zip(y) {
            let p = sigmoid(b[0] + b[1] * zi);
            let w = p * (1.0 - p);
            let h = w * (inv[0][0] + 2.0 * inv[0][1] * zi + inv[1][1] * zi * zi);
            let r = f64::from(u8::from(yi)) - p + h * (0.5 - p);
            score[0] += r;
            score[1] += r * zi;
        }
    }
    Eval {
        pen: ll + 0.5 * libm::log(det.max(f64::MIN_POSITIVE)),
        score,
        info,
    }
}

/// The binomial log-likelihood `l(β)` and the information `XᵀWX`, in one pass.
fn loglik_and_information(z: &[f64], y: &[bool], b: [f64; 2]) -> (f64, [[f64; 2]; 2]) {
    let mut ll = 0.0;
    let mut info = [[0.0; 2]; 2];
    for (&zi, &yi) in z.iter().zip(y) {
        let t = b[0] + b[1] * zi;
        // ln p = −ln(1 + e^−t), ln(1 − p) = −ln(1 + e^t).
        ll -= if yi { log1pexp(-t) } else { log1pexp(t) };
        let p = sigmoid(t);
        let w = p * (1.0 - p);
        info[0][0] += w;
        info[0][1] += w * zi;
        info[1][1] += w * zi * zi;
    }
    info[1][0] = info[0][1];
    (ll, info)
}

/// `l*(β)` alone (the profile's many evaluations need no score).
fn pen_only(z: &[f64], y: &[bool], b: [f64; 2]) -> f64 {
    let (ll, i) = loglik_and_information(z, y, b);
    ll + 0.5 * libm::log((i[0][0] * i[1][1] - i[0][1] * i[0][1]).max(f64::MIN_POSITIVE))
}

/// The penalised log-likelihood `l*` at `(b0, b1)` in x (for checks).
pub fn penalised_loglik(x: &[f64], y: &[bool], b0: f64, b1: f64) -> f64 {
    eval(x, y, [b0, b1]).pen
}

/// Whether some threshold on x separates the outcomes completely (all of one class at
/// or below it, all of the other above), in either direction.
pub fn separated(x: &[f64], y: &[bool]) -> bool {
    let max_of = |c: bool| {
        x.iter()
            .zip(y)
            .filter(|(_, v)| **v == c)
            .map(|(a, _)| *a)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let min_of = |c: bool| {
        x.iter()
            .zip(y)
            .filter(|(_, v)| **v == c)
            .map(|(a, _)| *a)
            .fold(f64::INFINITY, f64::min)
    };
    max_of(false) < min_of(true) || max_of(true) < min_of(false)
}

/// Maximise `l*` from `b` (scaled covariate); `None` if it does not converge. Newton
/// steps on the exact Hessian of `l*` (the modified score's Jacobian, by central
/// differences of the closed-form score, step 1e-5: the score is smooth, so the
/// Hessian's error ~1e-10 only slows the last steps), with step halving; Fisher scoring
/// alone (`I⁻¹ U*`) converges only linearly where the penalty dominates (separation).
/// Converged when the modified score is below 1e-11 of the number of points.
fn maximise(z: &[f64], y: &[bool], mut b: [f64; 2]) -> Option<([f64; 2], f64, usize)> {
    let mut e = eval(z, y, b);
    let tol = 1e-11 * z.len() as f64;
    for it in 1..=500 {
        if e.score[0].abs().max(e.score[1].abs()) < tol {
            return Some((b, e.pen, it - 1));
        }
        // −Hessian by central differences of the score; Fisher information where that
        // is not positive definite.
        let h = 1e-5;
        let mut m = [[0.0; 2]; 2];
        for j in 0..2 {
            let (mut bp, mut bm) = (b, b);
            bp[j] += h;
            bm[j] -= h;
            let (sp, sm) = (eval(z, y, bp).score, eval(z, y, bm).score);
            for i in 0..2 {
                m[i][j] = -(sp[i] - sm[i]) / (2.0 * h);
            }
        }
        let sym = 0.5 * (m[0][1] + m[1][0]);
        m[0][1] = sym;
        m[1][0] = sym;
        let det_m = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        if !(m[0][0] > 0.0 && det_m > 0.0) {
            m = e.info;
        }
        let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        if det.is_nan() || det <= 0.0 {
            return None;
        }
        let step = [
            (m[1][1] * e.score[0] - m[0][1] * e.score[1]) / det,
            (-m[1][0] * e.score[0] + m[0][0] * e.score[1]) / det,
        ];
        let mut lam = 1.0;
        let (nb, ne) = loop {
            let nb = [b[0] + lam * step[0], b[1] + lam * step[1]];
            let ne = eval(z, y, nb);
            if ne.pen >= e.pen - 1e-12 * e.pen.abs().max(1.0) || lam < 1e-6 {
                break (nb, ne);
            }
            lam *= 0.5;
        };
        b = nb;
        e = ne;
    }
    None
}

/// `max over β₁ of l*(−β₁ z₅₀, β₁)` (golden-section search on a bracket grown from
/// `start`, the slope's sign kept).
fn profile(z: &[f64], y: &[bool], z50: f64, start: f64) -> f64 {
    let f = |b1: f64| pen_only(z, y, [-b1 * z50, b1]);
    let sign = if start < 0.0 { -1.0 } else { 1.0 };
    // Bracket on |β₁| in (0, hi]: grow hi while f still rises.
    let (mut lo, mut hi) = (0.0_f64, start.abs().max(1e-3));
    while f(sign * 2.0 * hi) > f(sign * hi) && hi < 1e4 {
        lo = hi * 0.5;
        hi *= 2.0;
    }
    hi *= 2.0;
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut c) = (lo, hi);
    let mut x1 = c - g * (c - a);
    let mut x2 = a + g * (c - a);
    let (mut f1, mut f2) = (f(sign * x1), f(sign * x2));
    for _ in 0..200 {
        if f1 < f2 {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + g * (c - a);
            f2 = f(sign * x2);
        } else {
            c = x2;
            x2 = x1;
            f2 = f1;
            x1 = c - g * (c - a);
            f1 = f(sign * x1);
        }
        if (c - a) <= 1e-8 * c.max(1e-12) {
            break;
        }
    }
    f1.max(f2).max(f(0.0))
}

/// Firth logistic fit of `y` on `x` with the 50 % point's profile interval; `None`
/// when the data cannot carry it (fewer than 3 points, one outcome only, or one value
/// of x).
pub fn fit(x: &[f64], y: &[bool]) -> Option<LogisticFit> {
    let n = x.len();
    if n < 3 || n != y.len() || y.iter().all(|&v| v) || y.iter().all(|&v| !v) {
        return None;
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let s = libm::sqrt(x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64);
    if s.is_nan() || s <= 0.0 {
        return None;
    }
    let z: Vec<f64> = x.iter().map(|v| (v - mean) / s).collect();
    let (b, pen, iterations) = maximise(&z, y, [0.0, 0.0])?;
    if b[1] == 0.0 {
        return None;
    }
    let z50 = -b[0] / b[1];
    let (zmin, zmax) = z
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, c), &v| {
            (a.min(v), c.max(v))
        });
    let span = zmax - zmin;
    // The profile deviance minus the χ² quantile: negative inside the interval.
    let dev = |zz: f64| 2.0 * (pen - profile(&z, y, zz, b[1])) - CHI2_1_95;
    let end = |far: f64| -> Option<f64> {
        if dev(far) <= 0.0 {
            return None;
        }
        let (mut inside, mut outside) = (z50, far);
        for _ in 0..100 {
            let mid = 0.5 * (inside + outside);
            if dev(mid) <= 0.0 {
                inside = mid;
            } else {
                outside = mid;
            }
            if (outside - inside).abs() < 1e-7 * span {
                break;
            }
        }
        Some(mean + s * 0.5 * (inside + outside))
    };
    let low = end(zmin - 4.0 * span);
    let high = end(zmax + 4.0 * span);
    Some(LogisticFit {
        b0: b[0] - b[1] * mean / s,
        b1: b[1] / s,
        x50: mean + s * z50,
        x50_low: low,
        x50_high: high,
        penalised_loglik: pen,
        separated: separated(x, y),
        iterations,
    })
}
