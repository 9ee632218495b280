//! The creep outputs: history.csv, rocks.csv, the SVG plots (creep curve with the fitted
//! laws, monitored rocks as the paper's Fig. 5, cracks) and summary.json.

use crate::dem::energy::EnergyReport;
use crate::error::{Error, Result};
use crate::io::input::creep_scenario::CreepScenario;
use crate::io::output::figures::{
    CrackPlot, CreepPlot, RockRun, RunPlot, cracks_figure, creep_figure, rocks_figure, run_figure,
};
use crate::io::output::{csv_err, num};
use crate::monitor::RockDisplacement;
use crate::results::creep::{CreepRun, HistoryRow, Phase, creep_record};
use std::io::Write;
use std::path::Path;

/// Write history.csv, rocks.csv, crack_classes.csv, the plots and summary.json of `run`
/// into `out`.
pub fn write_outputs(run: &CreepRun, sc: &CreepScenario, out: &Path) -> Result<()> {
    write_history(run, out)?;
    write_rocks(run, out)?;
    write_crack_classes(run, out)?;
    if sc.output.plots {
        plots(run, out)?;
    }
    let p = out.join("summary.json");
    let text = serde_json::to_string_pretty(&run.summary).expect("summary serialises");
    let mut f = std::fs::File::create(&p).map_err(|e| Error::io(&p, e))?;
    f.write_all(text.as_bytes()).map_err(|e| Error::io(&p, e))?;
    Ok(())
}

/// history.csv: one row per history row, the energy ledger's columns last.
fn write_history(run: &CreepRun, out: &Path) -> Result<()> {
    let p = out.join("history.csv");
    let mut w = csv::Writer::from_path(&p).map_err(|e| csv_err(&p, e))?;
    let mut head: Vec<&str> = vec![
        "psc_time_s",
        "step",
        "stage",
        "phase",
        "axial_stress_Pa",
        "axial_strain",
        "lateral_strain",
        "volumetric_strain",
        "cracks_tension",
        "cracks_shear",
        "cracks_matrix",
        "cracks_interface",
        "cracks_rock",
        "cracks_joint_band",
        "cracks_joint_band_tension",
        "joint_slip_m",
        "joint_opening_m",
        "lower_rocks_radial_m",
        "surface_radial_m",
        "joint_normal_stress_Pa",
        "joint_shear_stress_Pa",
        "rock_contacts_across_joint",
    ];
    head.extend_from_slice(&EnergyReport::COLUMNS);
    w.write_record(&head).map_err(|e| csv_err(&p, e))?;
    for r in &run.history {
        let mut rec = vec![
            num(r.psc_time_s),
            r.step.to_string(),
            r.stage.to_string(),
            r.phase.label().to_string(),
            num(r.axial_stress_pa),
            num(r.axial_strain),
            num(r.lateral_strain),
            num(r.volumetric_strain),
            r.cracks_tension.to_string(),
            r.cracks_shear.to_string(),
            r.cracks_matrix.to_string(),
            r.cracks_interface.to_string(),
            r.cracks_rock.to_string(),
            r.cracks_joint_band.to_string(),
            r.cracks_joint_band_tension.to_string(),
            num(r.joint_slip_m),
            num(r.joint_opening_m),
            num(r.lower_rocks_radial_m),
            num(r.surface_radial_m),
            num(r.joint_normal_stress_pa),
            num(r.joint_shear_stress_pa),
            r.rock_contacts_across_joint.to_string(),
        ];
        rec.extend(r.energy.values().iter().map(|&x| num(x)));
        w.write_record(&rec).map_err(|e| csv_err(&p, e))?;
    }
    w.flush().map_err(|e| Error::io(&p, e))
}

