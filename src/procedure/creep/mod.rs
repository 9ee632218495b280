//! The creep experiment (paper §2.3): a specimen, its UCS, an instantaneous load by the
//! servo-controlled top platen, then constant or graded load with parallel-bond stress
//! corrosion ([`crate::dem::corrosion`]) until failure.
//!
//! 1. **Specimen** from the scenario (built, or loaded from a file), cached in the
//!    output folder as `specimen.json` (reused when the description is unchanged).
//! 2. **UCS** of the same specimen ([`crate::procedure::ucs`]), cached as
//!    `ucs_cache.json` (the curve also written as `ucs.csv` and `ucs.json`); stage
//!    stresses given as a fraction of the UCS use its peak, and a stage stress at or
//!    above the UCS is refused.
//! 3. **Instantaneous load** ([`load`]): the bottom platen is fixed, a servo on the top
//!    platen ([`crate::dem::servo`]) holds `σ π R²`, its speed limited to the load strain
//!    rate (at most the UCS test's) times the height; cycles until the platen force is
//!    within `load_tolerance` of it and the equilibrium test passes.
//! 4. **Creep** ([`stages`]): for each stage the servo target is set and
//!    [`crate::dem::corrosion::run_psc_until`] runs until the stage's end in PSC time
//!    (corrosion steps clipped at the boundary) or failure; a stage in which no bond is
//!    above σ_a (static-fatigue limit) jumps to its end. Failure is a lost equilibrium
//!    (PSC's rule) or an axial strain beyond `failure_strain_factor` times the strain at
//!    the UCS peak. Every equilibrium takes at least one stress-wave crossing of the
//!    specimen ([`wave_crossing_cycles`]); its cycles and ratios go to summary.json.
//! 5. **Post-failure** ([`post_failure`]): after a failure, corrosion frozen, the top
//!    platen under displacement control at the UCS strain rate to a set extra strain.
//! 6. **Monitoring** ([`monitoring`]) at every equilibrium and every post-failure row:
//!    platen stress and strains ([`crate::monitor`]), cracks by mode, material pair,
//!    place and angle to the joint, the slip and opening of the rock groups on either
//!    side of the joint, the mean outward movement of the lower-half rocks and of the
//!    lateral surface, the energy ledger, and every rock's mean ball displacement.
//! 7. **After the run**: monitored rocks (named, or the lower portion's rocks with the
//!    largest outward lateral displacement at the last equilibrium), creep stages
//!    detected from the strain rate ([`detect`]), eq (2) and eq (7) fitted to the creep
//!    curve ([`fits`]), and the outputs ([`crate::io::output::creep`]): history.csv,
//!    rocks.csv, crack_classes.csv, cracks.csv, VTU snapshots with a .pvd index, SVG
//!    plots and summary.json. Every output covers creep and post-failure; rows carry
//!    their `stage` and `phase`.
//!
//! Specimen and UCS reuse are in [`cache`], terminal progress in `progress`.

pub mod cache;
pub mod checkpoint;
pub mod detect;
pub mod fits;
pub mod load;
pub mod monitoring;
pub mod post_failure;
mod progress;
pub mod stages;

pub use cache::{fnv1a, obtain_specimen, obtain_ucs};
pub use checkpoint::{RunControl, StatusSlot};
pub use detect::{CreepStages, detect_stages};

use crate::dem::energy::EnergyReport;
use crate::dem::equilibrium::{Criterion, Ratios};
use crate::dem::world::World;
use crate::dem::world::servo::Servo;
use crate::error::{Error, Result};
use crate::io::input::creep_scenario::{CreepScenario, WaveFloor};
use crate::io::output::creep::write_outputs;
use crate::io::output::simulate::Outputs;
use crate::io::output::vtu::{PvdWriter, rock_id_per_ball, write_balls_vtu};
use crate::monitor::RockDisplacement;
use crate::procedure::ucs::UcsResult;
use crate::specimen::genesis::Specimen;
use crate::specimen::genesis::TOP;
use glam::DVec3;
use progress::Reporter;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// One history row (one equilibrium).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct HistoryRow {
    /// PSC time, s.
    pub psc_time_s: f64,
    /// DEM step.
    pub step: u64,
    /// Stage: 0 for the instantaneous load, then 1, 2, ... for the creep stages, and
    /// one more for the post-failure stage.
    pub stage: usize,
    /// What the row belongs to: load, creep or post-failure.
    pub phase: Phase,
    /// Axial stress on the platens, Pa, compression positive.
    pub axial_stress_pa: f64,
    /// Axial strain, shortening positive (from the specimen's reference state).
    pub axial_strain: f64,
    /// Lateral strain, expansion positive.
    pub lateral_strain: f64,
    /// Volumetric strain `ε_a − 2 ε_lat`, compaction positive.
    pub volumetric_strain: f64,
    /// Tension cracks so far.
    pub cracks_tension: usize,
    /// Shear cracks so far.
    pub cracks_shear: usize,
    /// Cracks in cement-cement bonds outside the joint band.
    pub cracks_matrix: usize,
    /// Cracks in rock-cement bonds.
    pub cracks_interface: usize,
    /// Cracks in rock-rock bonds (bonded clusters).
    pub cracks_rock: usize,
    /// Cracks in cement-cement bonds inside the joint band (not in `cracks_matrix`).
    pub cracks_joint_band: usize,
    /// Slip of the rocks above the joint relative to those below, down the dip, m
    /// ([`crate::monitor::joint_kinematics`]).
    pub joint_slip_m: f64,
    /// Opening of the joint (relative centroid displacement along its normal), m.
    pub joint_opening_m: f64,
    /// Mean outward radial displacement of all rocks in the lower half, m.
    pub lower_rocks_radial_m: f64,
    /// Mean outward radial displacement of the lateral surface (gauge balls), m.
    pub surface_radial_m: f64,
    /// The energy ledger.
    pub energy: EnergyReport,
}

