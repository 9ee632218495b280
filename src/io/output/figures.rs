//! The creep job's figures, from plain series (no solver types), drawn with
//! [`crate::io::output::plot::draw`]:
//!
//! * [`creep_figure`] (`creep.svg`): the creep curve up to the onset of instability (the
//!   caller passes the rows up to the last equilibrium), time in s/h/d/yr, axial strain with
//!   the fitted laws overlaid in the top panel, lateral and volumetric strain in the lower
//!   one (each panel scaled to its own range, so neither the lost-equilibrium jump nor the
//!   volumetric strain sets the other's scale), stage boundaries marked, and a dark-red note
//!   for every fit that failed, saying why.
//! * [`run_figure`] (`run.svg`): the whole run against the DEM step (loading happens at PSC
//!   time 0, so PSC time cannot show it), axial stress and the three strains, with the end of
//!   loading and the failure marked; post-failure rows included.
//! * [`rocks_figure`] (`rocks.svg`, the paper's Fig. 5): each monitored rock's axial and
//!   lateral displacement against time, one panel each; several runs (Type I and Type II)
//!   share the axes, their series named by run.
//! * [`cracks_figure`] (`cracks.svg`): cracks by mode (tension, shear) and by place
//!   (matrix, rock-cement interface, inside rocks).

use crate::error::Result;
use crate::io::output::plot::{Figure, Panel, Series, XAxis, YScale, draw};
use std::path::Path;

/// What [`creep_figure`] draws. Times in seconds (PSC time), strains dimensionless.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CreepPlot {
    /// Caption.
    pub title: String,
    /// PSC time of each row, s.
    pub times_s: Vec<f64>,
    /// Axial strain of each row.
    pub axial: Vec<f64>,
    /// Lateral strain of each row.
    pub lateral: Vec<f64>,
    /// Volumetric strain of each row.
    pub volumetric: Vec<f64>,
    /// Fitted curves `(legend name, points (t in s, axial strain))`.
    pub fits: Vec<(String, Vec<(f64, f64)>)>,
    /// Vertical markers `(t in s, label)`.
    pub markers: Vec<(f64, String)>,
    /// Sentences shown on the plot (why a fit is missing).
    pub notes: Vec<String>,
}

fn zip(x: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    x.iter().copied().zip(y.iter().copied()).collect()
}

/// Draw `creep.svg` (module doc).
pub fn creep_figure(path: &Path, p: &CreepPlot) -> Result<()> {
    let mut top = vec![Series::new("axial strain", zip(&p.times_s, &p.axial))];
    for (name, pts) in &p.fits {
        top.push(Series::new(name.clone(), pts.clone()));
    }
    draw(
        path,
        &Figure {
            title: p.title.clone(),
            x: XAxis::Time("PSC time".into()),
            panels: vec![
                Panel {
                    y_label: "axial strain".into(),
                    y_scale: YScale::Engineering,
                    series: top,
                    notes: p.notes.clone(),
                },
                Panel {
                    y_label: "strain".into(),
                    y_scale: YScale::Engineering,
                    series: vec![
                        Series::new("lateral strain", zip(&p.times_s, &p.lateral)),
                        Series::new("volumetric strain", zip(&p.times_s, &p.volumetric)),
                    ],
                    notes: Vec::new(),
                },
            ],
            markers: p.markers.clone(),
        },
    )
}

/// What [`run_figure`] draws: every row of the run against the DEM step.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunPlot {
    /// Caption.
    pub title: String,
    /// DEM step of each row.
    pub steps: Vec<f64>,
    /// Axial stress, Pa.
    pub stress_pa: Vec<f64>,
    /// Axial strain.
    pub axial: Vec<f64>,
    /// Lateral strain.
    pub lateral: Vec<f64>,
    /// Volumetric strain.
    pub volumetric: Vec<f64>,
    /// Vertical markers `(step, label)`: end of loading, failure.
    pub markers: Vec<(f64, String)>,
}

