//! A laboratory creep curve against simulated ones (issue 31, point 2's option): the
//! shape of strain against `t/t_f`, reported and not fitted.
//!
//! # The file
//! CSV with a header; one row per reading of one constant-load creep test, up to its
//! failure. Columns (others are ignored): `time_s` (from the creep stage's start, the
//! end of the instantaneous load: the first row at 0, then increasing) and
//! `axial_strain` (the total axial strain, the instantaneous strain included; > 0). An
//! optional `stress_fraction` column, one value for the whole file, says at which
//! stress the test ran. The last row is taken as the failure: `t_f` is its time.
//!
//! # The shape
//! Strain over the instantaneous strain, `ε(τ)/ε₀`, against `τ = t/t_f`, with `ε₀` the
//! strain at the creep stage's start (`t = 0`). The lab and the model need not have the
//! same moduli or lives for their shapes to be compared: the ratio says how much the
//! specimen creeps relative to its elastic strain, and where in its life. Both curves
//! are sampled at [`TAU`] by linear interpolation between readings (τ = 1, the failure's
//! own jump, is left out), and each simulated run gets the root mean square of its
//! difference from the lab over those samples. A simulated run is a creep run's folder
//! (`history.csv` with its `creep` rows, `summary.json` with `failure_time_s`): the
//! calibration's verification trials, or any `creep` or study case.

use crate::error::{Error, Result};
pub use crate::results::calibration::{CurveComparison, SimulatedCurve};
use std::path::Path;

/// The τ = t/t_f at which the curves are compared.
pub const TAU: [f64; 11] = [0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95];

/// A creep curve: time from the creep stage's start, s, and the axial strain.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// The stress over the UCS, if the file says.
    pub stress_fraction: Option<f64>,
    /// (t, ε) with t from 0 increasing.
    pub points: Vec<(f64, f64)>,
}

impl Curve {
    /// Time to failure: the last reading's time, s.
    pub fn failure_time_s(&self) -> f64 {
        self.points.last().map_or(f64::NAN, |p| p.0)
    }

    /// `ε(τ t_f)/ε₀` at every τ of [`TAU`] (linear interpolation).
    pub fn shape(&self) -> Vec<f64> {
        let tf = self.failure_time_s();
        let e0 = self.points[0].1;
        TAU.iter()
            .map(|&tau| interpolate(&self.points, tau * tf) / e0)
            .collect()
    }
}

/// `y(x)` by linear interpolation in `pts` (x increasing; clamped at the ends).
fn interpolate(pts: &[(f64, f64)], x: f64) -> f64 {
    let k = pts.partition_point(|p| p.0 <= x);
    if k == 0 {
        return pts[0].1;
    }
    if k == pts.len() {
        return pts[pts.len() - 1].1;
    }
    let ((x0, y0), (x1, y1)) = (pts[k - 1], pts[k]);
    y0 + (y1 - y0) * (x - x0) / (x1 - x0)
}

/// Read a lab creep curve (module doc); errors name the file, the row and the column.
pub fn load(path: &Path) -> Result<Curve> {
    let file = path.display().to_string();
    let bad = |field: String, message: String| Error::Scenario {
        file: file.clone(),
        field,
        message,
    };
    let (mut rd, header) = super::lab::open_table(path)?;
    let col = |name: &str| header.iter().position(|h| h == name);
    let (Some(t_col), Some(e_col)) = (col("time_s"), col("axial_strain")) else {
        return Err(bad(
            "header".into(),
            "needs the columns time_s and axial_strain (stress_fraction optional)".into(),
        ));
    };
    let f_col = col("stress_fraction");
    let mut points: Vec<(f64, f64)> = Vec::new();
    let mut fraction: Option<f64> = None;
    for (k, rec) in rd.records().enumerate() {
        let row = k + 2;
        let rec = rec.map_err(|e| bad(format!("row {row}"), e.to_string()))?;
        let num = |c: usize, name: &str| -> Result<f64> {
            let s = rec.get(c).unwrap_or("");
            s.parse::<f64>().map_err(|_| {
                bad(
                    format!("row {row}, {name}"),
                    format!("`{s}` is not a number"),
                )
            })
        };
        let t = num(t_col, "time_s")?;
        let e = num(e_col, "axial_strain")?;
        let prev = points.last().map(|p| p.0);
        let t_ok = match prev {
            None => t == 0.0,
            Some(p) => t.is_finite() && t > p,
        };
        if !t_ok {
            return Err(bad(
                format!("row {row}, time_s"),
                format!(
                    "{t} is out of range; accepted: {}",
                    match prev {
                        None => "0 in the first row (the creep stage's start)".to_string(),
                        Some(p) => format!("finite and above the previous row's {p}"),
                    }
                ),
            ));
        }
        if !(e.is_finite() && e > 0.0) {
            return Err(bad(
                format!("row {row}, axial_strain"),
                format!("{e} is out of range; accepted: > 0, finite (compression positive)"),
            ));
        }
        if let Some(c) = f_col {
            let f = num(c, "stress_fraction")?;
            if !(f > 0.0 && f < 1.0) || fraction.is_some_and(|g| g != f) {
                return Err(bad(
                    format!("row {row}, stress_fraction"),
                    format!(
                        "{f} is out of range; accepted: one value in (0, 1) for the whole file"
                    ),
                ));
            }
            fraction = Some(f);
        }
        points.push((t, e));
    }
    if points.len() < 3 {
        return Err(bad(
            "".into(),
            format!(
                "holds {} reading(s); accepted: 3 or more, from the creep start to failure",
                points.len()
            ),
        ));
    }
    Ok(Curve {
        stress_fraction: fraction,
        points,
    })
}