/// The part of the experiment a row belongs to.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// The instantaneous load.
    Load,
    /// Creep with corrosion (equilibria).
    Creep,
    /// After failure: corrosion frozen, platen under displacement control.
    PostFailure,
}

impl Phase {
    /// The label written in the CSV files.
    pub fn label(self) -> &'static str {
        match self {
            Phase::Load => "load",
            Phase::Creep => "creep",
            Phase::PostFailure => "post_failure",
        }
    }
}

/// A stage as run.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct StageRun {
    /// Axial stress, Pa.
    pub stress_pa: f64,
    /// PSC time at the start, s.
    pub start_s: f64,
    /// PSC time at the end, s.
    pub end_s: f64,
    /// How it ended.
    pub end: String,
}

/// summary.json.
#[derive(Clone, Debug, Serialize)]
pub struct CreepSummary {
    /// Crate version.
    pub version: String,
    /// `failed`, `no failure` (stages ended) or the error that stopped the run.
    pub status: String,
    /// Specimen type.
    pub specimen_type: String,
    /// Seed.
    pub seed: u64,
    /// FNV-1a hash of the scenario's canonical TOML and its resolved specimen
    /// description ([`cache::scenario_hash`]).
    pub scenario_hash: String,
    /// Time to failure in PSC time, s (none if it did not fail).
    pub failure_time_s: Option<f64>,
    /// Stage reached (1-based).
    pub stage_reached: usize,
    /// Stages as run.
    pub stages: Vec<StageRun>,
    /// Axial strain at the last equilibrium before failure (or at the end).
    pub axial_strain_at_end: f64,
    /// Lateral strain at the same point.
    pub lateral_strain_at_end: f64,
    /// Volumetric strain at the same point.
    pub volumetric_strain_at_end: f64,
    /// Axial strain at the end of loading.
    pub axial_strain_after_load: f64,
    /// Creep stages from the strain rate.
    pub creep_stages: CreepStages,
    /// UCS of the specimen, Pa.
    pub ucs_pa: f64,
    /// Monitored rocks and their displacement at the last equilibrium.
    pub monitored_rocks: Vec<RockDisplacement>,
    /// Mean outward lateral displacement of the monitored rocks, m.
    pub monitored_mean_lateral_m: f64,
    /// Mean axial displacement of the monitored rocks, m.
    pub monitored_mean_axial_m: f64,
    /// Tension and shear cracks at the end.
    pub cracks: (usize, usize),
    /// Balls.
    pub balls: usize,
    /// Bonds at the start of creep.
    pub bonds: usize,
    /// Corrosion steps.
    pub corrosion_steps: u64,
    /// DEM steps of loading and creep.
    pub dem_steps: u64,
    /// Strain rate of the load stage (platen speed limit over the height), 1/s.
    pub load_strain_rate_per_s: f64,
    /// Bonds broken during the load stage.
    pub bonds_broken_in_loading: usize,
    /// Failure-mode kinematics at the last equilibrium before failure.
    pub kinematics_at_last_equilibrium: Kinematics,
    /// Failure-mode kinematics at the end of the run (after the post-failure stage).
    pub kinematics_at_end: Kinematics,
    /// Cracks by place and by angle to the joint, per phase.
    pub crack_classes: CrackSummary,
    /// The post-failure stage, if one ran.
    pub post_failure: Option<post_failure::PostFailure>,
    /// The equilibria between corrosion steps: cycles and ratios reached.
    pub equilibrium: EquilibriumSummary,
    /// Wall time of the whole run, s (up to summary.json; the files follow), summed
    /// over its sittings.
    pub wall_time_s: f64,
    /// Command runs the creep run took: 1, or more when it was stopped and resumed
    /// from a checkpoint ([`checkpoint`]).
    pub sittings: u32,
    /// Source hashes of the builds that ran it (build.rs): one, unless a checkpoint
    /// was resumed by another build (`--resume-other-build`).
    pub builds: Vec<String>,
    /// Wall time per phase, s.
    pub phase_wall_times_s: PhaseTimes,
    /// Eq (2) and eq (7) fitted to the creep curve
    /// ([`crate::creep_law::record::fit_creep_record`]), with the reason for any fit that
    /// failed; none if fitting is switched off.
    pub fits: Option<crate::creep_law::record::CreepFitReport>,
}

