//! The records of a `calibrate-psc` run ([`crate::procedure::calibrate`] fills them,
//! [`crate::io::output::calibration`] writes them): every trial (a creep run of one seed
//! at one β₂), the seed means of t_f per (type, β₂), and calibration.json with the line
//! `ln t_f = a + b β₂` ([`crate::stats::LineFit`]) and the β₂ found.

use crate::stats::LineFit;
use serde::Serialize;

/// One trial: a creep run of one seed at one β₂.
#[derive(Clone, Debug, Serialize)]
pub struct Trial {
    /// `pilot`, `grid`, `verify` or `other-type`.
    pub role: String,
    /// Specimen type.
    pub specimen_type: String,
    /// β₂.
    pub beta2: f64,
    /// Seed of genesis.
    pub seed: u64,
    /// Time to failure in PSC time, s (none: did not fail; censored).
    pub failure_time_s: Option<f64>,
    /// The run's status.
    pub status: String,
    /// Creep stress, Pa.
    pub stress_pa: f64,
    /// The specimen's UCS, Pa.
    pub ucs_pa: f64,
    /// Corrosion steps.
    pub corrosion_steps: u64,
    /// Cracks (tension, shear) at the end.
    pub cracks: (usize, usize),
    /// Wall time of the trial, s.
    pub wall_time_s: f64,
}

/// The seed means of t_f at one β₂.
#[derive(Clone, Debug, Serialize)]
pub struct SeedMeans {
    /// Specimen type.
    pub specimen_type: String,
    /// β₂.
    pub beta2: f64,
    /// Trials that failed / trials.
    pub failed: usize,
    /// Trials.
    pub trials: usize,
    /// Geometric mean of t_f over the failed trials, s.
    pub geometric_mean_s: Option<f64>,
    /// Arithmetic mean of t_f over the failed trials, s.
    pub arithmetic_mean_s: Option<f64>,
    /// Smallest and largest t_f, s.
    pub range_s: Option<(f64, f64)>,
    /// Geometric mean over the target (1 is on target).
    pub geometric_over_target: Option<f64>,
    /// Arithmetic mean over the target.
    pub arithmetic_over_target: Option<f64>,
}

/// calibration.json.
#[derive(Clone, Debug, Serialize)]
pub struct Calibration {
    /// Crate version.
    pub version: String,
    /// Specimen type calibrated.
    pub specimen_type: String,
    /// Resolution.
    pub resolution: String,
    /// Stress fraction of the UCS.
    pub stress_fraction: f64,
    /// Target t_f, s.
    pub target_time_s: f64,
    /// Seeds.
    pub seeds: Vec<u64>,
    /// Mean intact-bond diameter at the start of creep over the seeds, m (t_f scales
    /// with it at fixed stress ratios: see VALIDATION.md).
    pub mean_bond_diameter_m: f64,
    /// The fit over the grid trials, if one was possible.
    pub fit: Option<LineFit>,
    /// β₂ at the target, its standard error (fit) and the seed scatter `s/|b|`.
    pub beta2_at_target: Option<f64>,
    /// Standard error of β₂ at the target.
    pub beta2_se: Option<f64>,
    /// Seed scatter expressed in β₂.
    pub beta2_seed_scatter: Option<f64>,
    /// The β₂ verified (β₂* rounded to 0.1).
    pub beta2_verified: Option<f64>,
    /// Seed means per (type, β₂), grid and verification.
    pub means: Vec<SeedMeans>,
    /// Why no β₂ could be given, if so.
    pub note: Option<String>,
    /// Every trial.
    pub trials: Vec<Trial>,
    /// Wall time, s.
    pub wall_time_s: f64,
}
