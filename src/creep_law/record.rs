//! Eq (2) and eq (7) fitted to one simulated (or measured) creep record: the entry point
//! [`fit_creep_record`] that the creep job calls, returning a serialisable
//! [`CreepFitReport`] (summary.json, the log and creep.svg read it).
//!
//! # What is fitted, and why
//!
//! * **Clock and strain.** `t = 0` is the end of loading and the strain is the *total* axial
//!   strain (from the unloaded specimen), so the record's first point is the strain the
//!   instantaneous load produced: eq (2) and eq (7) both give `sigma/E1` at `t = 0`, which
//!   identifies E1. (Subtracting the load strain, as the creep job once did, leaves E1
//!   undetermined.)
//! * **Weights.** [`Weights::Interval`]: each point weighs by the time it stands for
//!   (trapezoid rule), so the fit minimises the time integral of the squared residual and
//!   neither the densely sampled first PSC steps nor the many short steps before failure
//!   dominate (relative weights `1/|y|` gave the first point 1e3-1e4 times the weight of the
//!   others when the load strain was subtracted). The load point at `t = 0` gets the mean
//!   weight, as one ordinary point.
//! * **sigma_f.** With one stress level only `(sigma - sigma_f)/eta4` (eq 2) or
//!   `(sigma - sigma_f)/eta40` (eq 7) is identifiable. The rule: sigma_f is held at 0 (every
//!   stress above it, so the viscoplastic element acts) and the report gives that identifiable
//!   rate as `viscoplastic_rate` (1/time), which does not depend on the rule; the reported
//!   eta4/eta40 does (it is `sigma/rate` under this rule). With two or more stress levels (a
//!   graded record, [`crate::creep_law::graded`]) sigma_f is fitted.
//! * **Accelerating stage.** Its start comes from the caller's stage detection
//!   ([`StageBounds`]). Each law is fitted a second time to the points from that start on
//!   (interval weights within the window): E1 (for a constant stress an offset, absorbing the
//!   strain reached when the stage starts) and the viscoplastic parameters (eta4; eta40 and
//!   k) free, the Kelvin elements held at their whole-curve values (they have relaxed by
//!   then). Both laws see the same points and weights, so their AIC compare: that is the
//!   paper's question, whether eq (7) describes accelerating creep that eq (2) cannot. The
//!   whole-curve fit's own RMSE and R² over the window are also reported.
//! * **Failures** are reported, never raised: a law that cannot be fitted gets a sentence
//!   saying why (e.g. "eq (7) not fitted to the accelerating stage: the stage detection found
//!   no accelerating stage before failure").

use crate::creep_law::fit::{Curve, FitOptions, FitReport, Weights, fit};
use crate::creep_law::graded;
use crate::creep_law::history::StressHistory;
use crate::creep_law::models::Model;

/// Creep-stage boundaries on the record's clock (`t = 0` at the end of loading), from the
/// creep job's stage detection.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StageBounds {
    /// End of decelerating (primary) creep.
    pub primary_end: Option<f64>,
    /// Start of accelerating (tertiary) creep.
    pub tertiary_start: Option<f64>,
}

/// A value with its standard error (null in JSON where undetermined).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Estimate {
    /// The value.
    #[serde(deserialize_with = "crate::nullable::f64_or_nan")]
    pub value: f64,
    /// Its standard error.
    #[serde(deserialize_with = "crate::nullable::f64_or_nan")]
    pub stderr: f64,
}

/// RMSE and R² of a fitted law over a window of the record.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WindowStats {
    /// Points in the window.
    pub n: usize,
    /// Root-mean-square residual, strain.
    #[serde(deserialize_with = "crate::nullable::f64_or_nan")]
    pub rmse: f64,
    /// `1 - sum w^2 (y - m)^2 / sum w^2 (y - ybar_w)^2` with the window's interval weights.
    #[serde(deserialize_with = "crate::nullable::f64_or_nan")]
    pub r2: f64,
}

/// One law fitted to a record.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct LawFit {
    /// The law.
    pub model: Model,
    /// Its name in the paper ("eq (2)" or "eq (7)").
    pub label: String,
    /// The fit over the whole creep curve, if it succeeded.
    pub whole: Option<FitReport>,
    /// Why there is no whole-curve fit, in words.
    pub whole_failure: Option<String>,
    /// `(sigma - sigma_f)/eta4` at the last stage's stress (eq (2)) or `(sigma - sigma_f)/eta40`
    /// (eq (7)) from the whole-curve fit, 1/time: the identifiable viscoplastic rate.
    pub viscoplastic_rate: Option<Estimate>,
    /// The whole-curve fit's RMSE and R² over the accelerating stage.
    pub whole_on_accelerating: Option<WindowStats>,
    /// The fit to the accelerating stage alone (see the module doc), if it succeeded.
    pub accelerating: Option<FitReport>,
    /// Why there is no accelerating-stage fit, in words.
    pub accelerating_failure: Option<String>,
    /// Warnings on fits that succeeded (iteration limit, undetermined standard errors).
    pub warnings: Vec<String>,
}