/// Wall time per phase of a creep run, s (0 for a phase that did not run or was read
/// from the cache: a cached specimen or UCS costs only its reading).
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct PhaseTimes {
    /// Genesis (or reading the cached specimen).
    pub specimen: f64,
    /// The UCS test (or reading its cache).
    pub ucs: f64,
    /// The instantaneous load stage.
    pub load: f64,
    /// The creep stages to failure.
    pub creep: f64,
    /// The post-failure stage and its snapshots.
    pub post_failure: f64,
    /// The final snapshot and energy row, stage detection and the creep-law fits.
    pub fits: f64,
}

/// Everything a creep run produced (also written to its folder).
#[derive(Clone, Debug)]
pub struct CreepRun {
    /// The specimen it started from.
    pub specimen: Specimen,
    /// The UCS result.
    pub ucs: UcsResult,
    /// History rows, one per equilibrium.
    pub history: Vec<HistoryRow>,
    /// Rock displacements at each history row (same order), by ascending rock id.
    pub rocks: Vec<Vec<RockDisplacement>>,
    /// Every crack with its place and angle to the joint.
    pub crack_classes: Vec<monitoring::CrackClass>,
    /// Summary.
    pub summary: CreepSummary,
    /// The final state.
    pub world: World,
}

/// Run the creep experiment of `sc` into folder `out` (checkpointing every 10 min of
/// wall time, resuming from a checkpoint of the same scenario in `out`).
pub fn run_creep(sc: &CreepScenario, origin: &str, out: &Path) -> Result<CreepRun> {
    run_creep_controlled(sc, origin, out, &RunControl::default())
}

/// [`run_creep`] with its checkpoints and stop set by `control` ([`checkpoint`]).
pub fn run_creep_controlled(
    sc: &CreepScenario,
    origin: &str,
    out: &Path,
    control: &RunControl,
) -> Result<CreepRun> {
    let t0 = Instant::now();
    sc.validate(origin)?;
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let mut rep = Reporter::new(sc.output.progress);
    rep.line("creep: building the specimen (or reading it from the cache)");
    let mut times = PhaseTimes::default();
    let specimen = obtain_specimen(sc, origin, out)?;
    times.specimen = t0.elapsed().as_secs_f64();
    rep.line(&crate::io::output::specimen::summary_text(&specimen));
    rep.line("creep: measuring the UCS (or reading it from the cache)");
    let ucs = obtain_ucs(sc, &specimen, out)?;
    times.ucs = t0.elapsed().as_secs_f64() - times.specimen;
    run_creep_on(sc, origin, out, specimen, ucs, rep, t0, times, control)
}

/// Run the creep stages of `sc` on a given specimen and its UCS (for callers that
/// share one specimen between runs, such as tests). The specimen and UCS sections of
/// `sc` are not used.
pub fn run_creep_with(
    sc: &CreepScenario,
    origin: &str,
    out: &Path,
    specimen: Specimen,
    ucs: UcsResult,
) -> Result<CreepRun> {
    run_creep_with_controlled(sc, origin, out, specimen, ucs, &RunControl::default())
}

/// [`run_creep_with`] with its checkpoints and stop set by `control` ([`checkpoint`]).
pub fn run_creep_with_controlled(
    sc: &CreepScenario,
    origin: &str,
    out: &Path,
    specimen: Specimen,
    ucs: UcsResult,
    control: &RunControl,
) -> Result<CreepRun> {
    sc.validate(origin)?;
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let rep = Reporter::new(sc.output.progress);
    run_creep_on(
        sc,
        origin,
        out,
        specimen,
        ucs,
        rep,
        Instant::now(),
        PhaseTimes::default(),
        control,
    )
}

