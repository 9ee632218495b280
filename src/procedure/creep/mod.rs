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
pub use detect::detect_stages;

use crate::dem::equilibrium::Ratios;
use crate::dem::world::World;
use crate::dem::world::servo::Servo;
use crate::error::{Error, Result};
use crate::io::input::creep_scenario::{CreepScenario, WaveFloor};
use crate::io::output::creep::write_outputs;
use crate::io::output::simulate::Outputs;
use crate::io::output::vtu::{PvdWriter, rock_id_per_ball, write_balls_vtu};
use crate::results::creep::{
    CrackSummary, CreepRun, CreepSummary, EquilibriumSummary, HistoryRow, Kinematics, Phase,
    PhaseTimes,
};
use crate::results::ucs::UcsResult;
use crate::specimen::genesis::Specimen;
use crate::specimen::genesis::TOP;
use glam::DVec3;
use progress::Reporter;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// One creep run: the one entry point of the creep experiment.
///
/// A job names its scenario (`origin` names the scenario's source in errors) and its
/// output folder; by default it builds the specimen and measures its UCS (or reads both
/// from the folder's cache, [`cache`]), checkpoints every 10 min of wall time and
/// resumes from a checkpoint of the same scenario in the folder ([`checkpoint`]).
/// [`CreepJob::on`] gives it a specimen and its UCS instead (callers that share one
/// specimen between runs: studies, calibrations, tests; the scenario's specimen and UCS
/// sections are then not used), [`CreepJob::control`] its checkpoint interval, stop
/// deadline and status slot.
///
/// ```no_run
/// # use backfill_creep::procedure::creep::CreepJob;
/// # use backfill_creep::io::input::creep_scenario::{parse, DEFAULT_SCENARIO};
/// let sc = parse(DEFAULT_SCENARIO, "default.toml")?;
/// let run = CreepJob::new(&sc, "default.toml", "out/creep".as_ref()).run()?;
/// println!("{}", run.summary.status);
/// # Ok::<(), backfill_creep::Error>(())
/// ```
#[derive(Clone, Debug)]
pub struct CreepJob<'a> {
    sc: &'a CreepScenario,
    origin: &'a str,
    out: &'a Path,
    given: Option<(Specimen, UcsResult)>,
    control: RunControl,
}

impl<'a> CreepJob<'a> {
    /// The creep experiment of `sc` (from `origin`) into folder `out`.
    pub fn new(sc: &'a CreepScenario, origin: &'a str, out: &'a Path) -> Self {
        CreepJob {
            sc,
            origin,
            out,
            given: None,
            control: RunControl::default(),
        }
    }

    /// Run on `specimen` with its UCS `ucs` instead of building them.
    pub fn on(mut self, specimen: Specimen, ucs: UcsResult) -> Self {
        self.given = Some((specimen, ucs));
        self
    }

    /// Checkpoints, stop and status as `control` sets them.
    pub fn control(mut self, control: RunControl) -> Self {
        self.control = control;
        self
    }

    /// Run it: the specimen and UCS (unless given), the load, the creep stages to
    /// failure, the post-failure stage, the fits and every output.
    pub fn run(self) -> Result<CreepRun> {
        let t0 = Instant::now();
        let (sc, origin, out) = (self.sc, self.origin, self.out);
        sc.validate(origin)?;
        std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
        let mut rep = Reporter::new(sc.output.progress);
        let mut times = PhaseTimes::default();
        let (specimen, ucs) = match self.given {
            Some(given) => given,
            None => {
                rep.line("creep: building the specimen (or reading it from the cache)");
                let specimen = obtain_specimen(sc, origin, out)?;
                times.specimen = t0.elapsed().as_secs_f64();
                rep.line(&crate::io::output::specimen::summary_text(&specimen));
                rep.line("creep: measuring the UCS (or reading it from the cache)");
                let ucs = obtain_ucs(sc, &specimen, out)?;
                times.ucs = t0.elapsed().as_secs_f64() - times.specimen;
                (specimen, ucs)
            }
        };
        let job = Job {
            sc,
            origin,
            out,
            specimen: &specimen,
            control: &self.control,
            t0,
        };
        job.run(&ucs, rep, times)
    }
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

/// A creep run under way: what every phase reads.
struct Job<'j> {
    sc: &'j CreepScenario,
    origin: &'j str,
    out: &'j Path,
    specimen: &'j Specimen,
    control: &'j RunControl,
    /// The start of this sitting.
    t0: Instant,
}

