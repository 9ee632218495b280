//! The `calibrate-psc` job's files ([`crate::results::calibration`]): trials.csv (every
//! trial), calibration.json (the fit, β₂ at the target, the seed means, every trial) and
//! calibration.svg (ln t_f against β₂: each trial a short vertical tick, the fitted line,
//! the target, β₂* marked).

use crate::error::{Error, Result};
use crate::io::output::csv_err;
use crate::io::output::plot::{Figure, Panel, Series, XAxis, YScale, draw};
use crate::results::calibration::{Calibration, CurveComparison, LabCalibration};
use std::path::{Path, PathBuf};

/// trials.csv, calibration.json and calibration.svg.
pub fn write_outputs(cal: &Calibration, out: &Path) -> Result<()> {
    write_trials(cal, out)?;
    let j = out.join("calibration.json");
    std::fs::write(
        &j,
        serde_json::to_string_pretty(cal).expect("a calibration serialises"),
    )
    .map_err(|e| Error::io(&j, e))?;
    write_figure(cal, out)?;
    if let Some(l) = &cal.lab {
        write_lab_figure(l, out)?;
        if let Some(c) = &l.curve {
            write_curve_figure(c, &out.join("lab_curve.svg"))?;
        }
    }
    Ok(())
}

/// curve_comparison.json and curve.svg of a lab curve against creep runs
/// (`compare-curve`).
pub fn write_curve_comparison(c: &CurveComparison, out: &Path) -> Result<()> {
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let j = out.join("curve_comparison.json");
    std::fs::write(
        &j,
        serde_json::to_string_pretty(c).expect("a comparison serialises"),
    )
    .map_err(|e| Error::io(&j, e))?;
    write_curve_figure(c, &out.join("curve.svg"))
}

/// At most `n` points of `pts`, evenly by index, the last kept.
fn thin(pts: &[(f64, f64)], n: usize) -> Vec<(f64, f64)> {
    let step = pts.len().div_ceil(n).max(1);
    let mut v: Vec<(f64, f64)> = pts.iter().step_by(step).copied().collect();
    if let Some(&last) = pts.last()
        && v.last() != Some(&last)
    {
        v.push(last);
    }
    v
}

/// The curves' shapes: ε/ε₀ against t/t_f, the lab's and each run's, the sampled τ
/// marked on the lab's.
fn write_curve_figure(c: &CurveComparison, path: &Path) -> Result<()> {
    let scaled = |pts: &[(f64, f64)], tf: f64| -> Vec<(f64, f64)> {
        let e0 = pts.first().map_or(1.0, |p| p.1);
        thin(pts, 400)
            .iter()
            .map(|&(t, e)| (t / tf, e / e0))
            .collect()
    };
    let mut series = vec![Series::new(
        "lab curve",
        scaled(&c.lab_curve, c.lab_failure_time_s),
    )];
    series.push(Series::new(
        "lab at the compared t/t_f",
        ticks(
            c.tau.iter().copied().zip(c.lab_shape.iter().copied()),
            0.006,
            0.0,
        ),
    ));
    for s in &c.simulated {
        series.push(Series::new(
            format!("{} (RMS {:.3})", s.run, s.rms_difference),
            scaled(&s.curve, s.failure_time_s),
        ));
    }
    let notes = c.note.iter().cloned().collect();
    draw(
        path,
        &Figure {
            title: "Creep curve shape: the lab test against the model".into(),
            x: XAxis::Plain("t / t_f".into()),
            panels: vec![Panel {
                y_label: "axial strain / instantaneous strain".into(),
                y_scale: YScale::Plain,
                series,
                notes,
            }],
            markers: Vec::new(),
        },
    )
}

/// Segments from `(x, y − dy)` to `(x + dx, y + dy)` about each point, broken by NaN
/// (the plot draws lines, so a short tick marks a point).
fn ticks(pts: impl IntoIterator<Item = (f64, f64)>, dx: f64, dy: f64) -> Vec<(f64, f64)> {
    pts.into_iter()
        .flat_map(|(x, y)| [(x - dx, y - dy), (x + dx, y + dy), (f64::NAN, f64::NAN)])
        .collect()
}

