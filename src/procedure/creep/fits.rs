//! Creep-law fits of the creep curve (paper eq (2) and eq (7), [`crate::creep_law`]):
//! the record as [`fit_creep_record`] takes it, and the fit.

use crate::creep_law::history::StressHistory;
use crate::creep_law::record::{CreepFitReport, fit_creep_record};
use crate::results::creep::{CreepStages, HistoryRow, StageRun, creep_record};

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
