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

// Index loops over the small dense systems read more clearly than iterator chains.
#![allow(clippy::needless_range_loop)]

use crate::creep_law::graded::{self, StressHistory};
use crate::creep_law::nishihara::{Model, ParamKind, Params, Third, check_param};
use crate::error::{Error, Result};
use faer::Mat;
use faer::linalg::solvers::{DenseSolveCore, Solve};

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
        graded::check_times(&times)?;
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
#[derive(
    Clone,
    Copy,
    Debug,
    PartialEq,
    Eq,
    Default,
    serde::Serialize,
    serde::Deserialize,
    clap::ValueEnum,
)]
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

/// Result of a fit. Non-finite numbers (e.g. an undetermined standard error) serialise as
/// JSON `null`.
#[derive(Clone, Debug, serde::Serialize)]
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
    pub chi2: f64,
    /// Weighted coefficient of determination.
    pub r2: f64,
    /// Unweighted root-mean-square residual (strain).
    pub rmse: f64,
    /// `n ln(chi2/n) + 2 p`.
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

    let mut stderr = Vec::with_capacity(np);
    for i in 0..np {
        let se = match problem.free.iter().position(|&f| f == i) {
            Some(j) => cov[(j, j)].sqrt(),
            None => 0.0,
        };
        stderr.push((names[i].to_string(), se));
    }
    let free = &problem.free;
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
        stderr: NamedValues(stderr),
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
        graded::check_times(&curve.times)?;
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

/// The least-squares problem in the fitted variables `theta` (transformed free parameters).
struct Problem<'a> {
    model: Model,
    points: &'a [Point<'a>],
    kinds: Vec<ParamKind>,
    /// Indices of the free parameters.
    free: Vec<usize>,
    /// Values of every parameter; the held ones are used as they are.
    base: Vec<f64>,
}