/// Eq (2) and eq (7) fitted to one creep record (see the module doc).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct CreepFitReport {
    /// The clock and strain fitted.
    pub data: String,
    /// The weighting.
    pub weights: String,
    /// How sigma_f was treated.
    pub sigma_f_rule: String,
    /// Points of the whole creep curve.
    pub n_points: usize,
    /// Start of the accelerating stage used (record clock), if any.
    pub accelerating_start: Option<f64>,
    /// Points from that start on.
    pub n_accelerating: usize,
    /// Eq (2), then eq (7).
    pub laws: Vec<LawFit>,
    /// Which law describes the accelerating stage better, by AIC, in words (none if either
    /// accelerating-stage fit failed).
    pub accelerating_verdict: Option<String>,
}

impl CreepFitReport {
    /// The fit of `model`, if it was attempted.
    pub fn law(&self, model: Model) -> Option<&LawFit> {
        self.laws.iter().find(|l| l.model == model)
    }

    /// Every failure sentence, for the log and the plot.
    pub fn failures(&self) -> Vec<String> {
        self.laws
            .iter()
            .flat_map(|l| [&l.whole_failure, &l.accelerating_failure])
            .flatten()
            .cloned()
            .collect()
    }
}

impl LawFit {
    /// The whole-curve fit evaluated at `times` under `loading` (none if it failed).
    pub fn whole_curve(&self, loading: &StressHistory, times: &[f64]) -> Option<Vec<f64>> {
        evaluate(self.whole.as_ref()?, loading, times)
    }

    /// The accelerating-stage fit evaluated at `times` (none if it failed).
    pub fn accelerating_curve(&self, loading: &StressHistory, times: &[f64]) -> Option<Vec<f64>> {
        evaluate(self.accelerating.as_ref()?, loading, times)
    }
}

fn evaluate(rep: &FitReport, loading: &StressHistory, times: &[f64]) -> Option<Vec<f64>> {
    let p = rep.to_params().ok()?;
    let r = graded::responses(&p, loading, times).ok()?;
    Some(r.into_iter().map(|r| r.strain).collect())
}

fn label(model: Model) -> &'static str {
    match model {
        Model::Eq2 => "eq (2)",
        _ => "eq (7)",
    }
}

/// Fit eq (2) and eq (7) to a creep record: `times` from the end of loading (`t = 0`, the
/// first point), strictly increasing; `strains` the total axial strain at each; `loading`
/// the stress history on the same clock (one stage for a constant-stress test); `stages` the
/// detected stage boundaries. Never fails: every problem is a sentence in the report.
pub fn fit_creep_record(
    times: &[f64],
    strains: &[f64],
    loading: &StressHistory,
    stages: &StageBounds,
) -> CreepFitReport {
    let record = Record::new(times, strains, loading, stages);
    let laws: Vec<LawFit> = [Model::Eq2, Model::Eq7]
        .into_iter()
        .map(|model| record.fit_law(model))
        .collect();
    let verdict = accelerating_verdict(&laws);
    CreepFitReport {
        data: "t = 0 at the end of loading; the total axial strain, so sigma/E1 is the strain \
               at the end of loading"
            .into(),
        weights: "interval: each point weighs by the time it stands for (trapezoid rule); the \
                  load point at t = 0 by the mean"
            .into(),
        sigma_f_rule: record.sigma_f_rule,
        n_points: times.len(),
        accelerating_start: record.acc_start,
        n_accelerating: record.window.len(),
        laws,
        accelerating_verdict: verdict,
    }
}

/// One creep record prepared for the fits: the sigma_f rule, the accelerating-stage window
/// and the two curves (whole record, window).
struct Record<'a> {
    times: &'a [f64],
    loading: &'a StressHistory,
    /// Whether sigma_f is fitted (two or more positive stress levels).
    sigma_f_free: bool,
    /// How sigma_f is treated, in words.
    sigma_f_rule: String,
    /// `sigma_f = 0` where it is held, else nothing.
    fixed_sf: Vec<(String, f64)>,
    /// Start of the accelerating stage, if detected.
    acc_start: Option<f64>,
    /// Indices of the points from that start on.
    window: Vec<usize>,
    whole_curve: crate::error::Result<Curve>,
    window_curve: crate::error::Result<Curve>,
}

