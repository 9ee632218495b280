//! The creep stage loop: for each stage the servo target is set and
//! [`crate::dem::corrosion::run_psc_from`] runs until the stage's end in PSC time (corrosion steps clipped at
//! the boundary) or failure; a stage in which no bond is above σ_a (static-fatigue
//! limit) jumps to its end. Failure is a lost equilibrium (PSC's rule) or an axial
//! strain beyond `failure_strain_factor` times the strain at the UCS peak. A row is
//! recorded at every equilibrium; VTU snapshots are taken at 1/(n+1), 2/(n+1), ... of
//! the creep strain to that guard.

use super::Sinks;
use super::checkpoint::{Checkpointer, StagesState};
use crate::dem::corrosion::{Equilibrium, PscEnd, PscOutcome, PscSettings, PscState, run_psc_from};
use crate::dem::equilibrium::Ratios;
use crate::dem::implicit::ImplicitSettings;
use crate::dem::world::World;
use crate::error::{Error, Result};
use crate::io::input::creep_scenario::CreepScenario;
use crate::results::creep::{Phase, RunStatus, StageRun};

/// What the stage loop produced.
pub(super) struct StagesRun {
    /// The stages as run.
    pub stage_runs: Vec<StageRun>,
    /// PSC time of failure, if it failed.
    pub failure_time: Option<f64>,
    /// Stage reached (1-based).
    pub stage_reached: usize,
    /// Corrosion steps taken.
    pub corrosion_steps: u64,
    /// How the run ended.
    pub status: RunStatus,
    /// Every equilibrium reached: cycles and ratios.
    pub equilibria: Vec<(u64, Ratios)>,
}

/// The fixed inputs of the stage loop: the stage stresses `stresses` (Pa) over the
/// platen area `area` (m²), the axial strain `after_load` at the end of loading,
/// `fail_strain` the axial-strain guard and `eq_floor` = `(min_eq_steps,
/// settle_after_crack)`, the cycles before an equilibrium's first check and those it
/// must run after a bond breaks ([`crate::dem::corrosion::PscSettings`]).
pub(super) struct StagePlan<'a> {
    /// The creep scenario.
    pub sc: &'a CreepScenario,
    /// Stage stresses, Pa.
    pub stresses: &'a [f64],
    /// Platen area, m².
    pub area: f64,
    /// Axial strain at the end of loading.
    pub after_load: f64,
    /// The axial-strain guard.
    pub fail_strain: f64,
    /// `(min_eq_steps, settle_after_crack)`.
    pub eq_floor: (u64, u64),
}

impl StagePlan<'_> {
    /// The total PSC time of the stages, if every stage has a duration.
    fn total_time(&self) -> Option<f64> {
        self.sc.creep.stages.iter().map(|s| s.duration_s).sum()
    }

    /// The PSC settings of stage `k` ending at `stage_end`, `corrosion_steps` already
    /// taken.
    fn psc_settings(&self, stage_end: f64, corrosion_steps: u64) -> PscSettings {
        let sc = self.sc;
        let mut psc = sc.creep.psc.clone();
        psc.min_eq_steps = self.eq_floor.0;
        psc.settle_after_crack = self.eq_floor.1;
        if !sc.creep.equilibrium.is_explicit() {
            let mut set = ImplicitSettings::default();
            if let Some(t) = sc.creep.implicit_tolerance {
                set.tolerance = t;
            }
            psc.equilibrium = Equilibrium::Implicit(set);
        }
        psc.time_limit = stage_end.min(sc.creep.psc.time_limit);
        psc.max_psc_steps = sc
            .creep
            .psc
            .max_psc_steps
            .saturating_sub(corrosion_steps)
            .max(1);
        psc
    }
}

/// Where the stage loop stands between stages: the finished stages, their corrosion
/// steps and equilibria, and the next creep snapshot's number.
struct Finished {
    stage_runs: Vec<StageRun>,
    corrosion_steps: u64,
    equilibria: Vec<(u64, Ratios)>,
    next_snap: usize,
}

/// One stage: its index, start and end in PSC time (end infinite: until failure).
#[derive(Clone, Copy)]
struct Window {
    k: usize,
    start: f64,
    end: f64,
}

