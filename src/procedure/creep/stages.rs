//! The creep stage loop: for each stage the servo target is set and
//! [`run_psc_until`] runs until the stage's end in PSC time (corrosion steps clipped at
//! the boundary) or failure; a stage in which no bond is above σ_a (static-fatigue
//! limit) jumps to its end. Failure is a lost equilibrium (PSC's rule) or an axial
//! strain beyond `failure_strain_factor` times the strain at the UCS peak. A row is
//! recorded at every equilibrium; VTU snapshots are taken at 1/(n+1), 2/(n+1), ... of
//! the creep strain to that guard.

use super::checkpoint::{Checkpointer, StagesState};
use super::{Phase, Sinks, StageRun};
use crate::dem::corrosion::{PscEnd, PscState, run_psc_from};
use crate::dem::equilibrium::Ratios;
use crate::dem::world::World;
use crate::error::Result;
use crate::io::input::creep_scenario::CreepScenario;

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
    pub status: String,
    /// Every equilibrium reached: cycles and ratios.
    pub equilibria: Vec<(u64, Ratios)>,
}

/// Run the creep stages at `stresses` (Pa) over the platen area `area` (m²), from the
/// axial strain `after_load`, with `fail_strain` the axial-strain guard and
/// `(min_eq_steps, settle_after_crack)` the cycles before an equilibrium's first check
/// and those it must run after a bond breaks ([`crate::dem::corrosion::PscSettings`]).
/// `resume` continues from a checkpoint's stage and PSC loop states; `ckpt` writes
/// checkpoints at creep equilibria and stops the run when told to
/// ([`super::checkpoint`]).
#[allow(clippy::too_many_arguments)]
pub(super) fn run_stages(
    sc: &CreepScenario,
    w: &mut World,
    stresses: &[f64],
    area: f64,
    after_load: f64,
    fail_strain: f64,
    (min_eq_steps, settle_after_crack): (u64, u64),
    sinks: &mut Sinks,
    resume: Option<(StagesState, PscState)>,
    ckpt: &mut Checkpointer,
) -> Result<StagesRun> {
    let mut failure_time = None;
    let mut stage_reached = 0;
    let mut status = String::new();
    // From a checkpoint: the stage it stood in, that stage's (start, end, next snapshot)
    // and PSC loop state, and the finished stages' runs, steps and equilibria.
    let (first, mut resume_at, mut stage_runs, mut corrosion_steps, mut equilibria) = match resume {
        Some((st, psc)) => (
            st.stage,
            Some((
                st.start_s,
                st.end_s.unwrap_or(f64::INFINITY),
                st.next_snap,
                psc,
            )),
            st.stage_runs,
            st.corrosion_steps,
            st.equilibria,
        ),
        None => (0, None, Vec::new(), 0u64, Vec::new()),
    };
    let total_time: Option<f64> = sc
        .creep
        .stages
        .iter()
        .map(|s| s.duration_s)
        .sum::<Option<f64>>();
    let mut next_snap = 1usize;
    let mut stage_end = 0.0f64;
    for (k, st) in sc.creep.stages.iter().enumerate().skip(first) {
        stage_reached = k + 1;
        let mut start = w.psc_time;
        stage_end = match st.duration_s {
            Some(d) => stage_end + d,
            None => f64::INFINITY,
        };
        let mut resumed = None;
        if let Some((s0, e0, n0, psc)) = resume_at.take() {
            (start, stage_end, next_snap, resumed) = (s0, e0, n0, Some(psc));
        }
        w.servos[0].target_force = stresses[k] * area;
        let mut psc = sc.creep.psc.clone();
        psc.min_eq_steps = min_eq_steps;
        psc.settle_after_crack = settle_after_crack;
        psc.time_limit = stage_end.min(sc.creep.psc.time_limit);
        psc.max_psc_steps = sc
            .creep
            .psc
            .max_psc_steps
            .saturating_sub(corrosion_steps)
            .max(1);
        sinks.rep.line(&match resumed {
            None => format!(
                "creep: stage {} at {:.3} MPa from PSC time {:.4e} s",
                k + 1,
                stresses[k] / 1e6,
                start
            ),
            Some(_) => format!(
                "creep: stage {} at {:.3} MPa resumed from a checkpoint at PSC time {:.4e} s",
                k + 1,
                stresses[k] / 1e6,
                w.psc_time
            ),
        });
        let mut snap_err = None;
        let outcome = {
            let sinks = &mut *sinks;
            let snap_err = &mut snap_err;
            let next_snap = &mut next_snap;
            let n_snap = sc.output.vtu_snapshots;
            let ckpt = &mut *ckpt;
            let (stage_runs, equilibria) = (&stage_runs, &equilibria);
            run_psc_from(w, &psc, resumed, move |w, reached, state| {
                let row = sinks.mon.record(w, k + 1, Phase::Creep).clone();
                let frac = total_time.map(|t| w.psc_time / t);
                sinks.rep.update(&row, frac);
                if let Err(e) = sinks.outputs.write(w, &row.energy) {
                    *snap_err = Some(e);
                    return true;
                }
                let creep_strain = row.axial_strain - after_load;
                // Snapshots during creep at 1/(n+1), 2/(n+1), ... of the creep strain
                // to the guard (the time to failure is not known in advance).
                let to_guard = (fail_strain - after_load).max(0.0);
                if *next_snap <= n_snap
                    && creep_strain >= to_guard * *next_snap as f64 / (n_snap + 1) as f64
                {
                    if let Err(e) = sinks.snap(w, &format!("creep_{:02}", *next_snap)) {
                        *snap_err = Some(e);
                        return true;
                    }
                    *next_snap += 1;
                }
                let stop = row.axial_strain >= fail_strain;
                if reached && !stop {
                    let (save, halt) = ckpt.due(corrosion_steps + state.steps);
                    if save {
                        let st = StagesState {
                            stage: k,
                            start_s: start,
                            end_s: stage_end.is_finite().then_some(stage_end),
                            next_snap: *next_snap,
                            stage_runs: stage_runs.clone(),
                            corrosion_steps,
                            equilibria: equilibria.clone(),
                        };
                        let saved =
                            ckpt.save(w, &st, state, &sinks.mon.state(), sinks.pvd.entries());
                        match saved {
                            // The stop checkpoint must be written; a periodic one that
                            // fails (disk full) is reported and the run goes on.
                            Err(e) if halt => {
                                *snap_err = Some(e);
                                return true;
                            }
                            Err(e) => sinks
                                .rep
                                .line(&format!("creep: warning: checkpoint not written: {e}")),
                            Ok(()) => {}
                        }
                        if halt {
                            ckpt.stopped = true;
                            return true;
                        }
                    }
                }
                stop
            })?
        };
        if let Some(e) = snap_err {
            return Err(e);
        }
        if ckpt.stopped {
            sinks.outputs.flush()?;
            return Err(ckpt.interrupted(w));
        }
        corrosion_steps += outcome.corrosion_steps;
        equilibria.extend_from_slice(&outcome.equilibria);
        let end_name = match outcome.end {
            PscEnd::Failure => "failure (equilibrium lost)",
            PscEnd::Stopped => "failure (creep strain limit)",
            PscEnd::StaticFatigueLimit => "static-fatigue limit",
            PscEnd::TimeLimit => "stage end",
            PscEnd::StepLimit => "corrosion-step limit",
        };
        let mut end_time = w.psc_time;
        if outcome.end == PscEnd::StaticFatigueLimit && stage_end.is_finite() {
            // No bond corrodes: nothing changes until the stage ends.
            w.psc_time = stage_end;
            end_time = stage_end;
            sinks.mon.record(w, k + 1, Phase::Creep);
        }
        stage_runs.push(StageRun {
            stress_pa: stresses[k],
            start_s: start,
            end_s: end_time,
            end: end_name.into(),
        });
        match outcome.end {
            PscEnd::Failure | PscEnd::Stopped => {
                failure_time = Some(w.psc_time);
                status = "failed".into();
                break;
            }
            PscEnd::StepLimit => {
                status = "stopped: corrosion-step limit reached".into();
                break;
            }
            PscEnd::StaticFatigueLimit if !stage_end.is_finite() => {
                status = "no failure: static-fatigue limit (no bond above sigma_a)".into();
                break;
            }
            _ => {}
        }
    }
    if status.is_empty() {
        status = "no failure: all stages ended".into();
    }
    Ok(StagesRun {
        stage_runs,
        failure_time,
        stage_reached,
        corrosion_steps,
        status,
        equilibria,
    })
}