/// Where a run's rows, progress, snapshots and simulate-style outputs go.
struct Sinks<'a> {
    /// History rows and rock displacements.
    pub mon: monitoring::Monitor<'a>,
    /// Terminal progress.
    pub rep: Reporter,
    /// The snapshot index.
    pub pvd: PvdWriter,
    /// The snapshot folder.
    pub vtu_dir: PathBuf,
    /// energy.csv-style rows and cracks.csv.
    pub outputs: Outputs,
}

impl Sinks<'_> {
    /// Write a VTU snapshot `name` and index it at the current PSC time.
    pub fn snap(&mut self, w: &World, name: &str) -> Result<()> {
        let file = format!("{name}.vtu");
        write_balls_vtu(&self.vtu_dir.join(&file), w, Some(&rock_id_per_ball(w)))?;
        // Indexed relative to the .pvd's folder (ParaView resolves it there), so the
        // folder can move and a resumed run's index stays one index.
        self.pvd.add(w.psc_time, &Path::new("vtu").join(file))
    }
}

/// The stage stresses of `sc` in Pa (fractions of the UCS resolved); a stress at or
/// above the UCS is refused, naming the stage.
fn stage_stresses(sc: &CreepScenario, origin: &str, ucs: &UcsResult) -> Result<Vec<f64>> {
    let mut stresses = Vec::new();
    for (k, st) in sc.creep.stages.iter().enumerate() {
        let s = match (st.stress_pa, st.stress_fraction_of_ucs) {
            (Some(s), _) => s,
            (None, Some(f)) => f * ucs.peak_stress_pa,
            _ => unreachable!("validated"),
        };
        if s >= ucs.peak_stress_pa {
            return Err(Error::scenario(
                origin,
                format!("creep.stages[{k}].stress_pa"),
                format!(
                    "{s:e} Pa is at or above the specimen's UCS ({:e} Pa); accepted: a creep \
                     stress below the UCS",
                    ucs.peak_stress_pa
                ),
            ));
        }
        stresses.push(s);
    }
    Ok(stresses)
}

