//! The local runner: every case of a study as an independent creep run, in parallel
//! across cases on std threads (each run single-threaded), resumable, with one progress
//! display for the whole study.
//!
//! * **Determinism.** A case's run depends only on its scenario (and its specimen and
//!   UCS, which are deterministic in the scenario), never on `--jobs` or on the order
//!   in which cases finish; rows are sorted by case name.
//! * **Resume.** A finished case writes `done.json` with its scenario hash; a case
//!   whose folder holds a `done.json` with the hash of its present scenario is skipped.
//! * **Status.** Besides a line as each case starts and ends, every `status_every` of
//!   wall time one line per running case: its latest history row (phase, stage, PSC
//!   time, DEM step, axial strain, cracks), posted by the run to its
//!   [`crate::procedure::creep::StatusSlot`], so that a study of hours in a log or a
//!   batch job says where it is.
//! * **Shared specimens.** Cases with the same specimen and UCS settings (they differ
//!   only in stress or creep settings) share one genesis and UCS, built once (under
//!   `DIR/specimens/<key>/`, reused on resume through the creep job's caches) and
//!   handed to [`crate::procedure::creep::CreepJob::on`].

use super::spec::{Case, Study};
use super::table;
use crate::error::{Error, Result};
use crate::procedure::creep::{CreepJob, RunControl, StatusSlot, obtain_specimen, obtain_ucs};
use crate::procedure::parallel::map_ticking;
use crate::results::creep::HistoryRow;
use crate::results::ucs::UcsResult;
use crate::specimen::genesis::Specimen;
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};

type Shared = OnceLock<std::result::Result<Arc<(Specimen, UcsResult)>, String>>;

/// What a local study did.
#[derive(Clone, Debug, Default)]
pub struct RunReport {
    /// Cases in the study.
    pub total: usize,
    /// Cases run now.
    pub ran: usize,
    /// Cases skipped as already done.
    pub skipped: usize,
    /// Cases that stopped with an error: (name, message).
    pub errors: Vec<(String, String)>,
    /// Cases stopped at the deadline with a checkpoint, or not started because it had
    /// passed.
    pub paused: Vec<String>,
    /// Wall time, s.
    pub wall_time_s: f64,
}

/// Write `done.json` (the scenario hash) into a case folder.
pub fn write_done(dir: &Path, hash: &str) -> Result<()> {
    let p = dir.join("done.json");
    std::fs::write(&p, format!("{{\"scenario_hash\":\"{hash}\"}}\n")).map_err(|e| Error::io(&p, e))
}

/// The status line of running case `name`, `elapsed` after its start in this sitting,
/// from the latest row its run posted (`None`: no row yet, the case is building or
/// reading its specimen and UCS, or has not reached its first load row).
pub fn status_line(name: &str, elapsed: Duration, row: Option<&HistoryRow>) -> String {
    let head = format!(
        "status {name} ({:.1} min in this sitting)",
        elapsed.as_secs_f64() / 60.0
    );
    match row {
        None => format!("{head}: specimen and UCS, or the load's start (no history row yet)"),
        Some(r) => format!(
            "{head}: {}, stage {}, PSC time {:.4e} s, DEM step {}, axial strain {:.4e}, \
             cracks {}+{}",
            r.phase.label(),
            r.stage + 1,
            r.psc_time_s,
            r.step,
            r.axial_strain,
            r.cracks_tension,
            r.cracks_shear
        ),
    }
}

/// How one case of this sitting ended.
enum Outcome {
    /// Finished (the done marker is written).
    Done,
    /// Stopped at the deadline with a checkpoint, or not started because it had passed.
    Paused,
    /// Stopped with an error (the message; `error.txt` in its folder).
    Failed(String),
}

/// The state the cases of one sitting share while they run.
struct Sitting<'a> {
    study: &'a Study,
    out: &'a Path,
    control: &'a RunControl,
    t0: Instant,
    /// Cases in the study.
    total: usize,
    /// Cases to run in this sitting.
    to_run: usize,
    /// Cases finished (or stopped with an error), the skipped ones included.
    done: AtomicUsize,
    /// The running cases, in the order they started: name, start, status slot.
    running: Mutex<Vec<(String, Instant, StatusSlot)>>,
    /// The shared specimen and UCS of each specimen key.
    shared: BTreeMap<&'a str, Shared>,
}

impl Sitting<'_> {
    /// A line on stderr with the study's elapsed wall time.
    fn line(&self, s: String) {
        eprintln!("[{:8.1} s] study: {s}", self.t0.elapsed().as_secs_f64());
    }

    fn past_deadline(&self) -> bool {
        self.control.deadline.is_some_and(|d| Instant::now() >= d)
    }

    /// One [`status_line`] per running case.
    fn status_lines(&self) {
        let now = self.running.lock().expect("no thread panics holding it");
        for (name, start, slot) in now.iter() {
            let row = slot.lock().expect("no thread panics holding it").clone();
            self.line(status_line(name, start.elapsed(), row.as_ref()));
        }
    }

    /// Run case `c`, the `k`-th to run, with its start and end lines; running, it is in
    /// the status list.
    fn run_one(&self, k: usize, c: &Case) -> Outcome {
        if self.past_deadline() {
            return Outcome::Paused;
        }
        self.line(format!(
            "start  {} ({} of {} to run)",
            c.name,
            k + 1,
            self.to_run
        ));
        let t = Instant::now();
        let slot = StatusSlot::default();
        self.running
            .lock()
            .expect("no thread panics holding it")
            .push((c.name.clone(), t, slot.clone()));
        let case_control = RunControl {
            status: Some(slot),
            ..self.control.clone()
        };
        let r = run_case(
            self.study,
            c,
            self.out,
            &self.shared[c.specimen_key.as_str()],
            &case_control,
        );
        self.running
            .lock()
            .expect("no thread panics holding it")
            .retain(|(name, _, _)| name != &c.name);
        self.ended(c, t, r)
    }

    /// The end line of case `c` (started at `t`) and its outcome; an error also goes to
    /// the case folder's `error.txt`.
    fn ended(&self, c: &Case, t: Instant, r: Result<String>) -> Outcome {
        if let Err(e @ Error::Interrupted { .. }) = &r {
            self.line(format!("paused {}: {e}", c.name));
            return Outcome::Paused;
        }
        let d = self.done.fetch_add(1, Ordering::SeqCst) + 1;
        let total = self.total;
        match r {
            Ok(msg) => {
                self.line(format!(
                    "done   {} [{d}/{total}] {msg}, {:.1} s",
                    c.name,
                    t.elapsed().as_secs_f64()
                ));
                Outcome::Done
            }
            Err(e) => {
                self.line(format!("error  {} [{d}/{total}]: {e}", c.name));
                let dir = self.out.join("cases").join(&c.name);
                let _ = std::fs::create_dir_all(&dir);
                let _ = std::fs::write(dir.join("error.txt"), format!("{e}\n"));
                Outcome::Failed(e.to_string())
            }
        }
    }
}