impl<'a> Record<'a> {
    fn new(
        times: &'a [f64],
        strains: &[f64],
        loading: &'a StressHistory,
        stages: &StageBounds,
    ) -> Record<'a> {
        let positive_levels = loading.levels().iter().filter(|&&l| l > 0.0).count();
        let sigma_f_free = positive_levels >= 2;
        let sigma_f_rule = if sigma_f_free {
            format!("fitted: the record has {positive_levels} stress levels")
        } else {
            "held at 0: one stress level identifies only (sigma - sigma_f)/eta4 (eq 2) and \
             (sigma - sigma_f)/eta40 (eq 7), reported as viscoplastic_rate; eta4 and eta40 are \
             conditional on the rule"
                .to_string()
        };
        let fixed_sf: Vec<(String, f64)> = if sigma_f_free {
            Vec::new()
        } else {
            vec![("sigma_f".into(), 0.0)]
        };
        let acc_start = stages.tertiary_start;
        let window: Vec<usize> = match acc_start {
            Some(t0) => (0..times.len()).filter(|&i| times[i] >= t0).collect(),
            None => Vec::new(),
        };
        let whole_curve = Curve::new(loading.clone(), times.to_vec(), strains.to_vec());
        let window_curve = Curve::new(
            loading.clone(),
            window.iter().map(|&i| times[i]).collect(),
            window.iter().map(|&i| strains[i]).collect(),
        );
        Record {
            times,
            loading,
            sigma_f_free,
            sigma_f_rule,
            fixed_sf,
            acc_start,
            window,
            whole_curve,
            window_curve,
        }
    }

    /// Both fits of one law (whole curve, then accelerating stage), failures as sentences.
    fn fit_law(&self, model: Model) -> LawFit {
        let name = label(model);
        let mut law = LawFit {
            model,
            label: name.into(),
            whole: None,
            whole_failure: None,
            viscoplastic_rate: None,
            whole_on_accelerating: None,
            accelerating: None,
            accelerating_failure: None,
            warnings: Vec::new(),
        };
        match self.fit_whole(model, name) {
            Ok(rep) => {
                warn(&mut law.warnings, name, "whole-curve", &rep);
                law.viscoplastic_rate = viscoplastic_rate(&rep, self.loading);
                if let Ok(w) = &self.window_curve
                    && !self.window.is_empty()
                {
                    law.whole_on_accelerating = window_stats(&rep, w);
                }
                law.whole = Some(rep);
            }
            Err(m) => law.whole_failure = Some(m),
        }
        match self.fit_accelerating(model, name, law.whole.as_ref()) {
            Ok(rep) => {
                warn(&mut law.warnings, name, "accelerating-stage", &rep);
                law.accelerating = Some(rep);
            }
            Err(m) => law.accelerating_failure = Some(m),
        }
        law
    }

    /// The whole-curve fit of `model` (`name` its label), or why there is none.
    fn fit_whole(&self, model: Model, name: &str) -> Result<FitReport, String> {
        let times = self.times;
        let n_free = model.param_names().len() - usize::from(!self.sigma_f_free);
        match &self.whole_curve {
            Err(e) => Err(format!(
                "{name} not fitted: the creep record is unusable ({e})"
            )),
            Ok(_) if times.len() <= n_free => Err(format!(
                "{name} not fitted: the creep curve has {} points, and its {n_free} free \
                 parameters need at least {}",
                times.len(),
                n_free + 1
            )),
            Ok(_) if times.last().is_none_or(|&t| t <= 0.0) => Err(format!(
                "{name} not fitted: the creep curve has no duration (it ends at the end of \
                 loading)"
            )),
            Ok(c) => fit(
                model,
                std::slice::from_ref(c),
                &FitOptions {
                    fixed: self.fixed_sf.clone(),
                    weights: Weights::Interval,
                    ..FitOptions::default()
                },
            )
            .map_err(|e| format!("{name} not fitted: {}", plain(&e))),
        }
    }

    /// The accelerating-stage fit of `model` (module doc: E1 and the viscoplastic parameters
    /// free, the rest held at the whole-curve fit `whole`), or why there is none.
    fn fit_accelerating(
        &self,
        model: Model,
        name: &str,
        whole: Option<&FitReport>,
    ) -> Result<FitReport, String> {
        let n_acc_free = if model == Model::Eq2 { 2 } else { 3 };
        if self.acc_start.is_none() {
            Err(format!(
                "{name} not fitted to the accelerating stage: the stage detection found no \
                 accelerating stage before failure"
            ))
        } else if self.window.len() < n_acc_free + 3 {
            Err(format!(
                "{name} not fitted to the accelerating stage: only {} points lie in it, and \
                 {n_acc_free} free parameters need at least {}",
                self.window.len(),
                n_acc_free + 3
            ))
        } else if let Some(whole) = whole {
            let free: &[&str] = match model {
                Model::Eq2 => &["E1", "eta4"],
                _ => &["E1", "eta40", "k"],
            };
            let fixed: Vec<(String, f64)> = whole
                .params
                .0
                .iter()
                .filter(|(n, _)| !free.contains(&n.as_str()))
                .map(|(n, v)| (n.clone(), *v))
                .collect();
            match &self.window_curve {
                Ok(c) => fit(
                    model,
                    std::slice::from_ref(c),
                    &FitOptions {
                        fixed,
                        weights: Weights::Interval,
                        ..FitOptions::default()
                    },
                )
                .map_err(|e| format!("{name} not fitted to the accelerating stage: {}", plain(&e))),
                Err(e) => Err(format!(
                    "{name} not fitted to the accelerating stage: its points are unusable ({e})"
                )),
            }
        } else {
            Err(format!(
                "{name} not fitted to the accelerating stage: the whole-curve fit, whose \
                 Kelvin elements it keeps, failed"
            ))
        }
    }
}