/// A run after its start or resume: the world, the sinks, the run state, the loop
/// states to resume, and what the stages need.
struct Begun<'j> {
    w: World,
    sinks: Sinks<'j>,
    state: checkpoint::RunState,
    resume: Option<(checkpoint::StagesState, crate::dem::corrosion::PscState)>,
    stresses: Vec<f64>,
    hash: String,
    ckpt_path: PathBuf,
    area: f64,
    fail_strain: f64,
}

impl<'j> Job<'j> {
    /// Run the load, the creep stages, the post-failure stage and the fits, write the
    /// outputs and remove the spent checkpoint.
    fn run(&self, ucs: &UcsResult, rep: Reporter, times: PhaseTimes) -> Result<CreepRun> {
        let mut b = self.begin(ucs, rep, times)?;
        let phase = Instant::now();
        let run = self.creep(&mut b, phase)?;
        let mut times = b.state.times;
        times.creep += phase.elapsed().as_secs_f64();
        let phase = Instant::now();
        // The last creep row: a failed run's last creep row is the lost equilibrium.
        let creep_rows_end = b.sinks.mon.history.len();
        let post = if run.failure_time.is_some() && self.sc.creep.post_failure_strain > 0.0 {
            b.sinks.snap(&b.w, "failure")?;
            Some(post_failure::post_failure_stage(
                self.sc,
                self.specimen,
                &mut b.w,
                run.stage_reached + 1,
                &mut b.sinks,
            )?)
        } else {
            None
        };
        times.post_failure = phase.elapsed().as_secs_f64();
        let phase = Instant::now();
        b.sinks.snap(&b.w, "final")?;
        b.sinks.outputs.write(&b.w, &b.w.energy())?;
        b.sinks.outputs.flush()?;
        b.sinks.rep.finish();
        let ckpt_path = b.ckpt_path.clone();
        let run = self.finish(ucs, b, run, post, creep_rows_end, (times, phase))?;
        write_outputs(&run, self.sc, self.out)?;
        // The run is complete: its checkpoint is spent.
        match std::fs::remove_file(&ckpt_path) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                return Err(Error::io(&ckpt_path, e));
            }
            _ => {}
        }
        Ok(run)
    }

    /// The stage stresses, the checkpoint read (or ignored, with its reason), then a
    /// resume from it or a fresh start through the load stage.
    fn begin(&self, ucs: &UcsResult, mut rep: Reporter, times: PhaseTimes) -> Result<Begun<'j>> {
        let (sc, out) = (self.sc, self.out);
        rep.status = self.control.status.clone();
        rep.line(&format!(
            "creep: UCS {:.3} MPa, E {:.2} GPa",
            ucs.peak_stress_pa / 1e6,
            ucs.youngs_modulus_pa / 1e9
        ));
        let stresses = stage_stresses(sc, self.origin, ucs)?;
        let hash = cache::scenario_hash(sc, self.origin);
        let ckpt_path = out.join(checkpoint::FILE);
        let (saved, ignored) =
            checkpoint::read(&ckpt_path, &hash, self.control.accept_other_build)?;
        if let Some(why) = ignored {
            rep.line(&format!(
                "creep: ignoring {} ({why}); starting afresh",
                ckpt_path.display()
            ));
        }
        let vtu_dir = out.join("vtu");
        std::fs::create_dir_all(&vtu_dir).map_err(|e| Error::io(&vtu_dir, e))?;
        let area = PI * self.specimen.spec.radius_m.powi(2);
        let fail_strain = sc.creep.failure_strain_factor * ucs.strain_at_peak;
        let (w, sinks, state, resume) = match saved {
            Some(saved) => resume_from(saved, self.specimen, out, rep, vtu_dir, &ckpt_path)?,
            None => {
                let sinks = Fresh {
                    rep,
                    vtu_dir,
                    times,
                };
                start_fresh(sc, self.specimen, ucs, &stresses, area, out, sinks)?
            }
        };
        Ok(Begun {
            w,
            sinks,
            state,
            resume,
            stresses,
            hash,
            ckpt_path,
            area,
            fail_strain,
        })
    }

    /// The creep stages (none if loading failed), checkpointed from `creep_start` on.
    fn creep(&self, b: &mut Begun<'j>, creep_start: Instant) -> Result<stages::StagesRun> {
        let mut ckpt = checkpoint::Checkpointer {
            path: b.ckpt_path.clone(),
            control: self.control.clone(),
            hash: b.hash.clone(),
            last: Instant::now(),
            run: b.state.clone(),
            sitting_start: self.t0,
            creep_start,
            stopped: false,
        };
        let loaded = &b.state.loaded;
        if loaded.status.is_some() {
            return Ok(stages::StagesRun {
                stage_runs: Vec::new(),
                failure_time: None,
                stage_reached: 0,
                corrosion_steps: 0,
                status: loaded.status.clone().expect("loading failed"),
                equilibria: Vec::new(),
            });
        }
        let plan = stages::StagePlan {
            sc: self.sc,
            stresses: &b.stresses,
            area: b.area,
            after_load: loaded.after_load,
            fail_strain: b.fail_strain,
            eq_floor: b.state.eq_floor,
        };
        stages::run_stages(&plan, &mut b.w, &mut b.sinks, b.resume.take(), &mut ckpt)
    }

    /// After the run: the monitored rocks, the creep stages and fits up to the last
    /// equilibrium, and the run's record with summary.json's content. `times` and the
    /// start of this last phase give the wall times.
    ///
    /// Over 80 lines because it is summary.json's one struct literal: every field of the
    /// summary is filled here, in the file's order, so that what summary.json holds is
    /// read in one place.
    fn finish(
        &self,
        ucs: &UcsResult,
        b: Begun<'j>,
        run: stages::StagesRun,
        post: Option<crate::results::creep::PostFailure>,
        creep_rows_end: usize,
        (times, phase): (PhaseTimes, Instant),
    ) -> Result<CreepRun> {
        let (sc, specimen) = (self.sc, self.specimen);
        let mut sinks = b.sinks;
        let after_load = b.state.loaded.after_load;
        let an = self.analyse(&sinks.mon, &run, creep_rows_end, after_load, &mut sinks.rep);
        let Analysis {
            last_eq,
            monitored,
            stages_found,
            fits,
        } = an;
        let mon = sinks.mon;
        let failure_time = run.failure_time;
        let w = b.w;
        let row = &mon.history[last_eq];
        let n_mon = monitored.len().max(1) as f64;
        let loaded = &b.state.loaded;
        let summary = CreepSummary {
            version: env!("CARGO_PKG_VERSION").into(),
            status: run.status,
            specimen_type: specimen.spec.specimen_type.label().into(),
            seed: specimen.spec.seed,
            scenario_hash: b.hash,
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
            kinematics_after_load: mon
                .history
                .iter()
                .rfind(|r| r.phase == Phase::Load)
                .map(|r| Kinematics::of(r, "end of loading")),
            kinematics_at_last_equilibrium: Kinematics::of(
                &mon.history[last_eq],
                "last equilibrium",
            ),
            kinematics_at_end: Kinematics::of(mon.history.last().expect("rows"), "end of the run"),
            crack_classes: CrackSummary::of(&mon.crack_classes),
            equilibrium: EquilibriumSummary {
                implicit: (!sc.creep.equilibrium.is_explicit()).then_some(w.implicit_counts),
                ..EquilibriumSummary::of(sc, &run.equilibria, b.state.eq_floor, b.state.wave_cycles)
            },
            wall_time_s: b.state.wall_s + self.t0.elapsed().as_secs_f64(),
            sittings: b.state.sittings,
            builds: b.state.builds,
            phase_wall_times_s: PhaseTimes {
                fits: phase.elapsed().as_secs_f64(),
                ..times
            },
            fits,
        };
        Ok(CreepRun {
            specimen: specimen.clone(),
            ucs: ucs.clone(),
            history: mon.history,
            rocks: mon.rocks,
            crack_classes: mon.crack_classes,
            summary,
            world: w,
        })
    }
}