/// Run every unfinished case of `study` into `out` with `jobs` threads
/// ([`crate::procedure::parallel::map_ticking`]), each under `control` (its
/// checkpoints; past its deadline a running case stops with a checkpoint, to resume on
/// the next run, and no case starts); every `status_every` (if given) a [`status_line`]
/// per running case on stderr.
pub fn run_cases(
    study: &Study,
    cases: &[Case],
    out: &Path,
    jobs: usize,
    control: &RunControl,
    status_every: Option<Duration>,
) -> Result<RunReport> {
    let t0 = Instant::now();
    let jobs = jobs.max(1);
    let todo: Vec<&Case> = cases
        .iter()
        .filter(|c| !table::is_done(&out.join("cases").join(&c.name), &c.scenario_hash))
        .collect();
    let total = cases.len();
    let skipped = total - todo.len();
    eprintln!(
        "study: {total} cases, {skipped} already done, {} to run on {jobs} threads",
        todo.len()
    );
    let mut shared: BTreeMap<&str, Shared> = BTreeMap::new();
    for c in &todo {
        shared.entry(c.specimen_key.as_str()).or_default();
    }
    let sitting = Sitting {
        study,
        out,
        control,
        t0,
        total,
        to_run: todo.len(),
        done: AtomicUsize::new(skipped),
        running: Mutex::new(Vec::new()),
        shared,
    };
    let outcomes = map_ticking(
        &todo,
        jobs,
        |k, c| sitting.run_one(k, c),
        status_every,
        || sitting.status_lines(),
    );
    let (mut errors, mut paused) = (Vec::new(), Vec::new());
    for (c, o) in todo.iter().zip(outcomes) {
        match o {
            Outcome::Done => {}
            Outcome::Paused => paused.push(c.name.clone()),
            Outcome::Failed(e) => errors.push((c.name.clone(), e)),
        }
    }
    errors.sort();
    paused.sort();
    Ok(RunReport {
        total,
        ran: todo.len() - paused.len(),
        skipped,
        errors,
        paused,
        wall_time_s: t0.elapsed().as_secs_f64(),
    })
}

/// One case: its specimen and UCS (shared), the creep run, `scenario.toml` and the
/// done marker. Returns a short outcome.
fn run_case(
    study: &Study,
    c: &Case,
    out: &Path,
    shared: &Shared,
    control: &RunControl,
) -> Result<String> {
    let origin = format!("{} (case {})", study.origin, c.name);
    let prepared = shared
        .get_or_init(|| {
            let dir = out.join("specimens").join(&c.specimen_key);
            std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e).to_string())?;
            let t = Instant::now();
            let s = obtain_specimen(&c.scenario, &origin, &dir).map_err(|e| e.to_string())?;
            let genesis_s = t.elapsed().as_secs_f64();
            let u = obtain_ucs(&c.scenario, &s, &dir).map_err(|e| e.to_string())?;
            // The shared phases are not in any case's summary (their times there are 0).
            eprintln!(
                "study: specimen {} (first needed by {}): genesis {genesis_s:.1} s, UCS {:.1} s \
                 (each only the reading of its file when taken from the cache)",
                c.specimen_key,
                c.name,
                t.elapsed().as_secs_f64() - genesis_s
            );
            Ok(Arc::new((s, u)))
        })
        .clone()
        .map_err(|e| Error::Data {
            path: origin.clone(),
            message: format!("specimen or UCS: {e}"),
        })?;
    let dir = out.join("cases").join(&c.name);
    let _ = std::fs::remove_file(dir.join("done.json"));
    // An error of an earlier sitting no longer stands (this one writes its own).
    let _ = std::fs::remove_file(dir.join("error.txt"));
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    let p = dir.join("scenario.toml");
    std::fs::write(
        &p,
        toml::to_string(&c.scenario).expect("a scenario serialises"),
    )
    .map_err(|e| Error::io(&p, e))?;
    let run = CreepJob::new(&c.scenario, &origin, &dir)
        .on(prepared.0.clone(), prepared.1.clone())
        .control(control.clone())
        .run()?;
    write_done(&dir, &run.summary.scenario_hash)?;
    let _ = std::fs::remove_file(dir.join("error.txt"));
    Ok(match run.summary.failure_time_s {
        Some(t) => format!("failed at {t:.4e} s PSC time"),
        None => run.summary.status.to_string(),
    })
}