/// Draw `run.svg` (module doc).
pub fn run_figure(path: &Path, p: &RunPlot) -> Result<()> {
    let mpa: Vec<f64> = p.stress_pa.iter().map(|s| s / 1e6).collect();
    draw(
        path,
        &Figure {
            title: p.title.clone(),
            x: XAxis::Plain("DEM step".into()),
            panels: vec![
                Panel {
                    y_label: "axial stress (MPa)".into(),
                    y_scale: YScale::Plain,
                    series: vec![Series::new("axial stress", zip(&p.steps, &mpa))],
                    notes: Vec::new(),
                },
                Panel {
                    y_label: "strain".into(),
                    y_scale: YScale::Engineering,
                    series: vec![
                        Series::new("axial strain", zip(&p.steps, &p.axial)),
                        Series::new("lateral strain", zip(&p.steps, &p.lateral)),
                        Series::new("volumetric strain", zip(&p.steps, &p.volumetric)),
                    ],
                    notes: Vec::new(),
                },
            ],
            markers: p.markers.clone(),
        },
    )
}

/// One run's monitored rocks for [`rocks_figure`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RockRun {
    /// The run's name in the legend ("Type I").
    pub label: String,
    /// PSC time of each row, s.
    pub times_s: Vec<f64>,
    /// `(rock id, axial displacement m, lateral displacement m)` per monitored rock, one
    /// value per row.
    pub rocks: Vec<(u32, Vec<f64>, Vec<f64>)>,
}

/// Draw `rocks.svg` (module doc): displacements in mm.
pub fn rocks_figure(path: &Path, runs: &[RockRun], markers: &[(f64, String)]) -> Result<()> {
    let mut axial = Vec::new();
    let mut lateral = Vec::new();
    for run in runs {
        let prefix = if run.label.is_empty() {
            String::new()
        } else {
            format!("{} ", run.label)
        };
        for (id, a, l) in &run.rocks {
            let mm = |v: &[f64]| -> Vec<(f64, f64)> {
                run.times_s
                    .iter()
                    .copied()
                    .zip(v.iter().map(|x| x * 1e3))
                    .collect()
            };
            axial.push(Series::new(format!("{prefix}rock {id}"), mm(a)));
            lateral.push(Series::new(format!("{prefix}rock {id}"), mm(l)));
        }
    }
    draw(
        path,
        &Figure {
            title: "Monitored waste rocks: mean displacement of their balls".into(),
            x: XAxis::Time("PSC time".into()),
            panels: vec![
                Panel {
                    y_label: "axial displacement (mm)".into(),
                    y_scale: YScale::Plain,
                    series: axial,
                    notes: Vec::new(),
                },
                Panel {
                    y_label: "outward lateral displacement (mm)".into(),
                    y_scale: YScale::Plain,
                    series: lateral,
                    notes: Vec::new(),
                },
            ],
            markers: markers.to_vec(),
        },
    )
}

/// What [`cracks_figure`] draws: cumulative counts per row.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CrackPlot {
    /// PSC time of each row, s.
    pub times_s: Vec<f64>,
    /// Tension cracks.
    pub tension: Vec<f64>,
    /// Shear cracks.
    pub shear: Vec<f64>,
    /// Cracks in cement-cement bonds.
    pub matrix: Vec<f64>,
    /// Cracks in rock-cement bonds.
    pub interface: Vec<f64>,
    /// Cracks in rock-rock bonds.
    pub rock: Vec<f64>,
    /// Vertical markers `(t in s, label)`.
    pub markers: Vec<(f64, String)>,
}

/// Draw `cracks.svg` (module doc).
pub fn cracks_figure(path: &Path, p: &CrackPlot) -> Result<()> {
    let t = &p.times_s;
    draw(
        path,
        &Figure {
            title: "Cracks (broken parallel bonds)".into(),
            x: XAxis::Time("PSC time".into()),
            panels: vec![
                Panel {
                    y_label: "cracks by mode".into(),
                    y_scale: YScale::Plain,
                    series: vec![
                        Series::new("tension", zip(t, &p.tension)),
                        Series::new("shear", zip(t, &p.shear)),
                    ],
                    notes: Vec::new(),
                },
                Panel {
                    y_label: "cracks by place".into(),
                    y_scale: YScale::Plain,
                    series: vec![
                        Series::new("cement matrix", zip(t, &p.matrix)),
                        Series::new("rock-cement interface", zip(t, &p.interface)),
                        Series::new("inside rocks", zip(t, &p.rock)),
                    ],
                    notes: Vec::new(),
                },
            ],
            markers: p.markers.clone(),
        },
    )
}