/// Run the creep stages of `plan` on `w`. `resume` continues from a checkpoint's stage
/// and PSC loop states; `ckpt` writes checkpoints at creep equilibria and stops the run
/// when told to ([`super::checkpoint`]).
pub(super) fn run_stages(
    plan: &StagePlan,
    w: &mut World,
    sinks: &mut Sinks,
    resume: Option<(StagesState, PscState)>,
    ckpt: &mut Checkpointer,
) -> Result<StagesRun> {
    let mut failure_time = None;
    let mut stage_reached = 0;
    let mut status = None;
    // From a checkpoint: the stage it stood in, that stage's (start, end, next snapshot)
    // and PSC loop state, and the finished stages' runs, steps and equilibria.
    let (first, mut resume_at, mut done) = match resume {
        Some((st, psc)) => (
            st.stage,
            Some((
                st.start_s,
                st.end_s.unwrap_or(f64::INFINITY),
                st.next_snap,
                psc,
            )),
            Finished {
                stage_runs: st.stage_runs,
                corrosion_steps: st.corrosion_steps,
                equilibria: st.equilibria,
                next_snap: 1,
            },
        ),
        None => (
            0,
            None,
            Finished {
                stage_runs: Vec::new(),
                corrosion_steps: 0,
                equilibria: Vec::new(),
                next_snap: 1,
            },
        ),
    };
    let mut stage_end = 0.0f64;
    for (k, st) in plan.sc.creep.stages.iter().enumerate().skip(first) {
        stage_reached = k + 1;
        let mut start = w.psc_time;
        stage_end = match st.duration_s {
            Some(d) => stage_end + d,
            None => f64::INFINITY,
        };
        let mut resumed = None;
        if let Some((s0, e0, n0, psc)) = resume_at.take() {
            (start, stage_end, done.next_snap, resumed) = (s0, e0, n0, Some(psc));
        }
        let win = Window {
            k,
            start,
            end: stage_end,
        };
        let outcome = run_stage(plan, w, win, &mut done, sinks, resumed, ckpt)?;
        if let Some(end) = close_stage(plan, w, win, &outcome, &mut done, sinks) {
            if end.failed() {
                failure_time = Some(w.psc_time);
            }
            status = Some(end);
            break;
        }
    }
    Ok(StagesRun {
        stage_runs: done.stage_runs,
        failure_time,
        stage_reached,
        corrosion_steps: done.corrosion_steps,
        status: status.unwrap_or(RunStatus::StagesEnded),
        equilibria: done.equilibria,
    })
}

/// Run stage `win` to its end, failure or a stop: set the servo target, announce it,
/// run the PSC loop with a row, snapshots and checkpoints at every equilibrium.
fn run_stage(
    plan: &StagePlan,
    w: &mut World,
    win: Window,
    done: &mut Finished,
    sinks: &mut Sinks,
    resumed: Option<PscState>,
    ckpt: &mut Checkpointer,
) -> Result<PscOutcome> {
    let k = win.k;
    w.servos[0].target_force = plan.stresses[k] * plan.area;
    let psc = plan.psc_settings(win.end, done.corrosion_steps);
    sinks.rep.line(&match resumed {
        None => format!(
            "creep: stage {} at {:.3} MPa from PSC time {:.4e} s",
            k + 1,
            plan.stresses[k] / 1e6,
            win.start
        ),
        Some(_) => format!(
            "creep: stage {} at {:.3} MPa resumed from a checkpoint at PSC time {:.4e} s",
            k + 1,
            plan.stresses[k] / 1e6,
            w.psc_time
        ),
    });
    let mut snap_err = None;
    let outcome = {
        let mut obs = Observer {
            plan,
            win,
            total_time: plan.total_time(),
            sinks: &mut *sinks,
            ckpt: &mut *ckpt,
            next_snap: &mut done.next_snap,
            stage_runs: &done.stage_runs,
            corrosion_steps: done.corrosion_steps,
            equilibria: &done.equilibria,
            error: &mut snap_err,
        };
        run_psc_from(w, &psc, resumed, move |w, reached, state| {
            obs.at_equilibrium(w, reached, state)
        })?
    };
    if let Some(e) = snap_err {
        return Err(e);
    }
    if ckpt.stopped {
        sinks.outputs.flush()?;
        return Err(ckpt.interrupted(w));
    }
    Ok(outcome)
}

/// What the PSC loop's observer needs at each equilibrium of one stage.
struct Observer<'o, 's> {
    plan: &'o StagePlan<'o>,
    win: Window,
    total_time: Option<f64>,
    sinks: &'o mut Sinks<'s>,
    ckpt: &'o mut Checkpointer,
    next_snap: &'o mut usize,
    stage_runs: &'o Vec<StageRun>,
    corrosion_steps: u64,
    equilibria: &'o Vec<(u64, Ratios)>,
    /// The first error of a write, which stops the loop.
    error: &'o mut Option<Error>,
}

