//! Levenberg-Marquardt fitting of the creep laws (faer for the linear algebra).
//!
//! * Parameters: moduli, viscosities, k and sigma_f are fitted as `ln p` (so they stay
//!   positive); alpha as `logit(alpha)`, so it stays in (0, 1) (alpha = 1 is approached as a
//!   limit, or can be held with a fixed value). Fixed parameters keep their value.
//! * Residuals `r_i = w_i (y_i - m_i)` with `w_i = 1` (absolute), `w_i = 1/|y_i|` (relative)
//!   or `w_i^2` the time a point stands for (interval, [`interval_weights_squared`]);
//!   `chi2 = sum r_i^2`. The Jacobian is analytic (derivatives of the closed forms).
//! * Start: deterministic. A grid over the nonlinear quantities (the two Kelvin time constants,
//!   alpha, k, sigma_f) and, for each grid point, an exact non-negative least-squares solve for
//!   the linear coefficients (the compliances 1/E1, 1/E2, 1/E3 and the viscoplastic fluidity
//!   1/eta4): every active-set subset of the at most four coefficients is solved and the best
//!   feasible one kept. The grid point with the smallest chi2 starts LM.
//! * Covariance (convention): `C = (J^T J)^-1 chi2/(n - p)` for the weighted Jacobian `J` in the
//!   fitted (transformed) variables, mapped to the physical parameters by the delta method
//!   `C_p = D C D`, `D = diag(dp/dtheta)`. Standard errors are `sqrt(diag C_p)`; the
//!   correlation is `C_p,ij / sqrt(C_p,ii C_p,jj)` over the free parameters.
//! * Statistics: `r2 = 1 - chi2 / sum w_i^2 (y_i - ybar_w)^2` with the weighted mean `ybar_w`;
//!   `rmse = sqrt(sum (y_i - m_i)^2 / n)` (unweighted, strain units);
//!   `aic = n ln(chi2/n) + 2 p` with `p` the number of fitted parameters.
//! * The two Kelvin elements are reported with `eta2/E2` below the third element's time
//!   constant (`eta3/E3`; `(eta30 alpha/E3)^(1/alpha)` for eq (4), which is the time at which its
//!   exponent reaches 1); where the model is symmetric under swapping them (eq (2), printed
//!   eq (7), alpha = 1) they are swapped into that order, otherwise (alpha < 1: the elements
//!   differ) the start enforces the order and a note says if the optimum left it.
//! * sigma_f cannot be separated from eta4/eta40 with a single stress level; it must then be
//!   fixed. For `eq7-printed` only alpha*eta30 is identifiable, so alpha is held (at the fixed
//!   value given, else 1) and a note says so.
//!
//! The driver ([`fit`]) is here; the start (grid and NNLS) is in `fit/start.rs` and
//! `fit/nnls.rs`, Levenberg-Marquardt and the covariance in `fit/lm.rs`.

// Index loops over the small dense systems read more clearly than iterator chains.
#![allow(clippy::needless_range_loop)]

mod lm;
mod nnls;
mod start;

use crate::creep_law::history::{StressHistory, check_times};
use crate::creep_law::kernel;
use crate::creep_law::models::{Model, Params, check_param};
use crate::error::{Error, Result};
use faer::Mat;
use lm::Problem;
use start::start_values;

/// One creep record: a stress history and its measured strains.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// The loading.
    pub history: StressHistory,
    /// Strictly increasing, non-negative times.
    pub times: Vec<f64>,
    /// Measured strains, one per time.
    pub strains: Vec<f64>,
}

impl Curve {
    /// A checked curve.
    pub fn new(history: StressHistory, times: Vec<f64>, strains: Vec<f64>) -> Result<Curve> {
        check_times(&times)?;
        if strains.len() != times.len() {
            return Err(Error::argument(
                "strain",
                format!("{} strains for {} times", strains.len(), times.len()),
            ));
        }
        if let Some(s) = strains.iter().find(|s| !s.is_finite()) {
            return Err(Error::argument(
                "strain",
                format!("strains must be finite, got {s}"),
            ));
        }
        Ok(Curve {
            history,
            times,
            strains,
        })
    }
}

