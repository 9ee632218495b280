//! The `calibrate-static` job's files ([`crate::results::static_calibration`]):
//! trials.csv (every UCS test), calibration.json (targets, iterates, the calibrated
//! material, the held-out test), material.toml (the material file,
//! [`crate::specimen::material_file`]) and calibration.svg (each iterate's errors).

use crate::error::{Error, Result};
use crate::io::output::csv_err;
use crate::io::output::plot::{Figure, Panel, Series, XAxis, YScale, draw};
use crate::results::static_calibration::StaticCalibration;
use std::path::Path;

/// trials.csv, calibration.json, material.toml and calibration.svg in `out`.
pub fn write_outputs(cal: &StaticCalibration, out: &Path) -> Result<()> {
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let p = out.join("trials.csv");
    let mut w = csv::Writer::from_path(&p).map_err(|e| csv_err(&p, e))?;
    w.write_record([
        "role",
        "iteration",
        "seed",
        "scale_modulus",
        "scale_strength",
        "scale_kratio",
        "ucs_pa",
        "youngs_modulus_pa",
        "poisson_ratio",
        "wall_time_s",
    ])
    .map_err(|e| csv_err(&p, e))?;
    for t in &cal.trials {
        w.write_record([
            t.role.clone(),
            t.iteration.to_string(),
            t.seed.to_string(),
            format!("{:e}", t.scale_modulus),
            format!("{:e}", t.scale_strength),
            format!("{:e}", t.scale_kratio),
            format!("{:e}", t.ucs_pa),
            format!("{:e}", t.youngs_modulus_pa),
            format!("{}", t.poisson_ratio),
            format!("{:.1}", t.wall_time_s),
        ])
        .map_err(|e| csv_err(&p, e))?;
    }
    w.flush().map_err(|e| Error::io(&p, e))?;
    let j = out.join("calibration.json");
    std::fs::write(
        &j,
        serde_json::to_string_pretty(cal).expect("a calibration serialises"),
    )
    .map_err(|e| Error::io(&j, e))?;
    cal.material.save(&out.join("material.toml"))?;
    write_figure(cal, out)
}

/// calibration.svg: each iterate's relative errors of E and UCS (and the error of ν),
/// with the tolerance band.
fn write_figure(cal: &StaticCalibration, out: &Path) -> Result<()> {
    let it = |f: &dyn Fn(&crate::results::static_calibration::Iterate) -> Option<f64>| {
        cal.iterates
            .iter()
            .filter_map(|i| f(i).map(|v| (i.iteration as f64, v)))
            .collect::<Vec<_>>()
    };
    let n = cal.iterates.len().max(1) as f64 - 1.0;
    let (x1, t) = (n.max(1.0), cal.tolerance);
    let mut errors = vec![
        Series::new("E / target − 1", it(&|i| Some(i.modulus_error))),
        Series::new("UCS / target − 1", it(&|i| Some(i.ucs_error))),
        Series::new(
            format!("± tolerance {t} (E, UCS)"),
            vec![(0.0, t), (x1, t), (f64::NAN, f64::NAN), (0.0, -t), (x1, -t)],
        ),
    ];
    if cal.targets.poisson_ratio.is_some() {
        errors.insert(2, Series::new("ν − target", it(&|i| i.poisson_error)));
    }
    let scales = vec![
        Series::new("s_E (moduli)", it(&|i| Some(i.scale_modulus))),
        Series::new("s_σ (strengths)", it(&|i| Some(i.scale_strength))),
        Series::new("s_κ (kn/ks)", it(&|i| Some(i.scale_kratio))),
    ];
    let mut notes = Vec::new();
    if let Some(n) = &cal.note {
        notes.push(n.clone());
    }
    draw(
        &out.join("calibration.svg"),
        &Figure {
            title: format!(
                "Static calibration of the {} material: UCS {:.3} MPa, E {:.3} GPa",
                cal.role,
                cal.targets.ucs_pa / 1e6,
                cal.targets.youngs_modulus_pa / 1e9
            ),
            x: XAxis::Plain("iteration".into()),
            panels: vec![
                Panel {
                    y_label: "error".into(),
                    y_scale: YScale::Plain,
                    series: errors,
                    notes,
                },
                Panel {
                    y_label: "scale on the base".into(),
                    y_scale: YScale::Plain,
                    series: scales,
                    notes: Vec::new(),
                },
            ],
            markers: Vec::new(),
        },
    )
}
