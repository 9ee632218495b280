//! Creep-law fits of the creep curve (paper eq (2) and eq (7), [`crate::creep_law`]):
//! the record as [`fit_creep_record`] takes it, and the fit.

use super::{CreepStages, HistoryRow, StageRun};
use crate::creep_law::history::StressHistory;
use crate::creep_law::record::{CreepFitReport, StageBounds, fit_creep_record};

/// The creep curve as [`fit_creep_record`] takes it: time from the end of loading, total
/// axial strain (the first creep row is the end of loading), the stages' stresses on that
/// clock, the detected accelerating stage.
pub fn creep_record(
    rows: &[&HistoryRow],
    stages: &[StageRun],
    found: &CreepStages,
) -> (Vec<f64>, Vec<f64>, Option<StressHistory>, StageBounds) {
    let t0 = rows.first().map_or(0.0, |r| r.psc_time_s);
    let mut times = Vec::new();
    let mut strains = Vec::new();
    for r in rows {
        let t = r.psc_time_s - t0;
        if times.last().is_some_and(|&l| t <= l) {
            continue;
        }
        times.push(t);
        strains.push(r.axial_strain);
    }
    let staged: Vec<(f64, f64)> = stages
        .iter()
        .map(|s| (s.stress_pa, (s.start_s - t0).max(0.0)))
        .collect();
    let bounds = StageBounds {
        primary_end: found.primary_end_s.map(|t| t - t0),
        tertiary_start: found.tertiary_start_s.map(|t| t - t0),
    };
    (times, strains, StressHistory::staged(&staged).ok(), bounds)
}

/// Eq (2) and eq (7) fitted to the creep rows (up to the last equilibrium).
pub(super) fn fit_laws(
    rows: &[&HistoryRow],
    stages: &[StageRun],
    found: &CreepStages,
) -> CreepFitReport {
    let (times, strains, history, bounds) = creep_record(rows, stages, found);
    let history = history.unwrap_or_else(|| {
        StressHistory::constant(stages.first().map_or(0.0, |s| s.stress_pa))
            .expect("a finite stress")
    });
    fit_creep_record(&times, &strains, &history, &bounds)
}