/// Weighting of the residuals.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Weights {
    /// `w_i = 1/|y_i|`: relative residuals.
    #[default]
    Relative,
    /// `w_i = 1`: absolute residuals.
    Absolute,
    /// `w_i^2` = the time the point stands for (half the interval to each neighbour, the
    /// trapezoid rule), normalised to mean 1; a point at `t = 0` gets 1. chi2 is then the
    /// time integral of the squared residual (over the mean interval), however the curve is
    /// sampled. See [`interval_weights_squared`].
    Interval,
}

impl Weights {
    /// Every weighting, in the order the CLI lists them.
    pub const ALL: [Weights; 3] = [Weights::Relative, Weights::Absolute, Weights::Interval];

    /// The weighting's CLI / JSON name.
    pub fn name(self) -> &'static str {
        match self {
            Weights::Relative => "relative",
            Weights::Absolute => "absolute",
            Weights::Interval => "interval",
        }
    }
}

/// The CLI / JSON names ([`Weights::name`]).
impl std::str::FromStr for Weights {
    type Err = Error;

    fn from_str(s: &str) -> Result<Weights> {
        Weights::ALL
            .into_iter()
            .find(|w| w.name() == s)
            .ok_or_else(|| {
                Error::argument(
                    "weights",
                    format!("unknown weighting `{s}`; accepted: relative, absolute, interval"),
                )
            })
    }
}

/// The squared weights of [`Weights::Interval`] for one curve's `times` (strictly
/// increasing): `d_i = (t_(i+1) - t_(i-1))/2` (one-sided halves at the ends), divided by
/// their mean; a point at `t = 0` (the load point of a creep record) gets 1, one ordinary
/// point's weight. A single point gets 1.
pub fn interval_weights_squared(times: &[f64]) -> Vec<f64> {
    let n = times.len();
    if n < 2 {
        return vec![1.0; n];
    }
    let d: Vec<f64> = (0..n)
        .map(|i| (times[(i + 1).min(n - 1)] - times[i.saturating_sub(1)]) / 2.0)
        .collect();
    let mean = d.iter().sum::<f64>() / n as f64;
    d.iter()
        .zip(times)
        .map(|(&di, &t)| if t == 0.0 { 1.0 } else { di / mean })
        .collect()
}

/// Fit options.
#[derive(Clone, Debug, PartialEq)]
pub struct FitOptions {
    /// Parameters held at the given value.
    pub fixed: Vec<(String, f64)>,
    /// Residual weighting.
    pub weights: Weights,
    /// Maximum number of LM iterations.
    pub max_iterations: usize,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            fixed: Vec::new(),
            weights: Weights::Relative,
            max_iterations: 2000,
        }
    }
}

/// An ordered `name -> value` map that serialises as a JSON object in insertion order.
#[derive(Clone, Debug, PartialEq)]
pub struct NamedValues<V>(pub Vec<(String, V)>);

impl<V> NamedValues<V> {
    /// Value of `name`.
    pub fn get(&self, name: &str) -> Option<&V> {
        self.0.iter().find(|(n, _)| n == name).map(|(_, v)| v)
    }
}

impl<V: serde::Serialize> serde::Serialize for NamedValues<V> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            m.serialize_entry(k, v)?;
        }
        m.end()
    }
}

/// Read as written, in the file's order; a value is read through `V`'s reading, with
/// `f64` values `null` read as NaN (an undetermined standard error).
impl<'de, V: NamedValue> serde::Deserialize<'de> for NamedValues<V> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct Entries<V>(std::marker::PhantomData<V>);
        impl<'de, V: NamedValue> serde::de::Visitor<'de> for Entries<V> {
            type Value = NamedValues<V>;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a map of names to values")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut m: A,
            ) -> std::result::Result<Self::Value, A::Error> {
                let mut out = Vec::new();
                while let Some((k, v)) = m.next_entry::<String, V::Read>()? {
                    out.push((k, V::from_read(v)));
                }
                Ok(NamedValues(out))
            }
        }
        d.deserialize_map(Entries(std::marker::PhantomData))
    }
}