/// The creep curve of a creep run's folder: its `creep` rows of history.csv (time from
/// the first of them) up to its failure time in summary.json. None (with the reason)
/// when the run did not fail or its files lack what is needed.
pub fn simulated(dir: &Path) -> std::result::Result<Curve, String> {
    let summary = dir.join("summary.json");
    let text =
        std::fs::read_to_string(&summary).map_err(|e| format!("{}: {e}", summary.display()))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", summary.display()))?;
    let tf = v["failure_time_s"]
        .as_f64()
        .ok_or_else(|| format!("{}: the run did not fail", summary.display()))?;
    let hist = dir.join("history.csv");
    let mut rd = csv::Reader::from_path(&hist).map_err(|e| format!("{}: {e}", hist.display()))?;
    let header = rd
        .headers()
        .map_err(|e| format!("{}: {e}", hist.display()))?
        .clone();
    let col = |n: &str| {
        header
            .iter()
            .position(|h| h == n)
            .ok_or_else(|| format!("{}: no column {n}", hist.display()))
    };
    let (ct, cp, ce) = (col("psc_time_s")?, col("phase")?, col("axial_strain")?);
    let mut points: Vec<(f64, f64)> = Vec::new();
    let mut t0 = None;
    for rec in rd.records() {
        let rec = rec.map_err(|e| format!("{}: {e}", hist.display()))?;
        if rec.get(cp) != Some("creep") {
            continue;
        }
        let num = |c: usize| rec.get(c).and_then(|s| s.parse::<f64>().ok());
        let (Some(t), Some(e)) = (num(ct), num(ce)) else {
            return Err(format!("{}: a creep row without numbers", hist.display()));
        };
        if t > tf {
            break;
        }
        let start = *t0.get_or_insert(t);
        let t = t - start;
        // Rows at one PSC time (the equilibria of a step): the last one stands.
        match points.last_mut() {
            Some(p) if p.0 == t => p.1 = e,
            _ => points.push((t, e)),
        }
    }
    if points.len() < 3 || points[0].1.is_nan() || points[0].1 <= 0.0 {
        return Err(format!(
            "{}: fewer than 3 creep rows with a positive strain",
            hist.display()
        ));
    }
    Ok(Curve {
        stress_fraction: None,
        points,
    })
}

/// The lab curve against the runs in `runs` (name, folder): each run's shape and the
/// RMS of its difference from the lab's; runs without a usable curve are listed with
/// the reason in the note.
pub fn compare(lab: &Curve, runs: &[(String, &Path)]) -> CurveComparison {
    let lab_shape = lab.shape();
    let mut simulated_runs = Vec::new();
    let mut skipped = Vec::new();
    for (name, dir) in runs {
        match simulated(dir) {
            Ok(c) => {
                let shape = c.shape();
                let rms = (shape
                    .iter()
                    .zip(&lab_shape)
                    .map(|(s, l)| (s - l).powi(2))
                    .sum::<f64>()
                    / TAU.len() as f64)
                    .sqrt();
                simulated_runs.push(SimulatedCurve {
                    run: name.clone(),
                    failure_time_s: c.failure_time_s(),
                    instantaneous_strain: c.points[0].1,
                    shape,
                    rms_difference: rms,
                    curve: c.points,
                });
            }
            Err(why) => skipped.push(format!("{name}: {why}")),
        }
    }
    CurveComparison {
        stress_fraction: lab.stress_fraction,
        tau: TAU.to_vec(),
        lab_failure_time_s: lab.failure_time_s(),
        lab_instantaneous_strain: lab.points[0].1,
        lab_shape,
        lab_curve: lab.points.clone(),
        simulated: simulated_runs,
        note: (!skipped.is_empty()).then(|| format!("left out: {}", skipped.join("; "))),
    }
}