/// rocks.csv: every rock's mean ball displacement at every history row.
fn write_rocks(run: &CreepRun, out: &Path) -> Result<()> {
    let p = out.join("rocks.csv");
    let mut w = csv::Writer::from_path(&p).map_err(|e| csv_err(&p, e))?;
    w.write_record([
        "psc_time_s",
        "stage",
        "phase",
        "rock",
        "dx_m",
        "dy_m",
        "dz_m",
        "axial_m",
        "lateral_m",
    ])
    .map_err(|e| csv_err(&p, e))?;
    for (r, rocks) in run.history.iter().zip(&run.rocks) {
        for d in rocks {
            w.write_record([
                num(r.psc_time_s),
                r.stage.to_string(),
                r.phase.label().to_string(),
                d.rock.to_string(),
                num(d.mean.x),
                num(d.mean.y),
                num(d.mean.z),
                num(d.axial),
                num(d.lateral),
            ])
            .map_err(|e| csv_err(&p, e))?;
        }
    }
    w.flush().map_err(|e| Error::io(&p, e))
}

/// crack_classes.csv: each crack's step, time, phase, place, angle to the joint, mode.
fn write_crack_classes(run: &CreepRun, out: &Path) -> Result<()> {
    let p = out.join("crack_classes.csv");
    let mut w = csv::Writer::from_path(&p).map_err(|e| csv_err(&p, e))?;
    w.write_record([
        "step",
        "psc_time_s",
        "phase",
        "place",
        "angle_to_joint_deg",
        "mode",
    ])
    .map_err(|e| csv_err(&p, e))?;
    for c in &run.crack_classes {
        w.write_record([
            c.step.to_string(),
            num(c.psc_time_s),
            c.phase.label().to_string(),
            c.place.label().to_string(),
            num(c.angle_to_joint_deg),
            if c.tension { "tension" } else { "shear" }.to_string(),
        ])
        .map_err(|e| csv_err(&p, e))?;
    }
    w.flush().map_err(|e| Error::io(&p, e))
}

/// The creep rows of `run` up to the last equilibrium (a failed run's lost equilibrium
/// is not a point of the creep curve) and that row's index.
fn creep_rows(run: &CreepRun) -> (Vec<&HistoryRow>, usize) {
    let sm = &run.summary;
    // Creep rows end where the post-failure stage begins; the last of them is the lost
    // equilibrium when the run failed, which is not a point of the creep curve.
    let creep_end = run
        .history
        .iter()
        .position(|r| r.phase == Phase::PostFailure)
        .unwrap_or(run.history.len());
    let last_eq = if sm.failure_time_s.is_some() && creep_end >= 2 {
        creep_end - 2
    } else {
        creep_end.max(1) - 1
    };
    let creep = run.history[..=last_eq]
        .iter()
        .filter(|r| r.phase == Phase::Creep)
        .collect();
    (creep, last_eq)
}

/// The time markers of the creep plots: stage starts, end of primary creep, onset of
/// acceleration.
fn creep_markers(run: &CreepRun) -> Vec<(f64, String)> {
    let sm = &run.summary;
    let mut markers: Vec<(f64, String)> = sm
        .stages
        .iter()
        .enumerate()
        .skip(1)
        .map(|(k, s)| (s.start_s, format!("load stage {}", k + 1)))
        .collect();
    let cs = &sm.creep_stages;
    if let Some(t) = cs.primary_end_s {
        markers.push((t, "end of primary".into()));
    }
    if let Some(t) = cs.tertiary_start_s {
        markers.push((t, "accelerating".into()));
    }
    markers
}

/// The fitted laws' curves over the creep rows (on the PSC clock) and the notes of any
/// fit that failed.
type FitCurves = (Vec<(String, Vec<(f64, f64)>)>, Vec<String>);

/// [`FitCurves`] of `run` over its creep rows `creep`.
fn fit_curves(run: &CreepRun, creep: &[&HistoryRow]) -> FitCurves {
    let sm = &run.summary;
    let mut fits = Vec::new();
    let mut notes = Vec::new();
    if let Some(f) = &sm.fits {
        let (rt, _, history, _) = creep_record(creep, &sm.stages, &sm.creep_stages);
        let t0 = creep.first().map_or(0.0, |r| r.psc_time_s);
        if let Some(h) = history {
            for law in &f.laws {
                if let Some(y) = law.whole_curve(&h, &rt) {
                    fits.push((
                        format!("{} fit", law.label),
                        rt.iter().map(|t| t + t0).zip(y).collect(),
                    ));
                }
            }
        }
        notes = f.failures();
    }
    (fits, notes)
}