/// A value of a [`NamedValues`] map as it is read back.
pub trait NamedValue: Sized {
    /// What is read.
    type Read: for<'de> serde::Deserialize<'de>;
    /// The value from what is read.
    fn from_read(r: Self::Read) -> Self;
}

impl NamedValue for f64 {
    type Read = crate::nullable::Float;
    fn from_read(r: Self::Read) -> Self {
        r.0
    }
}

impl<V: NamedValue> NamedValue for NamedValues<V> {
    type Read = NamedValues<V>;
    fn from_read(r: Self::Read) -> Self {
        r
    }
}

/// Result of a fit. Non-finite numbers (e.g. an undetermined standard error) serialise as
/// JSON `null`.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct FitReport {
    /// The model.
    pub model: Model,
    /// Parameter values (fixed ones included), in the model's order.
    pub params: NamedValues<f64>,
    /// Standard errors; 0 for fixed parameters, NaN (null) where the covariance is singular.
    pub stderr: NamedValues<f64>,
    /// Correlation matrix of the fitted parameters.
    pub correlation: NamedValues<NamedValues<f64>>,
    /// Weighted sum of squared residuals.
    #[serde(deserialize_with = "crate::nullable::f64_or_nan")]
    pub chi2: f64,
    /// Weighted coefficient of determination.
    #[serde(deserialize_with = "crate::nullable::f64_or_nan")]
    pub r2: f64,
    /// Unweighted root-mean-square residual (strain).
    #[serde(deserialize_with = "crate::nullable::f64_or_nan")]
    pub rmse: f64,
    /// `n ln(chi2/n) + 2 p`.
    #[serde(deserialize_with = "crate::nullable::f64_or_nan")]
    pub aic: f64,
    /// Number of data points.
    pub n: usize,
    /// Number of fitted parameters `p`.
    pub n_free: usize,
    /// Names of the parameters held fixed (by the user or by the fitter, see `notes`).
    pub fixed: Vec<String>,
    /// The weighting used.
    pub weights: Weights,
    /// LM iterations performed (summed over all starts).
    pub iterations: usize,
    /// Whether LM met its convergence test (else it stopped at `max_iterations`).
    pub converged: bool,
    /// What the fitter decided for the user (held parameters, ordering).
    pub notes: Vec<String>,
}

impl FitReport {
    /// The fitted parameters as [`Params`].
    pub fn to_params(&self) -> Result<Params> {
        let v: Vec<f64> = self.params.0.iter().map(|(_, v)| *v).collect();
        Params::new(self.model, &v)
    }
}

/// One data point, stacked over curves.
struct Point<'a> {
    history: &'a StressHistory,
    t: f64,
    y: f64,
    w: f64,
}

/// Fit `model` to `curves` (all share the parameters).
///
/// The steps, each a function below: [`held_by_user`] (fixed parameters, and alpha for
/// `eq7-printed`), [`stack_points`] (data and weights), [`stress_levels`] and
/// [`check_sigma_f`] (is sigma_f identifiable, does the viscoplastic element act),
/// [`start_values`] (grid + exact NNLS), [`Problem::minimise`] (LM from every start),
/// [`order_kelvin`] (report the shorter Kelvin time first), [`Problem::covariance`] and
/// [`statistics`].
pub fn fit(model: Model, curves: &[Curve], options: &FitOptions) -> Result<FitReport> {
    if curves.is_empty() {
        return Err(Error::argument("data", "no curves to fit"));
    }
    let names = model.param_names();
    let np = names.len();
    let mut notes = Vec::new();
    let fixed = held_by_user(model, options, &mut notes)?;
    let points = stack_points(curves, options.weights)?;
    let n = points.len();
    let levels = stress_levels(curves);
    let vp_idle = check_sigma_f(model, &fixed, &levels, &mut notes)?;

    // deterministic start; an idle viscoplastic element is held at its start values
    let starts = start_values(model, &points, &levels, &fixed)?;
    let mut held = fixed.clone();
    if vp_idle {
        let (ieta4, ik) = viscoplastic_indices(model);
        held[ieta4].get_or_insert(starts[0][ieta4]);
        if let Some(i) = ik {
            held[i].get_or_insert(starts[0][i]);
        }
    }
    let problem = Problem::new(model, &points, &held, &starts[0])?;
    let p = problem.free.len();
    let (theta, converged, iterations) = problem.minimise(&starts, options.max_iterations)?;
    let (theta, values, chi2, jac) = order_kelvin(&problem, theta, &held, &mut notes);
    let cov = problem.covariance(&theta, &values, chi2, &jac, &mut notes);
    let (stderr, correlation) = stderr_and_correlation(names, &problem.free, &cov);
    let params = Params::new(model, &values)?;
    let (r2, rmse) = statistics(&params, &points, chi2);
    let nf = n as f64;
    Ok(FitReport {
        model,
        params: NamedValues(
            names
                .iter()
                .zip(&values)
                .map(|(n, v)| (n.to_string(), *v))
                .collect(),
        ),
        stderr,
        correlation,
        chi2,
        r2,
        rmse,
        aic: nf * libm::log(chi2 / nf) + 2.0 * p as f64,
        n,
        n_free: p,
        fixed: (0..np)
            .filter(|&i| held[i].is_some())
            .map(|i| names[i].to_string())
            .collect(),
        weights: options.weights,
        iterations,
        converged,
        notes,
    })
}