#[allow(clippy::too_many_arguments)]
fn run_creep_on(
    sc: &CreepScenario,
    origin: &str,
    out: &Path,
    specimen: Specimen,
    ucs: UcsResult,
    mut rep: Reporter,
    t0: Instant,
    mut times: PhaseTimes,
    control: &RunControl,
) -> Result<CreepRun> {
    rep.status = control.status.clone();
    rep.line(&format!(
        "creep: UCS {:.3} MPa, E {:.2} GPa",
        ucs.peak_stress_pa / 1e6,
        ucs.youngs_modulus_pa / 1e9
    ));
    let stresses = stage_stresses(sc, origin, &ucs)?;

    let hash = cache::scenario_hash(sc, origin);
    let ckpt_path = out.join(checkpoint::FILE);
    let (saved, ignored) = checkpoint::read(&ckpt_path, &hash, control.accept_other_build)?;
    if let Some(why) = ignored {
        rep.line(&format!(
            "creep: ignoring {} ({why}); starting afresh",
            ckpt_path.display()
        ));
    }
    let vtu_dir = out.join("vtu");
    std::fs::create_dir_all(&vtu_dir).map_err(|e| Error::io(&vtu_dir, e))?;
    let area = PI * specimen.spec.radius_m.powi(2);
    let fail_strain = sc.creep.failure_strain_factor * ucs.strain_at_peak;
    let (mut w, mut sinks, state, resume) = match saved {
        Some(saved) => resume_from(saved, &specimen, out, rep, vtu_dir, &ckpt_path)?,
        None => start_fresh(
            sc, &specimen, &ucs, &stresses, area, out, rep, vtu_dir, times,
        )?,
    };
    let (eq_floor, wave_cycles) = (state.eq_floor, state.wave_cycles);
    let after_load = state.loaded.after_load;
    let phase = Instant::now();
    let mut ckpt = checkpoint::Checkpointer {
        path: ckpt_path.clone(),
        control: control.clone(),
        hash: hash.clone(),
        last: Instant::now(),
        run: state.clone(),
        sitting_start: t0,
        creep_start: phase,
        stopped: false,
    };
    let loaded = state.loaded;
    times = state.times;
    let run = if loaded.status.is_empty() {
        stages::run_stages(
            sc,
            &mut w,
            &stresses,
            area,
            after_load,
            fail_strain,
            eq_floor,
            &mut sinks,
            resume,
            &mut ckpt,
        )?
    } else {
        stages::StagesRun {
            stage_runs: Vec::new(),
            failure_time: None,
            stage_reached: 0,
            corrosion_steps: 0,
            status: loaded.status.clone(),
            equilibria: Vec::new(),
        }
    };
    times.creep += phase.elapsed().as_secs_f64();
    let sittings = state.sittings;
    let builds = state.builds.clone();
    let phase = Instant::now();
    // The last creep row: a failed run's last creep row is the lost equilibrium.
    let creep_rows_end = sinks.mon.history.len();
    let post = if run.failure_time.is_some() && sc.creep.post_failure_strain > 0.0 {
        sinks.snap(&w, "failure")?;
        Some(post_failure::post_failure_stage(
            sc,
            &specimen,
            &mut w,
            run.stage_reached + 1,
            &mut sinks,
        )?)
    } else {
        None
    };
    times.post_failure = phase.elapsed().as_secs_f64();
    let phase = Instant::now();
    sinks.snap(&w, "final")?;
    sinks.outputs.write(&w, &w.energy())?;
    sinks.outputs.flush()?;
    sinks.rep.finish();
    let mon = sinks.mon;

    // The last equilibrium before failure: a failed run's last row is the lost one.
    let failure_time = run.failure_time;
    let last_eq = if failure_time.is_some() && creep_rows_end >= 2 {
        creep_rows_end - 2
    } else {
        creep_rows_end - 1
    };
    let monitored = monitoring::choose_monitored(sc, &specimen, &mon.rocks[last_eq]);
    // Up to the last equilibrium: the lost one is not a point of the creep curve.
    let creep_rows: Vec<&HistoryRow> = mon.history[..=last_eq]
        .iter()
        .filter(|r| r.phase == Phase::Creep)
        .collect();
    let stages_found = detect_stages(&creep_rows, after_load);
    let fits = if sc.output.fit_creep_laws {
        let f = fits::fit_laws(&creep_rows, &run.stage_runs, &stages_found);
        for law in &f.laws {
            if let Some(w) = &law.whole {
                sinks.rep.line(&format!(
                    "creep: {} fitted to the creep curve: R² {:.4}, RMSE {:.3e}, AIC {:.1}",
                    law.label, w.r2, w.rmse, w.aic
                ));
            }
        }
        for m in f.failures() {
            sinks.rep.line(&format!("creep: {m}"));
        }
        if let Some(v) = &f.accelerating_verdict {
            sinks.rep.line(&format!("creep: {v}"));
        }
        Some(f)
    } else {
        None
    };
    let row = &mon.history[last_eq];
    let n_mon = monitored.len().max(1) as f64;
    let summary = CreepSummary {
        version: env!("CARGO_PKG_VERSION").into(),
        status: run.status,
        specimen_type: specimen.spec.specimen_type.label().into(),
        seed: specimen.spec.seed,
        scenario_hash: hash,
        failure_time_s: failure_time,
        stage_reached: run.stage_reached,
        stages: run.stage_runs,
        axial_strain_at_end: row.axial_strain,
        lateral_strain_at_end: row.lateral_strain,
        volumetric_strain_at_end: row.volumetric_strain,
        axial_strain_after_load: after_load,
        creep_stages: stages_found,
        ucs_pa: ucs.peak_stress_pa,
        monitored_mean_lateral_m: monitored.iter().map(|r| r.lateral).sum::<f64>() / n_mon,
        monitored_mean_axial_m: monitored.iter().map(|r| r.axial).sum::<f64>() / n_mon,
        monitored_rocks: monitored,
        cracks: w.crack_counts(),
        balls: w.balls.len(),
        bonds: loaded.bonds_at_start,
        corrosion_steps: run.corrosion_steps,
        dem_steps: w.step - loaded.load_start,
        load_strain_rate_per_s: load::platen_speed(sc, specimen.height_ref_m)
            / specimen.height_ref_m,
        bonds_broken_in_loading: loaded.bonds_broken,
        post_failure: post,
        kinematics_at_last_equilibrium: Kinematics::of(&mon.history[last_eq], "last equilibrium"),
        kinematics_at_end: Kinematics::of(mon.history.last().expect("rows"), "end of the run"),
        crack_classes: CrackSummary::of(&mon.crack_classes),
        equilibrium: EquilibriumSummary::of(sc, &run.equilibria, eq_floor, wave_cycles),
        wall_time_s: state.wall_s + t0.elapsed().as_secs_f64(),
        sittings,
        builds,
        phase_wall_times_s: PhaseTimes {
            fits: phase.elapsed().as_secs_f64(),
            ..times
        },
        fits,
    };
    let run = CreepRun {
        specimen: specimen.clone(),
        ucs,
        history: mon.history,
        rocks: mon.rocks,
        crack_classes: mon.crack_classes,
        summary,
        world: w,
    };
    write_outputs(&run, sc, out)?;
    // The run is complete: its checkpoint is spent.
    match std::fs::remove_file(&ckpt_path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            return Err(Error::io(&ckpt_path, e));
        }
        _ => {}
    }
    Ok(run)
}