/// The line `y = a + b x` drawn from `lo` to `hi`.
fn line_over(name: String, (a, b): (f64, f64), lo: f64, hi: f64) -> Series {
    Series::new(name, vec![(lo, a + b * lo), (hi, a + b * hi)])
}

/// lab.svg: ln t_f against the stress fraction: the lab tests and their line, the
/// fitted model at each lab fraction (its grid lines at the fitted pair), the
/// verification's runs at that pair and their line.
fn write_lab_figure(l: &LabCalibration, out: &Path) -> Result<()> {
    let fr: Vec<f64> = l.tests.iter().map(|t| t.stress_fraction).collect();
    let (lo, hi) = (
        fr.iter().copied().fold(f64::INFINITY, f64::min) - 0.02,
        fr.iter().copied().fold(f64::NEG_INFINITY, f64::max) + 0.02,
    );
    let mut series = vec![Series::new(
        "lab tests",
        ticks(
            l.tests
                .iter()
                .map(|t| (t.stress_fraction, t.time_to_failure_s.ln())),
            0.004,
            0.0,
        ),
    )];
    if let Some(line) = &l.line {
        let f = &line.fit;
        let name = format!("lab line ln t_f = {:.2} {:+.2} ρ", f.intercept, f.slope);
        series.push(line_over(name, (f.intercept, f.slope), lo, hi));
    }
    if let Some(line) = l.line.as_ref().filter(|x| !x.band.is_empty()) {
        let mut band: Vec<(f64, f64)> = line.band.iter().map(|b| (b.0, b.1)).collect();
        band.push((f64::NAN, f64::NAN));
        band.extend(line.band.iter().map(|b| (b.0, b.2)));
        series.push(Series::new("lab line: 95 % band", band));
    }
    if let Some(f) = &l.fitted {
        let pts = f
            .per_fraction
            .iter()
            .map(|p| (p.stress_fraction, p.model_ln));
        series.push(Series::new(
            "model: the grid lines at the fitted pair",
            ticks(pts, 0.006, 0.0),
        ));
    }
    let bars: Vec<(f64, f64)> = l
        .verification
        .iter()
        .filter_map(|v| {
            let (a, b) = v.simulated.range_s?;
            Some([
                (v.stress_fraction, a.ln()),
                (v.stress_fraction, b.ln()),
                (f64::NAN, f64::NAN),
            ])
        })
        .flatten()
        .collect();
    if !bars.is_empty() {
        series.push(Series::new("model: seed range at the fitted pair", bars));
    }
    if let Some(f) = &l.simulated_line {
        let name = format!("model line ln t_f = {:.2} {:+.2} ρ", f.intercept, f.slope);
        series.push(line_over(name, (f.intercept, f.slope), lo, hi));
    }
    let mut notes = Vec::new();
    if let (Some(f), Some(s)) = (&l.fitted, l.beta1_scale_verified) {
        notes.push(format!(
            "β₂ = {:.2} ± {:.2}, β₁ × {s:.4} (verified at β₂ {})",
            f.beta2,
            f.beta2_se,
            l.beta2_verified.unwrap_or(f64::NAN)
        ));
    }
    if let Some(n) = &l.note {
        notes.push(n.clone());
    }
    draw(
        &out.join("lab.svg"),
        &Figure {
            title: "Static fatigue: the lab record and the calibrated model".into(),
            x: XAxis::Plain("stress / UCS".into()),
            panels: vec![Panel {
                y_label: "ln(t_f / s)".into(),
                y_scale: YScale::Plain,
                series,
                notes,
            }],
            markers: Vec::new(),
        },
    )
}

