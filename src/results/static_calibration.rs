//! The records of a `calibrate-static` run ([`crate::procedure::calibrate_static`] fills
//! them, [`crate::io::output::static_calibration`] writes them): every UCS trial, the
//! seed means per iteration, the calibrated material and its held-out test.

use crate::specimen::material_file::MaterialFile;
use serde::Serialize;

/// The laboratory targets of one material.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct StaticTargets {
    /// Unconfined compressive strength, Pa.
    pub ucs_pa: f64,
    /// Young's modulus, Pa.
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio (none: kn/ks stays the base material's).
    pub poisson_ratio: Option<f64>,
}

/// One UCS test of a homogeneous specimen.
#[derive(Clone, Debug, Serialize)]
pub struct StaticTrial {
    /// `iterate` or `held-out`.
    pub role: String,
    /// The iteration it belongs to (the held-out test: the solution's).
    pub iteration: u32,
    /// Seed of genesis.
    pub seed: u64,
    /// `s_E`, `s_σ`, `s_κ` on the base material.
    pub scale_modulus: f64,
    /// `s_σ`.
    pub scale_strength: f64,
    /// `s_κ`.
    pub scale_kratio: f64,
    /// Peak stress, Pa.
    pub ucs_pa: f64,
    /// Young's modulus, Pa.
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio.
    pub poisson_ratio: f64,
    /// Wall time, s.
    pub wall_time_s: f64,
}

/// One evaluation of the iteration: the seed means and their scatter.
#[derive(Clone, Debug, Serialize)]
pub struct Iterate {
    /// Index, from 0 (the base material).
    pub iteration: u32,
    /// `s_E`.
    pub scale_modulus: f64,
    /// `s_σ`.
    pub scale_strength: f64,
    /// `s_κ`.
    pub scale_kratio: f64,
    /// Seed mean of the UCS, Pa.
    pub ucs_mean_pa: f64,
    /// Its seed standard deviation, Pa.
    pub ucs_sd_pa: f64,
    /// Seed mean of E, Pa.
    pub youngs_modulus_mean_pa: f64,
    /// Its seed standard deviation, Pa.
    pub youngs_modulus_sd_pa: f64,
    /// Seed mean of Poisson's ratio.
    pub poisson_mean: f64,
    /// Its seed standard deviation.
    pub poisson_sd: f64,
    /// UCS mean over target − 1.
    pub ucs_error: f64,
    /// E mean over target − 1.
    pub modulus_error: f64,
    /// Poisson mean − target (none without a target).
    pub poisson_error: Option<f64>,
}

/// calibration.json of `calibrate-static`.
#[derive(Clone, Debug, Serialize)]
pub struct StaticCalibration {
    /// Crate version.
    pub version: String,
    /// The material's slot (`cement` or `phyllite`).
    pub role: String,
    /// Resolution of the specimens.
    pub resolution: String,
    /// The targets.
    pub targets: StaticTargets,
    /// Seeds of the iteration.
    pub seeds: Vec<u64>,
    /// Relative tolerance on E and UCS.
    pub tolerance: f64,
    /// Absolute tolerance on Poisson's ratio.
    pub poisson_tolerance: f64,
    /// Whether the last iterate meets every tolerance.
    pub converged: bool,
    /// The option whose target is out of reach (`--ucs`, `--modulus`, `--poisson`),
    /// if the iteration stopped at a bound.
    pub unreached: Option<String>,
    /// Why not, if not.
    pub note: Option<String>,
    /// The material the scale factors act on.
    pub base_material: MaterialFile,
    /// The calibrated material (the last iterate's; written to material.toml).
    pub material: MaterialFile,
    /// Every evaluation.
    pub iterates: Vec<Iterate>,
    /// The held-out seed's UCS over the target − 1.
    pub held_out_ucs_error: Option<f64>,
    /// The held-out seed's E over the target − 1.
    pub held_out_modulus_error: Option<f64>,
    /// Every UCS test.
    pub trials: Vec<StaticTrial>,
    /// Wall time, s.
    pub wall_time_s: f64,
}