/// What the end of a run reads off its rows: the last equilibrium before failure, the
/// monitored rocks there, the creep stages and the fits.
struct Analysis {
    last_eq: usize,
    monitored: Vec<crate::monitor::RockDisplacement>,
    stages_found: crate::results::creep::CreepStages,
    fits: Option<crate::creep_law::record::CreepFitReport>,
}

impl Job<'_> {
    /// [`Analysis`] of the rows `mon` of `run` (creep rows end at `creep_rows_end`;
    /// `after_load` the axial strain at the end of loading), the fits reported on `rep`.
    fn analyse(
        &self,
        mon: &monitoring::Monitor,
        run: &stages::StagesRun,
        creep_rows_end: usize,
        after_load: f64,
        rep: &mut Reporter,
    ) -> Analysis {
        let sc = self.sc;
        // The last equilibrium before failure: a failed run's last row is the lost one.
        let last_eq = if run.failure_time.is_some() && creep_rows_end >= 2 {
            creep_rows_end - 2
        } else {
            creep_rows_end - 1
        };
        let monitored = monitoring::choose_monitored(sc, self.specimen, &mon.rocks[last_eq]);
        // Up to the last equilibrium: the lost one is not a point of the creep curve.
        let creep_rows: Vec<&HistoryRow> = mon.history[..=last_eq]
            .iter()
            .filter(|r| r.phase == Phase::Creep)
            .collect();
        let stages_found = detect_stages(&creep_rows, after_load);
        let fits = if sc.output.fit_creep_laws {
            let f = fits::fit_laws(&creep_rows, &run.stage_runs, &stages_found);
            report_fits(rep, &f);
            Some(f)
        } else {
            None
        };
        Analysis {
            last_eq,
            monitored,
            stages_found,
            fits,
        }
    }
}