impl<'a> Problem<'a> {
    /// Parameters held where `held` says, free elsewhere; `start` fills the base values.
    fn new(
        model: Model,
        points: &'a [Point<'a>],
        held: &[Option<f64>],
        start: &[f64],
    ) -> Result<Problem<'a>> {
        let np = held.len();
        let free: Vec<usize> = (0..np).filter(|&i| held[i].is_none()).collect();
        let (n, p) = (points.len(), free.len());
        if n <= p {
            return Err(Error::argument(
                "data",
                format!("{n} data points cannot determine {p} free parameters (need n > p)"),
            ));
        }
        let mut base = start.to_vec();
        for i in 0..np {
            if let Some(v) = held[i] {
                base[i] = v;
            }
        }
        Ok(Problem {
            model,
            points,
            kinds: (0..np).map(|i| model.param_kind(i)).collect(),
            free,
            base,
        })
    }

    fn theta_of(&self, values: &[f64]) -> Vec<f64> {
        self.free
            .iter()
            .map(|&i| to_theta(self.kinds[i], values[i]))
            .collect()
    }

    fn full(&self, theta: &[f64]) -> Vec<f64> {
        let mut v = self.base.clone();
        for (j, &i) in self.free.iter().enumerate() {
            v[i] = from_theta(self.kinds[i], theta[j]);
        }
        v
    }

    /// Weighted residuals and chi2 at `theta`, and optionally the weighted Jacobian of the
    /// model in theta; `None` where the model or a derivative is not finite.
    fn evaluate(&self, theta: &[f64], jac: Option<&mut Mat<f64>>) -> Option<(Vec<f64>, f64)> {
        let v = self.full(theta);
        let params = Params::new(self.model, &v).ok()?;
        let core = params.core();
        let slots = self.model.core_slots();
        let dpdt: Vec<f64> = self
            .free
            .iter()
            .zip(theta)
            .map(|(&i, &th)| dp_dtheta(self.kinds[i], v[i], th))
            .collect();
        let mut r = Vec::with_capacity(self.points.len());
        let mut chi2 = 0.0;
        let mut jac = jac;
        for (row, pt) in self.points.iter().enumerate() {
            let (m, g) = graded::strain_gradient(&core, pt.history, pt.t);
            if !m.is_finite() {
                return None;
            }
            let ri = pt.w * (pt.y - m);
            chi2 += ri * ri;
            r.push(ri);
            if let Some(j) = jac.as_deref_mut() {
                for (col, &i) in self.free.iter().enumerate() {
                    let d = pt.w * g[slots[i]] * dpdt[col];
                    if !d.is_finite() {
                        return None;
                    }
                    j[(row, col)] = d;
                }
            }
        }
        Some((r, chi2))
    }

    /// LM from every start; the lowest chi2 wins (ties: the earlier start). Returns theta,
    /// whether the winner converged, and the iterations summed over all starts.
    fn minimise(
        &self,
        starts: &[Vec<f64>],
        max_iterations: usize,
    ) -> Result<(Vec<f64>, bool, usize)> {
        let mut best: Option<(Vec<f64>, f64, usize, bool)> = None;
        let mut iterations = 0;
        for st in starts {
            if let Some(res) = self.levenberg_marquardt(&self.theta_of(st), max_iterations) {
                iterations += res.2;
                if best.as_ref().is_none_or(|b| res.1 < b.1) {
                    best = Some(res);
                }
            }
        }
        let Some((theta, _, _, converged)) = best else {
            return Err(Error::argument(
                "data",
                "the model is not finite at the start values (times too large for exp(k t)?)",
            ));
        };
        Ok((theta, converged, iterations))
    }

    /// One LM run from `theta0`: `(theta, chi2, iterations, converged)`.
    fn levenberg_marquardt(
        &self,
        theta0: &[f64],
        max_iterations: usize,
    ) -> Option<(Vec<f64>, f64, usize, bool)> {
        let (n, p) = (self.points.len(), self.free.len());
        let mut theta = theta0.to_vec();
        let mut jac = Mat::<f64>::zeros(n, p);
        let mut jac_trial = Mat::<f64>::zeros(n, p);
        let (mut r, mut chi2) = self.evaluate(&theta, Some(&mut jac))?;
        let mut mu = 1e-3;
        let mut iterations = 0;
        let mut converged = p == 0;
        while iterations < max_iterations && p > 0 {
            iterations += 1;
            let a = jac.transpose() * &jac;
            let g = jac.transpose() * Mat::from_fn(n, 1, |i, _| r[i]);
            let dmax = (0..p).map(|i| a[(i, i)]).fold(0.0, f64::max);
            let mut accepted = None;
            while mu < 1e20 {
                let damped = Mat::from_fn(p, p, |i, j| {
                    if i == j {
                        a[(i, i)] + mu * a[(i, i)].max(1e-12 * dmax).max(f64::MIN_POSITIVE)
                    } else {
                        a[(i, j)]
                    }
                });
                let Ok(llt) = damped.llt(faer::Side::Lower) else {
                    mu *= 4.0;
                    continue;
                };
                let delta = llt.solve(&g);
                let trial: Vec<f64> = (0..p).map(|j| theta[j] + delta[(j, 0)]).collect();
                let step = (0..p).map(|j| delta[(j, 0)].abs()).fold(0.0, f64::max);
                // A trial is taken only where the Jacobian is finite too: the next
                // iteration needs it (an exp(k t) near overflow has a finite value and
                // an infinite derivative in k).
                match self.evaluate(&trial, Some(&mut jac_trial)) {
                    Some((rt, c)) if c < chi2 => {
                        accepted = Some((trial, rt, c, step));
                        break;
                    }
                    _ => {
                        if step < 1e-14 {
                            break;
                        }
                        mu *= 4.0;
                    }
                }
            }
            let Some((trial, rt, c, step)) = accepted else {
                converged = true; // no step decreases chi2: at a (numerical) minimum
                break;
            };
            let decrease = chi2 - c;
            theta = trial;
            (r, chi2) = (rt, c);
            std::mem::swap(&mut jac, &mut jac_trial);
            mu = (mu / 3.0).max(1e-15);
            if step < 1e-12 || decrease <= 1e-15 * chi2 || chi2 == 0.0 {
                converged = true;
                break;
            }
        }
        Some((theta, chi2, iterations, converged))
    }

    /// Covariance of the free physical parameters: `(J^T J)^-1 chi2/(n - p)` in theta,
    /// mapped by the delta method (module doc); NaN with a note where `J^T J` is singular.
    fn covariance(
        &self,
        theta: &[f64],
        values: &[f64],
        chi2: f64,
        jac: &Mat<f64>,
        notes: &mut Vec<String>,
    ) -> Mat<f64> {
        let p = self.free.len();
        let dof = (self.points.len() - p) as f64;
        let s2 = chi2 / dof;
        let mut cov = Mat::<f64>::from_fn(p, p, |_, _| f64::NAN);
        if p > 0 {
            let a = jac.transpose() * jac;
            match a.llt(faer::Side::Lower) {
                Ok(llt) => {
                    let inv = llt.inverse();
                    let d: Vec<f64> = self
                        .free
                        .iter()
                        .zip(theta)
                        .map(|(&i, &th)| dp_dtheta(self.kinds[i], values[i], th))
                        .collect();
                    cov = Mat::from_fn(p, p, |i, j| inv[(i, j)] * s2 * d[i] * d[j]);
                }
                Err(_) => notes.push(
                    "J^T J is singular: some parameters are not determined by the data; their \
                     standard errors and correlations are null"
                        .into(),
                ),
            }
        }
        cov
    }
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
        let m = graded::eval_unchecked(&core, pt.history, pt.t).0;
        ss += (pt.y - m).powi(2);
    }
    (1.0 - chi2 / sstot, (ss / points.len() as f64).sqrt())
}

