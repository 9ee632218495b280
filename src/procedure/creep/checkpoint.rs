//! Checkpoints of a creep run, so that a run longer than a sitting (a fine specimen
//! creeps for hours) survives a stop and resumes bit for bit.
//!
//! A checkpoint is taken at a creep equilibrium: the world in equilibrium
//! ([`crate::io::input::checkpoint`]'s exact JSON), the PSC loop's state
//! ([`crate::dem::corrosion::PscState`]), the stage loop's, the load stage's results, the
//! rows recorded so far and the snapshot index. It is written as `checkpoint.json` in
//! the run's folder (through a temporary file renamed over it, so a stop while writing
//! leaves the previous one), every [`RunControl::checkpoint_every`] of wall time and
//! when the run is told to stop ([`RunControl::deadline`]). A creep run into a folder
//! that holds a checkpoint of the same scenario (its hash, [`super::cache::scenario_hash`])
//! written by the same build (crate version and source hash) continues from it instead
//! of loading again; a checkpoint of another scenario or build is ignored (and
//! replaced). Resumed, the run's rows, cracks, snapshots and summary are those of the
//! run that was not stopped; only wall times differ: summary.json's `wall_time_s` sums
//! each sitting's wall time up to the checkpoint the next one resumed from, plus the
//! last sitting's, its phase times are those of the sittings that ran each phase
//! (creep summed), and `sittings` counts the sittings that left a checkpoint, plus the
//! last (a sitting killed before its first checkpoint leaves no trace). The checkpoint
//! is removed when the run has written its outputs.
//!
//! Genesis, the UCS, the load stage and the post-failure stage are not checkpointed:
//! they run to their end (genesis and the UCS are cached on their own).

use super::load::Loaded;
use super::monitoring::MonitorState;
use crate::dem::corrosion::PscState;
use crate::dem::equilibrium::Ratios;
use crate::dem::implicit::FactorInputs;
use crate::dem::world::World;
use crate::error::{Error, Result};
use crate::results::creep::{PhaseTimes, StageRun};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The checkpoint's file name in a run's folder.
pub const FILE: &str = "checkpoint.json";
const FORMAT: &str = "backfill-creep-creep-checkpoint";
const VERSION: u32 = 1;
/// Hash of the source this binary was built from (build.rs): a checkpoint is resumed
/// only by the same build, since a run continued by other code would match neither
/// build's uninterrupted run.
const SOURCE_HASH: &str = env!("BACKFILL_CREEP_SOURCE_HASH");

/// Where a running creep run posts its latest history row, for a caller that reports
/// on runs it does not print (a study's status lines), replaced at every row.
pub type StatusSlot = std::sync::Arc<std::sync::Mutex<Option<super::HistoryRow>>>;

/// When a creep run checkpoints and when it stops, and where it posts its progress.
/// None of it changes a result.
#[derive(Clone, Debug)]
pub struct RunControl {
    /// Wall time between checkpoints (none: only when stopping). Default 10 min.
    pub checkpoint_every: Option<Duration>,
    /// Stop at the first creep equilibrium at or after this instant, with a
    /// checkpoint ([`Error::Interrupted`]). None: run to the end.
    pub deadline: Option<Instant>,
    /// Stop, with a checkpoint, at the first creep equilibrium after this many
    /// corrosion steps in all (for tests and scripted sittings).
    pub stop_after_corrosion_steps: Option<u64>,
    /// Resume a checkpoint written by another build (another source hash). Off: such a
    /// checkpoint is ignored and the run starts afresh, since a run continued by other
    /// code matches neither build's uninterrupted run. On (when the physics is known to
    /// be unchanged): resumed, and summary.json's `builds` lists every build's hash.
    pub accept_other_build: bool,
    /// Post every history row here (none: not posted).
    pub status: Option<StatusSlot>,
}

impl Default for RunControl {
    fn default() -> Self {
        RunControl {
            checkpoint_every: Some(Duration::from_secs(600)),
            deadline: None,
            stop_after_corrosion_steps: None,
            accept_other_build: false,
            status: None,
        }
    }
}

/// The stage loop's state at a creep equilibrium.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub(super) struct StagesState {
    /// Index of the stage running.
    pub stage: usize,
    /// Its start in PSC time, s.
    pub start_s: f64,
    /// Its end in PSC time, s (none: until failure; JSON has no infinity).
    pub end_s: Option<f64>,
    /// The next creep snapshot's number.
    pub next_snap: usize,
    /// The stages finished.
    pub stage_runs: Vec<StageRun>,
    /// Corrosion steps of the stages finished.
    pub corrosion_steps: u64,
    /// Equilibria of the stages finished.
    pub equilibria: Vec<(u64, Ratios)>,
}

/// What a resumed run starts from (and a checkpoint holds besides the stage and PSC
/// loop states).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(super) struct RunState {
    /// The load stage's results.
    pub loaded: Loaded,
    /// Cycles before an equilibrium's first check, and after a break.
    pub eq_floor: (u64, u64),
    /// The wave crossing, cycles.
    pub wave_cycles: f64,
    /// Wall times of the phases before creep, and of creep up to the checkpoint.
    pub times: PhaseTimes,
    /// Wall time of the run up to the checkpoint (all sittings), s.
    pub wall_s: f64,
    /// Sittings up to the checkpoint (the one that wrote it included).
    pub sittings: u32,
    /// Source hashes of the builds that ran the sittings, in order, without repeats.
    #[serde(default)]
    pub builds: Vec<String>,
}