/// creep.svg, run.svg, rocks.svg and cracks.svg.
fn plots(run: &CreepRun, out: &Path) -> Result<()> {
    let sm = &run.summary;
    let (creep, last_eq) = creep_rows(run);
    let markers = creep_markers(run);
    let col = |f: fn(&HistoryRow) -> f64| -> Vec<f64> { creep.iter().map(|r| f(r)).collect() };
    let times = col(|r| r.psc_time_s);
    let (fits, notes) = fit_curves(run, &creep);
    creep_figure(
        &out.join("creep.svg"),
        &CreepPlot {
            title: format!(
                "Creep curve of a Type-{} specimen, to the onset of instability",
                sm.specimen_type
            ),
            times_s: times.clone(),
            axial: col(|r| r.axial_strain),
            lateral: col(|r| r.lateral_strain),
            volumetric: col(|r| r.volumetric_strain),
            fits,
            markers: markers.clone(),
            notes,
        },
    )?;
    whole_run_figure(run, last_eq, out)?;
    // Fig. 5: monitored rocks, up to the last equilibrium.
    let rocks = monitored_series(run, last_eq);
    rocks_figure(
        &out.join("rocks.svg"),
        &[RockRun {
            label: format!("Type {}", sm.specimen_type),
            times_s: times.clone(),
            rocks,
        }],
        &markers,
    )?;
    cracks_figure(
        &out.join("cracks.svg"),
        &CrackPlot {
            times_s: times,
            tension: col(|r| r.cracks_tension as f64),
            shear: col(|r| r.cracks_shear as f64),
            matrix: col(|r| r.cracks_matrix as f64),
            interface: col(|r| r.cracks_interface as f64),
            rock: col(|r| r.cracks_rock as f64),
            markers,
        },
    )
}

/// run.svg: the whole run against the DEM step: load, creep, the lost equilibrium and the
/// post-failure stage, with the boundaries marked.
fn whole_run_figure(run: &CreepRun, last_eq: usize, out: &Path) -> Result<()> {
    let sm = &run.summary;
    let all = &run.history;
    let mut run_markers = Vec::new();
    if let Some(r) = all.iter().rev().find(|r| r.phase == Phase::Load) {
        run_markers.push((r.step as f64, "end of loading".to_string()));
    }
    if sm.failure_time_s.is_some() {
        run_markers.push((all[last_eq].step as f64, "failure".to_string()));
    }
    if let Some(r) = all.iter().find(|r| r.phase == Phase::PostFailure) {
        run_markers.push((r.step as f64, "post-failure stage".to_string()));
    }
    let all_col = |f: fn(&HistoryRow) -> f64| -> Vec<f64> { all.iter().map(f).collect() };
    run_figure(
        &out.join("run.svg"),
        &RunPlot {
            title: format!(
                "The whole Type-{} run: load, creep, failure, post-failure",
                sm.specimen_type
            ),
            steps: all_col(|r| r.step as f64),
            stress_pa: all_col(|r| r.axial_stress_pa),
            axial: all_col(|r| r.axial_strain),
            lateral: all_col(|r| r.lateral_strain),
            volumetric: all_col(|r| r.volumetric_strain),
            markers: run_markers,
        },
    )
}

/// Each monitored rock's axial and lateral displacement over the creep rows up to the
/// last equilibrium `last_eq` (Fig. 5).
fn monitored_series(run: &CreepRun, last_eq: usize) -> Vec<(u32, Vec<f64>, Vec<f64>)> {
    let sm = &run.summary;
    let rows: Vec<usize> = (0..=last_eq)
        .filter(|&i| run.history[i].phase == Phase::Creep)
        .collect();
    sm.monitored_rocks
        .iter()
        .map(|m| {
            let pick = |f: fn(&RockDisplacement) -> f64| -> Vec<f64> {
                rows.iter()
                    .map(|&i| {
                        run.rocks[i]
                            .iter()
                            .find(|d| d.rock == m.rock)
                            .map_or(f64::NAN, f)
                    })
                    .collect()
            };
            (m.rock, pick(|d| d.axial), pick(|d| d.lateral))
        })
        .collect()
}