fn to_theta(kind: ParamKind, v: f64) -> f64 {
    match kind {
        ParamKind::Exponent => {
            let a = v.clamp(1e-6, 1.0 - 1e-9);
            libm::log(a / (1.0 - a))
        }
        _ => libm::log(v.max(1e-300)),
    }
}

fn from_theta(kind: ParamKind, th: f64) -> f64 {
    match kind {
        ParamKind::Exponent => 1.0 / (1.0 + libm::exp(-th)),
        _ => libm::exp(th),
    }
}

fn dp_dtheta(kind: ParamKind, v: f64, _th: f64) -> f64 {
    match kind {
        ParamKind::Exponent => v * (1.0 - v),
        _ => v,
    }
}

/// Log-spaced grid of `m` points from `lo` to `hi`.
fn logspace(lo: f64, hi: f64, m: usize) -> Vec<f64> {
    (0..m)
        .map(|i| lo * libm::pow(hi / lo, i as f64 / (m - 1) as f64))
        .collect()
}

/// Deterministic start values: grid over the nonlinear quantities with an exact non-negative
/// least-squares solve for the linear coefficients at each grid point.
fn start_values(
    model: Model,
    points: &[Point<'_>],
    levels: &[f64],
    fixed: &[Option<f64>],
) -> Result<Vec<Vec<f64>>> {
    let np = model.param_names().len();
    let ix = |name: &str| model.param_index(name);
    let fx = |name: &str| ix(name).and_then(|i| fixed[i]);
    let t_hi = points.iter().map(|p| p.t).fold(0.0, f64::max);
    let t_lo = points
        .iter()
        .map(|p| p.t)
        .filter(|&t| t > 0.0)
        .fold(f64::INFINITY, f64::min);
    if t_hi <= 0.0 || !t_lo.is_finite() {
        return Err(Error::argument(
            "times",
            "the data need at least one positive time",
        ));
    }
    let core = Params::new(model, &default_values(model))?.core();
    let third = core.third;
    let vp = core.vp;
    let eta3_name = if model == Model::Eq2 { "eta3" } else { "eta30" };
    let eta4_name = if model == Model::Eq2 { "eta4" } else { "eta40" };
    let taus = logspace(t_lo / 2.0, 2.0 * t_hi, 20);
    // tau2 grid
    let tau2s = match (fx("E2"), fx("eta2")) {
        (Some(e), Some(eta)) => vec![eta / e],
        _ => taus.clone(),
    };
    let alphas: Vec<f64> = match (third, fx("alpha")) {
        (Third::Power, None) => vec![0.15, 0.3, 0.45, 0.6, 0.75, 0.9, 1.0],
        (_, Some(a)) => vec![a],
        _ => vec![1.0],
    };
    // tau3 grid (per alpha: the time at which the third exponent reaches 1)
    let tau3_fixed = |a: f64| -> Option<f64> {
        let (e3, eta) = (fx("E3")?, fx(eta3_name)?);
        Some(match third {
            Third::Stationary => eta / e3,
            Third::Printed => eta * a / e3,
            Third::Power => libm::pow(eta * a / e3, 1.0 / a),
        })
    };
    let ks: Vec<f64> = match (model, fx("k")) {
        (Model::Eq2, _) => vec![0.0],
        (_, Some(k)) => vec![k],
        _ => [0.0, 0.03, 0.1, 0.3, 1.0, 2.0, 3.0, 5.0]
            .iter()
            .map(|x| x / t_hi)
            .collect(),
    };
    let sfs: Vec<f64> = match fx("sigma_f") {
        Some(s) => vec![s],
        None => {
            let pos: Vec<f64> = levels.iter().copied().filter(|&l| l > 0.0).collect();
            let mut v = vec![0.0, 0.5 * pos[0]];
            for w in pos.windows(2) {
                for f in [0.25, 0.5, 0.75] {
                    v.push(w[0] + f * (w[1] - w[0]));
                }
            }
            v
        }
    };
    let n = points.len();
    let col =
        |f: &dyn Fn(&Point<'_>) -> f64| -> Vec<f64> { points.iter().map(|p| p.w * f(p)).collect() };
    let dot = |a: &[f64], b: &[f64]| -> f64 { a.iter().zip(b).map(|(x, y)| x * y).sum() };
    let y: Vec<f64> = points.iter().map(|p| p.w * p.y).collect();
    let c1 = col(&|p| p.history.stress_at(p.t));
    let c2: Vec<Vec<f64>> = tau2s
        .iter()
        .map(|&tau| col(&|p| graded::unit_kelvin_t(p.history, p.t, tau)))
        .collect();
    // third element columns: index (alpha, tau3)
    let mut c3 = Vec::new();
    let mut c3key = Vec::new();
    for (ia, &a) in alphas.iter().enumerate() {
        let list = match tau3_fixed(a) {
            Some(t) => vec![t],
            None => taus.clone(),
        };
        for tau in list {
            c3.push(col(&|p| match third {
                Third::Power => graded::unit_kelvin_pow(p.history, p.t, tau, a),
                _ => graded::unit_kelvin_t(p.history, p.t, tau),
            }));
            c3key.push((ia, a, tau));
        }
    }
    let mut c4 = Vec::new();
    let mut c4key = Vec::new();
    for &k in &ks {
        for &sf in &sfs {
            c4.push(col(&|p| graded::unit_vp(vp, p.history, p.t, k, sf)));
            c4key.push((k, sf));
        }
    }
    // fixed linear coefficients
    let lin_fixed = [
        fx("E1").map(|e| 1.0 / e),
        fx("E2").map(|e| 1.0 / e),
        fx("E3").map(|e| 1.0 / e),
        fx(eta4_name).map(|e| 1.0 / e),
    ];
    // Gram blocks
    let yy = dot(&y, &y);
    let g11 = dot(&c1, &c1);
    let y1 = dot(&y, &c1);
    let y2: Vec<f64> = c2.iter().map(|c| dot(&y, c)).collect();
    let y3: Vec<f64> = c3.iter().map(|c| dot(&y, c)).collect();
    let y4: Vec<f64> = c4.iter().map(|c| dot(&y, c)).collect();
    let g12: Vec<f64> = c2.iter().map(|c| dot(&c1, c)).collect();
    let g13: Vec<f64> = c3.iter().map(|c| dot(&c1, c)).collect();
    let g14: Vec<f64> = c4.iter().map(|c| dot(&c1, c)).collect();
    let g22: Vec<f64> = c2.iter().map(|c| dot(c, c)).collect();
    let g33: Vec<f64> = c3.iter().map(|c| dot(c, c)).collect();
    let g44: Vec<f64> = c4.iter().map(|c| dot(c, c)).collect();
    let g23: Vec<Vec<f64>> = c2
        .iter()
        .map(|a| c3.iter().map(|b| dot(a, b)).collect())
        .collect();
    let g24: Vec<Vec<f64>> = c2
        .iter()
        .map(|a| c4.iter().map(|b| dot(a, b)).collect())
        .collect();
    let g34: Vec<Vec<f64>> = c3
        .iter()
        .map(|a| c4.iter().map(|b| dot(a, b)).collect())
        .collect();
    let _ = n;
    let order = tau2s.len() > 1 && c3.len() > 1;
    // best grid point overall, per k value and per alpha value: LM is started from each
    // (k -> 0 and alpha are where single starts get trapped: in log k the curve is flat once
    // k t << 1), and the lowest final chi2 wins
    type Cand = Option<(f64, [usize; 3], [f64; 4])>;
    let nsf = sfs.len();
    let mut best: Cand = None;
    let mut best_k: Vec<Cand> = vec![None; ks.len()];
    let mut best_a: Vec<Cand> = vec![None; alphas.len()];
    let better = |slot: &Cand, chi2: f64| slot.is_none_or(|(bc, _, _)| chi2 < bc);
    for (i2, &tau2) in tau2s.iter().enumerate() {
        for (i3, &(ia, _, tau3)) in c3key.iter().enumerate() {
            if order && tau2 >= tau3 {
                continue;
            }
            for i4 in 0..c4.len() {
                let g = [
                    [g11, g12[i2], g13[i3], g14[i4]],
                    [g12[i2], g22[i2], g23[i2][i3], g24[i2][i4]],
                    [g13[i3], g23[i2][i3], g33[i3], g34[i3][i4]],
                    [g14[i4], g24[i2][i4], g34[i3][i4], g44[i4]],
                ];
                let b = [y1, y2[i2], y3[i3], y4[i4]];
                if let Some((chi2, c)) = nnls4(&g, &b, yy, &lin_fixed) {
                    let cand = Some((chi2, [i2, i3, i4], c));
                    if better(&best, chi2) {
                        best = cand;
                    }
                    if better(&best_k[i4 / nsf], chi2) {
                        best_k[i4 / nsf] = cand;
                    }
                    if better(&best_a[ia], chi2) {
                        best_a[ia] = cand;
                    }
                }
            }
        }
    }
    // zero coefficients (active constraints) are replaced by small positive ones
    let start_from = |i2: usize, i3: usize, i4: usize, c: [f64; 4]| -> Vec<f64> {
        let csum = c[0] + c[1] + c[2];
        let floor_c = if csum > 0.0 { 1e-3 * csum } else { 1.0 };
        // A coefficient at (or rounding to) zero is an active constraint: below 1e-9 of
        // its floor its reciprocal (a modulus or viscosity) could overflow to inf, which
        // no start may hold.
        let cc = |x: f64| if x > 1e-9 * floor_c { x } else { floor_c };
        let d_floor = 1e-3 * floor_c / t_hi;
        let d = if c[3] > 1e-9 * d_floor { c[3] } else { d_floor };
        let tau2 = tau2s[i2];
        let (_, alpha, tau3) = c3key[i3];
        let (k, sf) = c4key[i4];
        let (e1, e2, e3) = (1.0 / cc(c[0]), 1.0 / cc(c[1]), 1.0 / cc(c[2]));
        let eta3 = match third {
            Third::Stationary => tau3 * e3,
            Third::Printed => tau3 * e3 / alpha,
            Third::Power => e3 * libm::pow(tau3, alpha) / alpha,
        };
        let k = if k > 0.0 { k } else { 1e-3 / t_hi };
        let sf = if sf > 0.0 {
            sf
        } else {
            1e-3 * levels
                .iter()
                .copied()
                .fold(0.0, f64::max)
                .max(f64::MIN_POSITIVE)
        };
        let mut v = vec![0.0; np];
        let set = |v: &mut Vec<f64>, name: &str, x: f64| {
            if let Some(i) = ix(name) {
                v[i] = fx(name).unwrap_or(x);
            }
        };
        set(&mut v, "E1", e1);
        set(&mut v, "E2", e2);
        set(&mut v, "eta2", tau2 * e2);
        set(&mut v, "E3", e3);
        set(&mut v, eta3_name, eta3);
        set(&mut v, "alpha", alpha);
        set(&mut v, eta4_name, 1.0 / d);
        set(&mut v, "k", k);
        set(&mut v, "sigma_f", sf);
        v
    };
    if best.is_none() {
        return Err(Error::argument(
            "data",
            "no start values found (the data are degenerate)",
        ));
    }
    let mut starts: Vec<Vec<f64>> = Vec::new();
    for (_, [i2, i3, i4], c) in std::iter::once(best).chain(best_k).chain(best_a).flatten() {
        let v = start_from(i2, i3, i4, c);
        if !starts.contains(&v) {
            starts.push(v);
        }
    }
    Ok(starts)
}
// zero coefficients (active constraints) are replaced by small positive ones

fn default_values(model: Model) -> Vec<f64> {
    match model {
        Model::Eq2 => vec![1.0; 7],
        _ => vec![1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0],
    }
}

/// Exact non-negative least squares for 4 coefficients via their active sets: minimise
/// `|y - sum c_j col_j|^2` given the Gram matrix `g`, `b_j = <y, col_j>` and `yy = <y, y>`,
/// with `fixed[j]` coefficients held. Returns `(chi2, c)`.
fn nnls4(
    g: &[[f64; 4]; 4],
    b: &[f64; 4],
    yy: f64,
    fixed: &[Option<f64>; 4],
) -> Option<(f64, [f64; 4])> {
    // move the fixed columns to the right-hand side
    let mut bb = *b;
    let mut yy2 = yy;
    for j in 0..4 {
        if let Some(cj) = fixed[j] {
            yy2 += -2.0 * cj * b[j];
            for l in 0..4 {
                if let Some(cl) = fixed[l] {
                    yy2 += cj * cl * g[j][l];
                }
            }
            for (i, bi) in bb.iter_mut().enumerate() {
                *bi -= cj * g[i][j];
            }
        }
    }
    let free: Vec<usize> = (0..4).filter(|&j| fixed[j].is_none()).collect();
    let mut best: Option<(f64, [f64; 4])> = None;
    for mask in 0u32..(1 << free.len()) {
        let s: Vec<usize> = free
            .iter()
            .enumerate()
            .filter(|(q, _)| mask & (1 << q) != 0)
            .map(|(_, &j)| j)
            .collect();
        let m = s.len();
        let mut a = [[0.0; 5]; 4];
        for (r, &i) in s.iter().enumerate() {
            for (q, &j) in s.iter().enumerate() {
                a[r][q] = g[i][j];
            }
            a[r][m] = bb[i];
        }
        // a singular subset (e.g. an all-zero viscoplastic column below sigma_f) is skipped
        let Some(x) = solve_small(&mut a, m) else {
            continue;
        };
        if x.iter().take(m).any(|&v| v < 0.0) {
            continue;
        }
        let mut c = [0.0; 4];
        for j in 0..4 {
            if let Some(cj) = fixed[j] {
                c[j] = cj;
            }
        }
        let mut chi2 = yy2;
        for (r, &i) in s.iter().enumerate() {
            c[i] = x[r];
            chi2 -= x[r] * bb[i];
        }
        if best.is_none_or(|(bc, _)| chi2 < bc) {
            best = Some((chi2, c));
        }
    }
    best
}

/// Gaussian elimination with partial pivoting on an `m x (m+1)` augmented system; `None` if
/// (numerically) singular.
fn solve_small(a: &mut [[f64; 5]; 4], m: usize) -> Option<[f64; 4]> {
    let scale = (0..m).map(|i| a[i][i].abs()).fold(0.0, f64::max);
    for c in 0..m {
        let piv = (c..m).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
        if a[piv][c].abs() <= 1e-13 * scale || !a[piv][c].is_finite() {
            return None;
        }
        a.swap(c, piv);
        for r in c + 1..m {
            let f = a[r][c] / a[c][c];
            for q in c..=m {
                a[r][q] -= f * a[c][q];
            }
        }
    }
    let mut x = [0.0; 4];
    for r in (0..m).rev() {
        let mut s = a[r][m];
        for q in r + 1..m {
            s -= a[r][q] * x[q];
        }
        x[r] = s / a[r][r];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::creep_law::nishihara::EQ7_NAMES;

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
                let (_, g) = graded::strain_gradient(&params.core(), &hist, t);
                for (i, &slot) in model.core_slots().iter().enumerate() {
                    let h = 1e-5 * vals[i];
                    let (mut up, mut dn) = (vals.clone(), vals.clone());
                    up[i] += h;
                    dn[i] -= h;
                    if model.param_kind(i) == ParamKind::Exponent {
                        up[i] = up[i].min(1.0);
                    }
                    let f = |v: &[f64]| {
                        graded::eval_unchecked(&Params::new(model, v).unwrap().core(), &hist, t).0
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