/// Which law describes the accelerating stage better, by AIC (none unless both
/// accelerating-stage fits succeeded); `laws` is eq (2), then eq (7).
fn accelerating_verdict(laws: &[LawFit]) -> Option<String> {
    match (&laws[0].accelerating, &laws[1].accelerating) {
        (Some(a2), Some(a7)) => {
            let d = a7.aic - a2.aic;
            let better = if d < -2.0 {
                "eq (7) describes the accelerating stage better"
            } else if d > 2.0 {
                "eq (2) describes the accelerating stage better"
            } else {
                "eq (2) and eq (7) describe the accelerating stage equally well (AIC within 2)"
            };
            Some(format!(
                "{better}: AIC {:.1} (eq 7) vs {:.1} (eq 2), RMSE {:.3e} vs {:.3e} over {} points",
                a7.aic, a2.aic, a7.rmse, a2.rmse, a7.n
            ))
        }
        _ => None,
    }
}

/// An error as a sentence for a user: the message without the `invalid argument` frame.
fn plain(e: &crate::error::Error) -> String {
    let s = e.to_string();
    match s.split_once(": ") {
        Some((head, rest)) if head.starts_with("invalid argument") => rest.to_string(),
        _ => s,
    }
}

fn warn(out: &mut Vec<String>, name: &str, which: &str, rep: &FitReport) {
    if !rep.converged {
        out.push(format!(
            "{name} {which} fit: the optimiser stopped at its iteration limit ({} iterations) \
             before converging; the parameters are its last point",
            rep.iterations
        ));
    }
    if rep.stderr.0.iter().any(|(_, s)| !s.is_finite()) {
        out.push(format!(
            "{name} {which} fit: some standard errors are undetermined (the data do not \
             separate every parameter)"
        ));
    }
}

/// `(sigma - sigma_f)/eta` at the last stage's stress, with the standard error of eta
/// propagated (sigma_f's too when fitted, neglecting their correlation).
fn viscoplastic_rate(rep: &FitReport, loading: &StressHistory) -> Option<Estimate> {
    let name = if rep.model == Model::Eq2 {
        "eta4"
    } else {
        "eta40"
    };
    let eta = *rep.params.get(name)?;
    let se_eta = *rep.stderr.get(name)?;
    let sf = *rep.params.get("sigma_f")?;
    let se_sf = *rep.stderr.get("sigma_f")?;
    let s = loading.stages().last()?.stress;
    let over = (s - sf).max(0.0);
    let value = over / eta;
    let rel = if over > 0.0 {
        ((se_eta / eta).powi(2) + (se_sf / over).powi(2)).sqrt()
    } else {
        f64::NAN
    };
    Some(Estimate {
        value,
        stderr: value * rel,
    })
}

/// The whole-curve fit's RMSE and R² over `window` (interval weights of the window).
fn window_stats(rep: &FitReport, window: &Curve) -> Option<WindowStats> {
    let m = evaluate(rep, &window.history, &window.times)?;
    let w2 = crate::creep_law::fit::interval_weights_squared(&window.times);
    let sw: f64 = w2.iter().sum();
    let ybar = window
        .strains
        .iter()
        .zip(&w2)
        .map(|(y, w)| w * y)
        .sum::<f64>()
        / sw;
    let (mut ss_res, mut ss_tot, mut ss) = (0.0, 0.0, 0.0);
    for ((y, mi), w) in window.strains.iter().zip(&m).zip(&w2) {
        ss_res += w * (y - mi).powi(2);
        ss_tot += w * (y - ybar).powi(2);
        ss += (y - mi).powi(2);
    }
    Some(WindowStats {
        n: m.len(),
        rmse: (ss / m.len() as f64).sqrt(),
        r2: 1.0 - ss_res / ss_tot,
    })
}