/// A run's world, sinks, run state and, when resumed, the stage and PSC loops' states.
type Started<'a> = (
    World,
    Sinks<'a>,
    checkpoint::RunState,
    Option<(checkpoint::StagesState, crate::dem::corrosion::PscState)>,
);

/// Resume: the world, rows and loop states as the checkpoint `saved` left them.
fn resume_from<'a>(
    saved: checkpoint::Saved,
    specimen: &'a Specimen,
    out: &Path,
    rep: Reporter,
    vtu_dir: PathBuf,
    ckpt_path: &Path,
) -> Result<Started<'a>> {
    let w = saved.world;
    let mut mon = monitoring::Monitor::new(specimen, &w);
    mon.restore(saved.monitor);
    let mut outputs = Outputs::create(out, false, false, false)?;
    // cracks.csv again up to the checkpoint (the rows are the world's cracks).
    outputs.write(&w, &w.energy())?;
    let mut sinks = Sinks {
        mon,
        rep,
        pvd: PvdWriter::resume(out.join("creep.pvd"), saved.pvd)?,
        vtu_dir,
        outputs,
    };
    let mut run = saved.run;
    run.sittings += 1;
    if run.builds.last().map(String::as_str) != Some(checkpoint::source_hash()) {
        run.builds.push(checkpoint::source_hash().into());
    }
    sinks.rep.line(&format!(
        "creep: resuming from {} (sitting {}, PSC time {:.4e} s, {:.0} s of wall \
         time before)",
        ckpt_path.display(),
        run.sittings,
        w.psc_time,
        run.wall_s
    ));
    Ok((w, sinks, run, Some((saved.stages, saved.psc))))
}

/// A fresh start: the creep world from the specimen, then the instantaneous load stage
/// and the equilibrium floor the stage loop will use.
#[allow(clippy::too_many_arguments)]
fn start_fresh<'a>(
    sc: &CreepScenario,
    specimen: &'a Specimen,
    ucs: &UcsResult,
    stresses: &[f64],
    area: f64,
    out: &Path,
    rep: Reporter,
    vtu_dir: PathBuf,
    mut times: PhaseTimes,
) -> Result<Started<'a>> {
    let mut w = specimen.world.clone();
    w.settings.damping = sc.creep.damping;
    for wall in &mut w.walls {
        wall.velocity = DVec3::ZERO;
    }
    if let Some(mu) = sc.creep.platen_friction {
        // Sensitivity option: the platens' friction (shear stiffness on when > 0).
        let m = &mut w.materials[crate::specimen::genesis::PLATEN as usize];
        m.friction = mu;
        if let crate::dem::world::material::Stiffness::EffectiveModulus { kratio, .. } =
            &mut m.stiffness
        {
            *kratio = if mu > 0.0 { 1.0 } else { 0.0 };
        }
    }
    w.servos.clear();
    w.servos.push(Servo::new(
        TOP as u32,
        stresses[0] * area,
        load::platen_speed(sc, specimen.height_ref_m),
    ));
    w.prepare()?;
    let mut sinks = Sinks {
        mon: monitoring::Monitor::new(specimen, &w),
        rep,
        pvd: PvdWriter::create(out.join("creep.pvd"))?,
        vtu_dir,
        outputs: Outputs::create(out, false, false, false)?,
    };
    let phase = Instant::now();
    let loaded = load::load_stage(sc, &mut w, stresses[0], area, &mut sinks)?;
    times.load = phase.elapsed().as_secs_f64();
    let mut wave_cycles = 0.0;
    // (cycles before an equilibrium's first check, cycles it runs after a break)
    let mut eq_floor = (sc.creep.psc.min_eq_steps, 0);
    if loaded.status.is_empty() {
        if sc.creep.psc.density_scaling {
            // As run_psc_until will (idempotent): the crossing time needs the
            // inertial masses it cycles with.
            w.apply_density_scaling()?;
        }
        wave_cycles = wave_crossing_cycles(&w, specimen, ucs.youngs_modulus_pa);
        let crossing = libm::ceil(sc.creep.eq_min_wave_crossings * wave_cycles) as u64;
        eq_floor = match sc.creep.eq_wave_floor {
            WaveFloor::Every => (eq_floor.0.max(crossing), 0),
            WaveFloor::AfterCrack => (eq_floor.0, crossing),
        };
    }
    let state = checkpoint::RunState {
        loaded,
        eq_floor,
        wave_cycles,
        times,
        wall_s: 0.0,
        sittings: 1,
        builds: vec![checkpoint::source_hash().into()],
    };
    Ok((w, sinks, state, None))
}