/// Standard errors of every parameter (0 for held ones) and the correlation matrix of the
/// free ones, from their covariance `cov` (module doc).
fn stderr_and_correlation(
    names: &[&str],
    free: &[usize],
    cov: &Mat<f64>,
) -> (NamedValues<f64>, NamedValues<NamedValues<f64>>) {
    let np = names.len();
    let mut stderr = Vec::with_capacity(np);
    for i in 0..np {
        let se = match free.iter().position(|&f| f == i) {
            Some(j) => cov[(j, j)].sqrt(),
            None => 0.0,
        };
        stderr.push((names[i].to_string(), se));
    }
    let correlation = NamedValues(
        free.iter()
            .enumerate()
            .map(|(j, &i)| {
                let row = free
                    .iter()
                    .enumerate()
                    .map(|(l, &m)| {
                        let c = cov[(j, l)] / (cov[(j, j)] * cov[(l, l)]).sqrt();
                        (
                            names[m].to_string(),
                            if j == l && c.is_finite() { 1.0 } else { c },
                        )
                    })
                    .collect();
                (names[i].to_string(), NamedValues(row))
            })
            .collect(),
    );
    (NamedValues(stderr), correlation)
}

/// The parameters the user holds (checked against their ranges); for `eq7-printed` alpha
/// too (at 1 unless given), since only alpha*eta30 is identifiable there.
fn held_by_user(
    model: Model,
    options: &FitOptions,
    notes: &mut Vec<String>,
) -> Result<Vec<Option<f64>>> {
    let names = model.param_names();
    let mut fixed: Vec<Option<f64>> = vec![None; names.len()];
    for (name, v) in &options.fixed {
        let Some(i) = model.param_index(name) else {
            return Err(Error::argument(
                name.as_str(),
                format!(
                    "unknown parameter for model {model}; accepted: {}",
                    names.join(", ")
                ),
            ));
        };
        check_param(name, model.param_kind(i), *v)?;
        fixed[i] = Some(*v);
    }
    if model == Model::Eq7Printed {
        let i = model.param_index("alpha").unwrap_or(5);
        let a = *fixed[i].get_or_insert(1.0);
        notes.push(format!(
            "eq7-printed: only alpha*eta30 is identifiable, so alpha is held at {a} \
             (choose it with --fix alpha=VALUE); eta30 is conditional on it"
        ));
    }
    Ok(fixed)
}