impl Observer<'_, '_> {
    /// At an equilibrium (`reached`; or the loop's last state): record the row, write
    /// energy and cracks, take a snapshot when due, checkpoint when due. Returns whether
    /// the PSC loop stops: the strain guard, a write error or a stop.
    fn at_equilibrium(&mut self, w: &World, reached: bool, state: &PscState) -> bool {
        let k = self.win.k;
        let row = self.sinks.mon.record(w, k + 1, Phase::Creep).clone();
        let frac = self.total_time.map(|t| w.psc_time / t);
        self.sinks.rep.update(&row, frac);
        if let Err(e) = self.sinks.outputs.write(w, &row.energy) {
            *self.error = Some(e);
            return true;
        }
        let (after_load, fail_strain) = (self.plan.after_load, self.plan.fail_strain);
        let creep_strain = row.axial_strain - after_load;
        // Snapshots during creep at 1/(n+1), 2/(n+1), ... of the creep strain to the
        // guard (the time to failure is not known in advance).
        let n_snap = self.plan.sc.output.vtu_snapshots;
        let to_guard = (fail_strain - after_load).max(0.0);
        if *self.next_snap <= n_snap
            && creep_strain >= to_guard * *self.next_snap as f64 / (n_snap + 1) as f64
        {
            if let Err(e) = self.sinks.snap(w, &format!("creep_{:02}", *self.next_snap)) {
                *self.error = Some(e);
                return true;
            }
            *self.next_snap += 1;
        }
        let stop = row.axial_strain >= fail_strain;
        if reached && !stop && self.checkpoint(w, state) {
            return true;
        }
        stop
    }

    /// Write a checkpoint if one is due; returns whether the run stops here (a stop
    /// checkpoint written, or one that could not be written).
    fn checkpoint(&mut self, w: &World, state: &PscState) -> bool {
        let (save, halt) = self.ckpt.due(self.corrosion_steps + state.steps);
        if !save {
            return false;
        }
        let st = StagesState {
            stage: self.win.k,
            start_s: self.win.start,
            end_s: self.win.end.is_finite().then_some(self.win.end),
            next_snap: *self.next_snap,
            stage_runs: self.stage_runs.clone(),
            corrosion_steps: self.corrosion_steps,
            equilibria: self.equilibria.clone(),
        };
        let sinks = &mut *self.sinks;
        let saved = self
            .ckpt
            .save(w, &st, state, &sinks.mon.state(), sinks.pvd.entries());
        match saved {
            // The stop checkpoint must be written; a periodic one that fails (disk
            // full) is reported and the run goes on.
            Err(e) if halt => {
                *self.error = Some(e);
                return true;
            }
            Err(e) => sinks
                .rep
                .line(&format!("creep: warning: checkpoint not written: {e}")),
            Ok(()) => {}
        }
        if halt {
            self.ckpt.stopped = true;
            return true;
        }
        false
    }
}

/// Close stage `win` after its PSC loop ended with `outcome`: count its steps and
/// equilibria, jump a static-fatigue stage to its end, record the stage as run. Returns
/// how the run ends if it ends with this stage.
fn close_stage(
    plan: &StagePlan,
    w: &mut World,
    win: Window,
    outcome: &PscOutcome,
    done: &mut Finished,
    sinks: &mut Sinks,
) -> Option<RunStatus> {
    done.corrosion_steps += outcome.corrosion_steps;
    done.equilibria.extend_from_slice(&outcome.equilibria);
    let end_name = match outcome.end {
        PscEnd::Failure => "failure (equilibrium lost)",
        PscEnd::Stopped => "failure (creep strain limit)",
        PscEnd::StaticFatigueLimit => "static-fatigue limit",
        PscEnd::TimeLimit => "stage end",
        PscEnd::StepLimit => "corrosion-step limit",
    };
    let mut end_time = w.psc_time;
    if outcome.end == PscEnd::StaticFatigueLimit && win.end.is_finite() {
        // No bond corrodes: nothing changes until the stage ends.
        w.psc_time = win.end;
        end_time = win.end;
        sinks.mon.record(w, win.k + 1, Phase::Creep);
    }
    done.stage_runs.push(StageRun {
        stress_pa: plan.stresses[win.k],
        start_s: win.start,
        end_s: end_time,
        end: end_name.into(),
    });
    match outcome.end {
        PscEnd::Failure | PscEnd::Stopped => Some(RunStatus::Failed),
        PscEnd::StepLimit => Some(RunStatus::StepLimit),
        PscEnd::StaticFatigueLimit if !win.end.is_finite() => Some(RunStatus::StaticFatigueLimit),
        _ => None,
    }
}