/// The equilibria of a run (summary.json): criterion, cycles per equilibrium and the
/// ratios reached.
#[derive(Clone, Debug, Default, Serialize)]
pub struct EquilibriumSummary {
    /// The criterion and its limits.
    pub criterion: Criterion,
    /// Limit of the average ratio.
    pub average_limit: f64,
    /// Limit of the maximum ratio.
    pub maximum_limit: f64,
    /// Cycles before the first check: under `eq_wave_floor = "every"` the larger of
    /// `psc.min_eq_steps` and the wave-crossing minimum, under `"after_crack"`
    /// `psc.min_eq_steps`.
    pub min_cycles: u64,
    /// One stress-wave crossing of the specimen, in cycles.
    pub wave_crossing_cycles: f64,
    /// Which equilibria run the wave-crossing minimum (`creep.eq_wave_floor`).
    pub wave_floor: WaveFloor,
    /// Cycles an equilibrium runs after a bond breaks before it can pass (0: none;
    /// the wave-crossing minimum under `eq_wave_floor = "after_crack"`).
    pub settle_after_crack_cycles: u64,
    /// Cap: no equilibrium within it is failure.
    pub max_cycles: u64,
    /// Equilibria reached.
    pub count: usize,
    /// Cycles per equilibrium: smallest, median, largest.
    pub cycles_min: u64,
    /// Median cycles per equilibrium.
    pub cycles_median: u64,
    /// Largest cycles per equilibrium.
    pub cycles_max: u64,
    /// Equilibria that passed at the first check.
    pub at_first_check: usize,
    /// Average ratio reached: median and largest over the equilibria.
    pub average_ratio_median: f64,
    /// Largest average ratio reached.
    pub average_ratio_max: f64,
    /// Maximum ratio reached: median and largest over the equilibria.
    pub maximum_ratio_median: f64,
    /// Largest maximum ratio reached.
    pub maximum_ratio_max: f64,
}

impl EquilibriumSummary {
    fn of(
        sc: &CreepScenario,
        eq: &[(u64, Ratios)],
        (min_cycles, settle): (u64, u64),
        wave: f64,
    ) -> Self {
        let p = &sc.creep.psc;
        let mut s = EquilibriumSummary {
            criterion: p.criterion,
            average_limit: p.ratio_limit,
            maximum_limit: p.max_ratio_limit,
            min_cycles,
            wave_crossing_cycles: wave,
            wave_floor: sc.creep.eq_wave_floor,
            settle_after_crack_cycles: settle,
            max_cycles: p.max_eq_steps,
            count: eq.len(),
            ..Default::default()
        };
        if eq.is_empty() {
            return s;
        }
        let mut c: Vec<u64> = eq.iter().map(|e| e.0).collect();
        c.sort_unstable();
        let med = |v: &[f64]| v[v.len() / 2];
        let mut a: Vec<f64> = eq.iter().map(|e| e.1.average).collect();
        let mut m: Vec<f64> = eq.iter().map(|e| e.1.maximum).collect();
        a.sort_by(f64::total_cmp);
        m.sort_by(f64::total_cmp);
        s.cycles_min = c[0];
        s.cycles_median = c[c.len() / 2];
        s.cycles_max = c[c.len() - 1];
        s.at_first_check = c.iter().filter(|&&x| x <= min_cycles).count();
        s.average_ratio_median = med(&a);
        s.average_ratio_max = a[a.len() - 1];
        s.maximum_ratio_median = med(&m);
        s.maximum_ratio_max = m[m.len() - 1];
        s
    }
}

/// One stress-wave crossing of the specimen in cycles: `H / c / Δt` with the P-wave
/// speed of a bar `c = sqrt(E/ρ)` (E the specimen's UCS modulus, ρ its inertial
/// density: the inertial masses of its free bodies, after any density scaling, over
/// `π R² H`). A disturbance, such as a broken bond's released load, needs this long to
/// reach the platens; an equilibrium declared sooner has not felt it.
pub fn wave_crossing_cycles(w: &World, specimen: &Specimen, youngs_modulus_pa: f64) -> f64 {
    let b = &w.balls;
    let mut m = 0.0;
    for i in 0..b.len() {
        if b.body[i] == crate::dem::world::ball::NO_BODY {
            m += b.mass[i] * b.mass_scale[i];
        }
    }
    for c in &w.clumps {
        m += c.mass * c.mass_scale;
    }
    let h = specimen.height_ref_m;
    let rho = m / (PI * specimen.spec.radius_m.powi(2) * h);
    if !(rho > 0.0 && youngs_modulus_pa > 0.0 && w.dt > 0.0) {
        return 0.0;
    }
    h / (youngs_modulus_pa / rho).sqrt() / w.dt
}

