//! Reproduction studies (issue 15): a matrix of creep cases (type × joint angle × seed ×
//! stress fraction × resolution, on a base scenario with overrides), run locally in
//! parallel or planned for a cluster, aggregated into `study.csv` / `study.json`, the
//! paper's findings F1-F5 evaluated with statistics, and a report.
//!
//! * [`spec`]: the study description (validated like every other) and its cases;
//! * [`run`]: the local runner (`backfill-creep study STUDY.toml --out DIR [--jobs N]`);
//! * [`plan`]: `study plan` (scenarios, job list, Slurm array script);
//! * [`table`]: one row per case from its folder (`study collect` and the local study
//!   read the same files);
//! * the statistics (t distribution, Welch's t, bootstrap) are the crate's [`crate::stats`];
//! * [`findings`]: F1-F5 at stated common points;
//! * [`mechanism`]: the joint's normal stress, joint-band cracks by mode and rock
//!   contacts across the joint per case (`mechanism.csv`);
//! * [`sweep`]: a joint-angle sweep's transition angle (Firth logistic), trends against
//!   the angle and figures;
//! * [`power`]: the runs per type F1-F3 need for 80 % power at the observed effects,
//!   and equivalence bounds (TOST) of the measures not resolved (`study power DIR`);
//! * [`number`]: how the tables print a number (4 significant digits);
//! * [`report`]: REPRODUCTION.md and its figures (`study report DIR`).
//!
//! Folder of a study: `study.toml` + `base_scenario.toml` (the study, resolved),
//! `cases/<case>/` (the creep outputs, `scenario.toml`, `done.json`), `specimens/<key>/`
//! (shared genesis and UCS of a local study), `study.csv`, `mechanism.csv`, `study.json`.

pub mod findings;
pub mod mechanism;
pub mod number;
pub mod plan;
pub mod power;
pub mod report;
pub mod run;
pub mod spec;
pub mod sweep;
pub mod table;

use crate::error::{Error, Result};
use crate::procedure::creep::RunControl;
use serde::Serialize;
use spec::{Study, reading_label};
use std::path::Path;
use table::CaseRow;

/// study.json.
#[derive(Clone, Debug, Serialize)]
pub struct StudyJson {
    /// Crate version.
    pub version: String,
    /// Study name.
    pub name: Option<String>,
    /// Cases in the study.
    pub cases_total: usize,
    /// Unfinished cases.
    pub missing: Vec<String>,
    /// One row per finished case, sorted by name.
    pub rows: Vec<CaseRow>,
    /// The findings per reading of the joint angles.
    pub findings: Vec<findings::Finding>,
}

/// The study of folder `dir` (its resolved `study.toml`).
pub fn load_folder(dir: &Path) -> Result<Study> {
    spec::load(&dir.join("study.toml"))
}

/// Read the finished cases of the study in `dir`, evaluate the findings and write
/// `study.csv` and `study.json`.
pub fn aggregate(study: &Study, dir: &Path) -> Result<StudyJson> {
    let cases = study.cases()?;
    let (rows, missing) = table::collect_rows(dir, &cases)?;
    let p = dir.join("study.csv");
    table::write_csv(&p, &rows)?;
    let mech = mechanism::collect(dir, &cases, |c| {
        table::is_done(&dir.join("cases").join(&c.name), &c.scenario_hash)
    })?;
    mechanism::write_csv(&dir.join("mechanism.csv"), &mech)?;
    let mut found = Vec::new();
    for r in &study.spec.angle_from {
        found.extend(findings::evaluate(
            &rows,
            reading_label(*r),
            &study.spec.findings,
        ));
    }
    let j = StudyJson {
        version: env!("CARGO_PKG_VERSION").into(),
        name: study.spec.name.clone(),
        cases_total: cases.len(),
        missing,
        rows,
        findings: found,
    };
    let p = dir.join("study.json");
    let text = serde_json::to_string_pretty(&j).expect("serialises");
    std::fs::write(&p, text).map_err(|e| Error::io(&p, e))?;
    Ok(j)
}

/// `backfill-creep study STUDY.toml --out DIR [--jobs N]`: run every unfinished case,
/// then aggregate. Errors after aggregating if any case stopped with an error.
pub fn run_study(path: &Path, out: &Path, jobs: Option<usize>) -> Result<StudyJson> {
    run_study_controlled(path, out, jobs, &RunControl::default(), None)
}

/// [`run_study`] with every case's checkpoints and stop set by `control`
/// ([`crate::procedure::creep::checkpoint`]), and a status line per running case on
/// stderr every `status_every` ([`run::run_cases`]). Errors after aggregating with
/// [`Error::StudyPaused`] if the deadline left cases unfinished.
pub fn run_study_controlled(
    path: &Path,
    out: &Path,
    jobs: Option<usize>,
    control: &RunControl,
    status_every: Option<std::time::Duration>,
) -> Result<StudyJson> {
    let study = spec::load(path)?;
    study.write_resolved(out)?;
    let cases = study.cases()?;
    let jobs = jobs.unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    });
    let rep = run::run_cases(&study, &cases, out, jobs, control, status_every)?;
    eprintln!(
        "study: {} cases run, {} skipped as done, {} errors; {:.1} s wall time",
        rep.ran,
        rep.skipped,
        rep.errors.len(),
        rep.wall_time_s
    );
    let j = aggregate(&study, out)?;
    if !rep.errors.is_empty() {
        return Err(Error::Data {
            path: out.display().to_string(),
            message: format!(
                "{} of {} cases stopped with an error (each case folder has error.txt): {}",
                rep.errors.len(),
                rep.total,
                rep.errors
                    .iter()
                    .map(|e| format!("{}: {}", e.0, e.1))
                    .collect::<Vec<_>>()
                    .join("; ")
            ) + &if rep.paused.is_empty() {
                String::new()
            } else {
                format!(
                    "; and {} case(s) not finished at --stop-after, to resume by running the \
                     same command again: {}",
                    rep.paused.len(),
                    rep.paused.join(", ")
                )
            },
        });
    }
    if !rep.paused.is_empty() {
        return Err(Error::StudyPaused {
            count: rep.paused.len(),
            names: rep.paused.join(", "),
        });
    }
    Ok(j)
}

/// `backfill-creep study collect DIR`: aggregate the finished cases of a planned (or
/// local) study.
pub fn collect(dir: &Path) -> Result<StudyJson> {
    let study = load_folder(dir)?;
    aggregate(&study, dir)
}
