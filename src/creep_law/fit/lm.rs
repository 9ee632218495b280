//! Levenberg-Marquardt in the fitted variables (module doc of [`crate::creep_law::fit`]):
//! the least-squares [`Problem`] (weighted residuals and the analytic Jacobian through the
//! transforms `ln p` and `logit(alpha)`), its minimisation from several starts, and the
//! covariance by the delta method.

use super::Point;
use crate::creep_law::kernel;
use crate::creep_law::models::{Model, ParamKind, Params};
use crate::error::{Error, Result};
use faer::Mat;
use faer::linalg::solvers::{DenseSolveCore, Solve};

/// The least-squares problem in the fitted variables `theta` (transformed free parameters).
pub(super) struct Problem<'a> {
    /// The model.
    pub(super) model: Model,
    /// The data.
    pub(super) points: &'a [Point<'a>],
    /// Kind of every parameter (its transform).
    kinds: Vec<ParamKind>,
    /// Indices of the free parameters.
    pub(super) free: Vec<usize>,
    /// Values of every parameter; the held ones are used as they are.
    base: Vec<f64>,
}

impl<'a> Problem<'a> {
    /// Parameters held where `held` says, free elsewhere; `start` fills the base values.
    pub(super) fn new(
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

    /// The fitted variables of parameter values `values`.
    pub(super) fn theta_of(&self, values: &[f64]) -> Vec<f64> {
        self.free
            .iter()
            .map(|&i| to_theta(self.kinds[i], values[i]))
            .collect()
    }

    /// Every parameter's value at `theta`.
    pub(super) fn full(&self, theta: &[f64]) -> Vec<f64> {
        let mut v = self.base.clone();
        for (j, &i) in self.free.iter().enumerate() {
            v[i] = from_theta(self.kinds[i], theta[j]);
        }
        v
    }

    /// `dp/dtheta` of each free parameter at `values` (`theta` their fitted variables).
    fn dp_dtheta_free(&self, values: &[f64], theta: &[f64]) -> Vec<f64> {
        self.free
            .iter()
            .zip(theta)
            .map(|(&i, &th)| dp_dtheta(self.kinds[i], values[i], th))
            .collect()
    }

    /// Weighted residuals and chi2 at `theta`, and optionally the weighted Jacobian of the
    /// model in theta; `None` where the model or a derivative is not finite.
    pub(super) fn evaluate(
        &self,
        theta: &[f64],
        jac: Option<&mut Mat<f64>>,
    ) -> Option<(Vec<f64>, f64)> {
        let v = self.full(theta);
        let params = Params::new(self.model, &v).ok()?;
        let core = params.core();
        let slots = self.model.core_slots();
        let dpdt = self.dp_dtheta_free(&v, theta);
        let mut r = Vec::with_capacity(self.points.len());
        let mut chi2 = 0.0;
        let mut jac = jac;
        for (row, pt) in self.points.iter().enumerate() {
            let (m, g) = kernel::strain_gradient(&core, pt.history, pt.t);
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
    pub(super) fn minimise(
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
    pub(super) fn covariance(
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
                    let d = self.dp_dtheta_free(values, theta);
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

/// The fitted variable of a parameter value: `logit(alpha)`, else `ln p`.
fn to_theta(kind: ParamKind, v: f64) -> f64 {
    match kind {
        ParamKind::Exponent => {
            let a = v.clamp(1e-6, 1.0 - 1e-9);
            libm::log(a / (1.0 - a))
        }
        _ => libm::log(v.max(1e-300)),
    }
}

/// Inverse of [`to_theta`].
fn from_theta(kind: ParamKind, th: f64) -> f64 {
    match kind {
        ParamKind::Exponent => 1.0 / (1.0 + libm::exp(-th)),
        _ => libm::exp(th),
    }
}

/// `dp/dtheta`, the delta method's factor.
fn dp_dtheta(kind: ParamKind, v: f64, _th: f64) -> f64 {
    match kind {
        ParamKind::Exponent => v * (1.0 - v),
        _ => v,
    }
}