/// The failure-mode kinematics of one row (summary.json): the relative movement of the
/// rock groups on either side of the joint, and two measures that do not depend on
/// which rocks moved most.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Kinematics {
    /// Which row.
    pub at: String,
    /// Axial strain there.
    pub axial_strain: f64,
    /// Slip of the upper group down the joint's dip relative to the lower, m.
    pub slip_m: f64,
    /// Opening along the joint normal, m.
    pub opening_m: f64,
    /// `opening / slip` (none when there is no slip).
    pub opening_over_slip: Option<f64>,
    /// Dilatancy angle `atan2(opening, |slip|)`, degrees.
    pub dilatancy_angle_deg: f64,
    /// `slip`, `opening` or `closing`, by [`Kinematics::RULE`].
    pub mode: String,
    /// The classification rule.
    pub rule: String,
    /// Mean outward radial displacement of all lower-half rocks, m.
    pub lower_rocks_radial_m: f64,
    /// Mean outward radial displacement of the lateral surface, m.
    pub surface_radial_m: f64,
}

impl Kinematics {
    /// The rule that names the failure mode.
    pub const RULE: &str = "slip if |slip| >= |opening| (|dilatancy angle| <= 45 deg), else \
                            opening if the joint opens, closing if it closes";

    fn of(r: &HistoryRow, at: &str) -> Self {
        let k = crate::monitor::JointKinematics {
            relative: glam::DVec3::ZERO,
            slip: r.joint_slip_m,
            opening: r.joint_opening_m,
        };
        Kinematics {
            at: at.into(),
            axial_strain: r.axial_strain,
            slip_m: k.slip,
            opening_m: k.opening,
            opening_over_slip: (k.slip != 0.0).then(|| k.opening / k.slip),
            dilatancy_angle_deg: k.dilatancy_angle_deg(),
            mode: k.mode().into(),
            rule: Self::RULE.into(),
            lower_rocks_radial_m: r.lower_rocks_radial_m,
            surface_radial_m: r.surface_radial_m,
        }
    }
}

/// Crack counts of one phase by place and by the angle of the crack plane to the joint.
#[derive(Clone, Debug, Default, Serialize)]
pub struct CrackCounts {
    /// Cracks in the joint band.
    pub joint_band: usize,
    /// At a rock-matrix interface.
    pub interface: usize,
    /// In the matrix elsewhere.
    pub matrix: usize,
    /// Inside a clustered rock.
    pub rock: usize,
    /// Counts by the angle of the crack plane to the joint in 15° bins: 0-15, ..., 75-90.
    pub angle_bins_15deg: [usize; 6],
    /// Mean angle of the crack plane to the joint, degrees.
    pub mean_angle_deg: Option<f64>,
}

/// Crack classes of a run per phase (summary.json).
#[derive(Clone, Debug, Default, Serialize)]
pub struct CrackSummary {
    /// During loading.
    pub load: CrackCounts,
    /// During creep.
    pub creep: CrackCounts,
    /// During the post-failure stage.
    pub post_failure: CrackCounts,
}

impl CrackSummary {
    fn of(cracks: &[monitoring::CrackClass]) -> Self {
        use crate::monitor::CrackPlace;
        let mut s = CrackSummary::default();
        let mut sums = [0.0f64; 3];
        for c in cracks {
            let (k, t) = match c.phase {
                Phase::Load => (0, &mut s.load),
                Phase::Creep => (1, &mut s.creep),
                Phase::PostFailure => (2, &mut s.post_failure),
            };
            match c.place {
                CrackPlace::JointBand => t.joint_band += 1,
                CrackPlace::Interface => t.interface += 1,
                CrackPlace::Matrix => t.matrix += 1,
                CrackPlace::Rock => t.rock += 1,
            }
            t.angle_bins_15deg[((c.angle_to_joint_deg / 15.0) as usize).min(5)] += 1;
            sums[k] += c.angle_to_joint_deg;
        }
        for (k, t) in [&mut s.load, &mut s.creep, &mut s.post_failure]
            .into_iter()
            .enumerate()
        {
            let n = t.joint_band + t.interface + t.matrix + t.rock;
            t.mean_angle_deg = (n > 0).then(|| sums[k] / n as f64);
        }
        s
    }
}