#[derive(Serialize)]
struct Saving<'a> {
    format: &'a str,
    version: u32,
    crate_version: &'a str,
    source_hash: &'a str,
    scenario_hash: &'a str,
    run: &'a RunState,
    stages: &'a StagesState,
    psc: &'a PscState,
    monitor: &'a MonitorState,
    pvd: &'a [(f64, String)],
    world: &'a World,
    #[serde(skip_serializing_if = "Option::is_none")]
    implicit_factor: Option<FactorInputs<'a>>,
}

/// A checkpoint read back.
#[derive(Deserialize)]
pub(super) struct Saved {
    format: String,
    version: u32,
    crate_version: String,
    #[serde(default)]
    source_hash: String,
    scenario_hash: String,
    pub run: RunState,
    pub stages: StagesState,
    pub psc: PscState,
    pub monitor: MonitorState,
    pub pvd: Vec<(f64, String)>,
    pub world: World,
    /// The implicit solve's factor at the checkpoint ([`World::implicit_factor`]).
    #[serde(default)]
    pub implicit_factor: Option<FactorInputs<'static>>,
}

/// Writes a run's checkpoints and decides when it stops.
pub(super) struct Checkpointer {
    /// The checkpoint file.
    pub path: PathBuf,
    /// The control.
    pub control: RunControl,
    /// The scenario's hash.
    pub hash: String,
    /// When the last checkpoint was written (or the run started).
    pub last: Instant,
    /// The results up to creep (its `times.creep` and `wall_s` are those of earlier
    /// sittings; this sitting's are added when saving).
    pub run: RunState,
    /// This sitting's start, and the start of its creep phase.
    pub sitting_start: Instant,
    pub creep_start: Instant,
    /// Set when a stop checkpoint has been written.
    pub stopped: bool,
}

impl Checkpointer {
    /// Whether to checkpoint now, and whether to stop after it, given the corrosion
    /// steps taken in all.
    pub fn due(&self, corrosion_steps: u64) -> (bool, bool) {
        let now = Instant::now();
        let stop = self.control.deadline.is_some_and(|d| now >= d)
            || self
                .control
                .stop_after_corrosion_steps
                .is_some_and(|n| corrosion_steps >= n);
        let periodic = self
            .control
            .checkpoint_every
            .is_some_and(|e| now.duration_since(self.last) >= e);
        (stop || periodic, stop)
    }

    /// Write a checkpoint (atomically: a temporary file renamed over the last one).
    pub fn save(
        &mut self,
        world: &World,
        stages: &StagesState,
        psc: &PscState,
        monitor: &MonitorState,
        pvd: &[(f64, String)],
    ) -> Result<()> {
        let mut run = self.run.clone();
        run.times.creep += self.creep_start.elapsed().as_secs_f64();
        run.wall_s += self.sitting_start.elapsed().as_secs_f64();
        let text = serde_json::to_string(&Saving {
            format: FORMAT,
            version: VERSION,
            crate_version: env!("CARGO_PKG_VERSION"),
            source_hash: SOURCE_HASH,
            scenario_hash: &self.hash,
            run: &run,
            stages,
            psc,
            monitor,
            pvd,
            world,
            implicit_factor: world.implicit_factor(),
        })
        .expect("a state of finite numbers serialises");
        let tmp = self.path.with_extension("json.tmp");
        std::fs::write(&tmp, text).map_err(|e| Error::io(&tmp, e))?;
        std::fs::rename(&tmp, &self.path).map_err(|e| Error::io(&self.path, e))?;
        self.last = Instant::now();
        Ok(())
    }

    /// The error a stopped run returns.
    pub fn interrupted(&self, world: &World) -> Error {
        Error::Interrupted {
            checkpoint: self.path.clone(),
            psc_time_s: world.psc_time,
            wall_s: self.run.wall_s + self.sitting_start.elapsed().as_secs_f64(),
        }
    }
}

/// Read the checkpoint at `path` if there is one for scenario `hash` and this crate
/// version. `Ok(None)` with a reason when there is a file that does not fit (another
/// scenario, version or format, or unreadable): the run then starts afresh and
/// replaces it.
pub(super) fn read(
    path: &Path,
    hash: &str,
    accept_other_build: bool,
) -> Result<(Option<Saved>, Option<String>)> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok((None, None)),
        Err(e) => return Err(Error::io(path, e)),
    };
    let s: Saved = match serde_json::from_str(&text) {
        Ok(s) => s,
        Err(e) => return Ok((None, Some(format!("not a readable checkpoint ({e})")))),
    };
    let why = if s.format != FORMAT || s.version != VERSION {
        Some(format!("format `{}` version {}", s.format, s.version))
    } else if !accept_other_build
        && (s.crate_version != env!("CARGO_PKG_VERSION") || s.source_hash != SOURCE_HASH)
    {
        Some(format!(
            "written by another build (version {}, source {:?}; this is {}, source \
             {SOURCE_HASH}; --resume-other-build resumes it)",
            s.crate_version,
            s.source_hash,
            env!("CARGO_PKG_VERSION")
        ))
    } else if s.scenario_hash != hash {
        Some(format!(
            "of scenario {} (this one is {hash})",
            s.scenario_hash
        ))
    } else {
        None
    };
    Ok(match why {
        Some(w) => (None, Some(w)),
        None => (Some(s), None),
    })
}

/// This build's source hash (build.rs).
pub fn source_hash() -> &'static str {
    SOURCE_HASH
}