/// The data points of all curves, stacked, each with its residual weight.
fn stack_points(curves: &[Curve], weights: Weights) -> Result<Vec<Point<'_>>> {
    let mut points = Vec::new();
    for (c, curve) in curves.iter().enumerate() {
        check_times(&curve.times)?;
        if curve.times.len() != curve.strains.len() {
            return Err(Error::argument(
                "strain",
                format!("curve {}: strains and times differ in length", c + 1),
            ));
        }
        let w2 = match weights {
            Weights::Interval => interval_weights_squared(&curve.times),
            _ => Vec::new(),
        };
        for (k, (&t, &y)) in curve.times.iter().zip(&curve.strains).enumerate() {
            if !y.is_finite() {
                return Err(Error::argument(
                    "strain",
                    format!("curve {}: strain at t = {t} is not finite", c + 1),
                ));
            }
            let w = match weights {
                Weights::Absolute => 1.0,
                Weights::Relative => {
                    if y == 0.0 {
                        return Err(Error::argument(
                            "weights",
                            format!(
                                "relative weights need non-zero strains; curve {} has strain 0 at \
                                 t = {t} (use --weights absolute)",
                                c + 1
                            ),
                        ));
                    }
                    1.0 / y.abs()
                }
                Weights::Interval => w2[k].sqrt(),
            };
            points.push(Point {
                history: &curve.history,
                t,
                y,
                w,
            });
        }
    }
    Ok(points)
}

/// The distinct stress levels of all curves, ascending.
fn stress_levels(curves: &[Curve]) -> Vec<f64> {
    let mut levels: Vec<f64> = Vec::new();
    for c in curves {
        for l in c.history.levels() {
            if !levels.contains(&l) {
                levels.push(l);
            }
        }
    }
    levels.sort_by(f64::total_cmp);
    levels
}

/// Indices of eta4/eta40 and (eq (7) variants) k.
fn viscoplastic_indices(model: Model) -> (usize, Option<usize>) {
    let np = model.param_names().len();
    (
        np - 3 + usize::from(model == Model::Eq2), // eta4 (eq2: index 5) / eta40 (6)
        model.param_index("k"),
    )
}

/// Refuse a free sigma_f with fewer than two positive stress levels (one curve cannot
/// separate it from eta4/eta40); return whether the viscoplastic element is idle (no stress
/// above a fixed sigma_f), in which case a note says its parameters are held.
fn check_sigma_f(
    model: Model,
    fixed: &[Option<f64>],
    levels: &[f64],
    notes: &mut Vec<String>,
) -> Result<bool> {
    let names = model.param_names();
    let isf = names.len() - 1;
    let (ieta4, ik) = viscoplastic_indices(model);
    let max_stress = levels.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if fixed[isf].is_none() && levels.iter().filter(|&&l| l > 0.0).count() < 2 {
        return Err(Error::argument(
            "sigma_f",
            "one stress level cannot separate sigma_f from eta4/eta40: fix it with \
             --fix sigma_f=VALUE, or fit records at two or more stress levels",
        ));
    }
    let vp_idle = fixed[isf].is_some_and(|sf| max_stress <= sf);
    if vp_idle {
        notes.push(format!(
            "no stress exceeds sigma_f, so the viscoplastic element never acts: {}{} held at \
             their start values",
            names[ieta4],
            ik.map_or(String::new(), |i| format!(" and {}", names[i]))
        ));
    }
    Ok(vp_idle)
}

/// Report the two Kelvin elements with eta2/E2 the shorter time constant: swapped where the
/// model is symmetric under the exchange (and all four of their parameters are free), else a
/// note. Returns theta, the values, chi2 and the weighted Jacobian at the reported point.
fn order_kelvin(
    problem: &Problem<'_>,
    mut theta: Vec<f64>,
    held: &[Option<f64>],
    notes: &mut Vec<String>,
) -> (Vec<f64>, Vec<f64>, f64, Mat<f64>) {
    let model = problem.model;
    let mut jac = Mat::<f64>::zeros(problem.points.len(), problem.free.len());
    let (_, mut chi2) = problem
        .evaluate(&theta, Some(&mut jac))
        .expect("accepted point is finite");
    let mut values = problem.full(&theta);
    let tau2 = values[2] / values[1];
    let (tau3, swappable) = match model {
        Model::Eq2 => (values[4] / values[3], true),
        Model::Eq7Printed => (values[4] * values[5] / values[3], true),
        _ => {
            let a = values[5];
            (libm::pow(values[4] * a / values[3], 1.0 / a), a == 1.0)
        }
    };
    if tau2 > tau3 {
        let sym = held[1].is_none() && held[2].is_none() && held[3].is_none() && held[4].is_none();
        if swappable && sym {
            let a = if model == Model::Eq2 { 1.0 } else { values[5] };
            let (e2, eta2) = (values[1], values[2]);
            values[1] = values[3];
            values[2] = values[4] * a;
            values[3] = e2;
            values[4] = eta2 / a;
            theta = problem.theta_of(&values);
            chi2 = problem
                .evaluate(&theta, Some(&mut jac))
                .expect("swapped model is the same")
                .1;
            notes.push("Kelvin elements swapped so that eta2/E2 is the shorter time".into());
        } else {
            notes.push(format!(
                "the optimum has eta2/E2 = {tau2} above the third element's time constant \
                 {tau3}; the elements are not interchangeable here, so they are reported as found"
            ));
        }
    }
    (theta, values, chi2, jac)
}