/// Report the fits of the creep curve on the terminal: each law's whole-curve R², RMSE
/// and AIC, every fit that failed, and the verdict over the accelerating stage.
fn report_fits(rep: &mut Reporter, f: &crate::creep_law::record::CreepFitReport) {
    for law in &f.laws {
        if let Some(w) = &law.whole {
            rep.line(&format!(
                "creep: {} fitted to the creep curve: R² {:.4}, RMSE {:.3e}, AIC {:.1}",
                law.label, w.r2, w.rmse, w.aic
            ));
        }
    }
    for m in f.failures() {
        rep.line(&format!("creep: {m}"));
    }
    if let Some(v) = &f.accelerating_verdict {
        rep.line(&format!("creep: {v}"));
    }
}

/// What a fresh start is handed: the terminal, the snapshot folder and the wall times
/// of the phases before it.
struct Fresh {
    rep: Reporter,
    vtu_dir: PathBuf,
    times: PhaseTimes,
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
    let mut w = saved.world;
    if let Some(f) = &saved.implicit_factor {
        w.restore_implicit_factor(f)?;
    }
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
fn start_fresh<'a>(
    sc: &CreepScenario,
    specimen: &'a Specimen,
    ucs: &UcsResult,
    stresses: &[f64],
    area: f64,
    out: &Path,
    fresh: Fresh,
) -> Result<Started<'a>> {
    let Fresh {
        rep,
        vtu_dir,
        mut times,
    } = fresh;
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
    if loaded.status.is_none() {
        if sc.creep.psc.density_scaling {
            // As run_psc_until will (idempotent): the crossing time needs the
            // inertial masses it cycles with.
            w.apply_density_scaling()?;
        }
        wave_cycles = wave_crossing_cycles(&w, specimen, ucs.youngs_modulus_pa);
        let crossing = libm::ceil(sc.creep.eq_min_wave_crossings * wave_cycles) as u64;
        // Under the implicit equilibrium only the cycling after a break needs the
        // wave's crossing (the solve has no wave).
        let floor = if sc.creep.equilibrium.is_explicit() {
            sc.creep.eq_wave_floor
        } else {
            WaveFloor::AfterCrack
        };
        eq_floor = match floor {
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