/// trials.csv: one row per trial.
fn write_trials(cal: &Calibration, out: &Path) -> Result<()> {
    let p: PathBuf = out.join("trials.csv");
    let mut w = csv::Writer::from_path(&p).map_err(|e| csv_err(&p, e))?;
    let csv_err = |e: csv::Error| csv_err(&p, e);
    w.write_record([
        "role",
        "type",
        "beta2",
        "seed",
        "failure_time_s",
        "ln_failure_time",
        "status",
        "stress_fraction",
        "beta1_scale",
        "stress_pa",
        "ucs_pa",
        "corrosion_steps",
        "cracks_tension",
        "cracks_shear",
        "wall_time_s",
    ])
    .map_err(csv_err)?;
    for t in &cal.trials {
        w.write_record([
            t.role.clone(),
            t.specimen_type.clone(),
            format!("{}", t.beta2),
            t.seed.to_string(),
            t.failure_time_s.map_or(String::new(), |x| format!("{x:e}")),
            t.failure_time_s
                .map_or(String::new(), |x| format!("{}", x.ln())),
            t.status.clone(),
            format!("{}", t.stress_fraction),
            format!("{:e}", t.beta1_scale),
            format!("{:e}", t.stress_pa),
            format!("{:e}", t.ucs_pa),
            t.corrosion_steps.to_string(),
            t.cracks.0.to_string(),
            t.cracks.1.to_string(),
            format!("{:.1}", t.wall_time_s),
        ])
        .map_err(csv_err)?;
    }
    w.flush().map_err(|e| Error::io(&p, e))?;
    Ok(())
}

/// The series of calibration.svg: each trial a short vertical tick (the plot draws
/// lines) per role, the fitted line, and the target.
fn series_of(cal: &Calibration) -> Vec<Series> {
    let mut series = Vec::new();
    for role in ["pilot", "grid", "verify", "other-type"] {
        let pts: Vec<(f64, f64)> = cal
            .trials
            .iter()
            .filter(|t| t.role == role)
            .filter_map(|t| t.failure_time_s.map(|x| (t.beta2, x.ln())))
            .collect();
        if pts.is_empty() {
            continue;
        }
        series.push(Series::new(
            format!("{role} trials (ln t_f)"),
            ticks(pts, 0.0, 0.15),
        ));
    }
    let xs: Vec<f64> = cal.trials.iter().map(|t| t.beta2).collect();
    let (lo, hi) = (
        xs.iter().copied().fold(f64::INFINITY, f64::min),
        xs.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    if let Some(f) = &cal.fit {
        let name = format!("fit: ln t_f = {:.2} {:+.3} β₂", f.intercept, f.slope);
        series.push(line_over(name, (f.intercept, f.slope), lo, hi));
    }
    series.push(Series::new(
        format!("target {:.3e} s", cal.target_time_s),
        vec![(lo, cal.target_time_s.ln()), (hi, cal.target_time_s.ln())],
    ));
    series
}

/// calibration.svg: ln t_f against β₂, β₂* marked.
fn write_figure(cal: &Calibration, out: &Path) -> Result<()> {
    let series = series_of(cal);
    let mut notes = Vec::new();
    if let (Some(b), Some(se)) = (cal.beta2_at_target, cal.beta2_se) {
        notes.push(format!("β₂ at the target: {b:.2} ± {se:.2}"));
    }
    if let Some(n) = &cal.note {
        notes.push(n.clone());
    }
    let markers = cal
        .beta2_at_target
        .map(|b| vec![(b, "β₂*".to_string())])
        .unwrap_or_default();
    draw(
        &out.join("calibration.svg"),
        &Figure {
            title: format!(
                "PSC time scale: type {} at {} of the UCS",
                cal.specimen_type, cal.stress_fraction
            ),
            x: XAxis::Plain("β₂".into()),
            panels: vec![Panel {
                y_label: "ln(t_f / s)".into(),
                y_scale: YScale::Plain,
                series,
                notes,
            }],
            markers,
        },
    )
}