/// `(r2, rmse)` of `params` on `points` (module doc: weighted r2, unweighted rmse).
fn statistics(params: &Params, points: &[Point<'_>], chi2: f64) -> (f64, f64) {
    let core = params.core();
    let sw2: f64 = points.iter().map(|pt| pt.w * pt.w).sum();
    let ybar = points.iter().map(|pt| pt.w * pt.w * pt.y).sum::<f64>() / sw2;
    let sstot: f64 = points.iter().map(|pt| (pt.w * (pt.y - ybar)).powi(2)).sum();
    let mut ss = 0.0;
    for pt in points {
        let m = kernel::eval_unchecked(&core, pt.history, pt.t).0;
        ss += (pt.y - m).powi(2);
    }
    (1.0 - chi2 / sstot, (ss / points.len() as f64).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::creep_law::models::{EQ7_NAMES, ParamKind};

    /// The analytic gradient matches central finite differences. Relative step 1e-5: the
    /// truncation error is ~1e-10 relative; rounding in the two strains (~1e-16 |f| each)
    /// contributes up to 1e-16 |f|/h, so the tolerance is `1e-7 |g| + 1e-14 |f|/h`.
    #[test]
    fn analytic_gradient_matches_finite_differences() {
        let mut worst = 0.0f64;
        let hist = StressHistory::staged(&[(3.0, 0.0), (6.0, 40.0), (4.0, 90.0)]).unwrap();
        let base = [
            900.0, 2000.0, 3000.0, 1500.0, 20000.0, 0.6, 1.0e6, 0.01, 3.5,
        ];
        for model in [Model::Eq2, Model::Eq7, Model::Eq7Printed, Model::Eq7Ode] {
            let vals: Vec<f64> = model
                .param_names()
                .iter()
                .map(|n| base[EQ7_NAMES.iter().position(|m| m == n).unwrap_or(4)])
                .collect();
            let vals: Vec<f64> = if model == Model::Eq2 {
                let mut v = vals;
                v[5] = 1.0e6;
                v[6] = 3.5;
                v
            } else {
                vals
            };
            let params = Params::new(model, &vals).unwrap();
            for &t in &[0.5, 20.0, 60.0, 150.0] {
                let (_, g) = kernel::strain_gradient(&params.core(), &hist, t);
                for (i, &slot) in model.core_slots().iter().enumerate() {
                    let h = 1e-5 * vals[i];
                    let (mut up, mut dn) = (vals.clone(), vals.clone());
                    up[i] += h;
                    dn[i] -= h;
                    if model.param_kind(i) == ParamKind::Exponent {
                        up[i] = up[i].min(1.0);
                    }
                    let f = |v: &[f64]| {
                        kernel::eval_unchecked(&Params::new(model, v).unwrap().core(), &hist, t).0
                    };
                    let fd = (f(&up) - f(&dn)) / (up[i] - dn[i]);
                    let tol = 1e-7 * g[slot].abs() + 1e-14 * f(&vals).abs() / h;
                    worst = worst.max((fd - g[slot]).abs() / tol);
                    assert!(
                        (fd - g[slot]).abs() <= tol,
                        "{model} t={t} {}: fd {fd} analytic {}",
                        model.param_names()[i],
                        g[slot]
                    );
                }
            }
        }
        println!("gradient vs finite differences: max |fd - g|/tol = {worst:.2e}");
    }
}
