//! The records of a `calibrate-psc` run ([`crate::procedure::calibrate`] fills them,
//! [`crate::io::output::calibration`] writes them): every trial (a creep run of one seed
//! at one β₂), the seed means of t_f per (type, β₂), and calibration.json with the line
//! `ln t_f = a + b β₂` ([`crate::stats::LineFit`]) and the β₂ found.

use crate::stats::LineFit;
use serde::Serialize;

/// One laboratory creep test.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LabTest {
    /// Stress over the lab UCS.
    pub stress_fraction: f64,
    /// Time to failure, s.
    pub time_to_failure_s: f64,
}

/// The lab's static-fatigue line: `ln t_f = A + B ρ` and the 95 % interval of B.
#[derive(Clone, Debug, Serialize)]
pub struct LabLine {
    /// The least-squares fit of `ln t_f` on ρ.
    pub fit: LineFit,
    /// The 95 % interval of the slope B (t distribution, n − 2 degrees of freedom; none
    /// with two points).
    pub slope_interval: Option<(f64, f64)>,
    /// The 95 % confidence band of the line, `(ρ, low, high)` in `ln t_f`, at 21 points
    /// over the tested fractions (empty with two points).
    pub band: Vec<(f64, f64, f64)>,
}

/// The PSC parameters that put the model's static-fatigue line on the lab's tests
/// ([`crate::procedure::calibrate::lab`]: least squares on the grid lines of every lab
/// fraction).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PscFromLab {
    /// β₂.
    pub beta2: f64,
    /// Its standard error (the lab residuals and the grid fits, delta method).
    pub beta2_se: f64,
    /// `ln(β₁/β₁⁰)`: the factor on every material's β₁ is its exp.
    pub ln_beta1_scale: f64,
    /// Its standard error.
    pub ln_beta1_scale_se: f64,
    /// Correlation of the two estimates.
    pub correlation: f64,
    /// Residual standard deviation of the lab's ln t_f about the model (n − 2 degrees of
    /// freedom; none with two tests, where the fit is exact).
    pub residual_sd: Option<f64>,
    /// The grid line and the fit at each lab fraction.
    pub per_fraction: Vec<FractionFit>,
}

/// One lab fraction in the fit of β₂ and β₁.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FractionFit {
    /// Stress over the UCS.
    pub stress_fraction: f64,
    /// The grid's `ln t_f = a + b β₂` at Table 1's β₁: a.
    pub grid_intercept: f64,
    /// b (−b is the effective stress ratio of the bonds that decide failure).
    pub grid_slope: f64,
    /// Mean ln t_f of the lab tests at this fraction.
    pub lab_ln_mean: f64,
    /// The fitted model's ln t_f there, `a + b β₂ + ln(β₁⁰/β₁)`.
    pub model_ln: f64,
}

/// The model against the lab at one lab fraction (the verification at the fitted pair).
#[derive(Clone, Debug, Serialize)]
pub struct LabVerification {
    /// Stress over the UCS.
    pub stress_fraction: f64,
    /// Geometric mean of the lab times at this fraction, s.
    pub lab_geometric_mean_s: f64,
    /// The simulated seeds' times.
    pub simulated: SeedMeans,
}

/// What `calibrate-psc --lab` adds to calibration.json.
#[derive(Clone, Debug, Serialize)]
pub struct LabCalibration {
    /// The lab tests.
    pub tests: Vec<LabTest>,
    /// The lab's line (two distinct fractions or more).
    pub line: Option<LabLine>,
    /// The reference fraction of the β₂ grid, and the lab time there, s.
    pub reference_fraction: f64,
    /// The lab time at the reference fraction, s.
    pub reference_time_s: f64,
    /// β₂ and the β₁ factor from the grid lines at the lab fractions (two fractions or
    /// more, each with a falling grid line).
    pub fitted: Option<PscFromLab>,
    /// Rounds of lab grids run (the first at the calibration's grid values, each further
    /// one re-centred on the fitted β₂).
    pub grid_rounds: usize,
    /// β₂ run in the verification (rounded to 0.1).
    pub beta2_verified: Option<f64>,
    /// The factor on β₁ run in the verification.
    pub beta1_scale_verified: Option<f64>,
    /// The calibrated β₁ of the cement-tailings and the phyllite bonds, m/s.
    pub beta1_m_s: Option<[f64; 2]>,
    /// The verification, per lab fraction.
    pub verification: Vec<LabVerification>,
    /// The line through the verification's failed trials, `ln t_f` on ρ.
    pub simulated_line: Option<LineFit>,
    /// A lab creep curve's shape against the verification's runs at its fraction
    /// (`--lab-curve`).
    pub curve: Option<CurveComparison>,
    /// What could not be done, if anything.
    pub note: Option<String>,
}

/// One trial: a creep run of one seed at one β₂.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Trial {
    /// `pilot`, `grid`, `verify`, `other-type`, `lab-grid` or `lab-verify`.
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
    /// Creep stress over the specimen's UCS.
    pub stress_fraction: f64,
    /// Factor on every material's β₁ (1: the scenario's).
    pub beta1_scale: f64,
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
    /// The trial's folder, relative to the calibration's.
    #[serde(default)]
    pub folder: String,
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
    /// The laboratory creep record's fit and verification (`--lab`).
    pub lab: Option<LabCalibration>,
    /// Every trial.
    pub trials: Vec<Trial>,
    /// Wall time, s.
    pub wall_time_s: f64,
}

/// A lab creep curve's shape against simulated runs' ([`crate::procedure::calibrate::curve`]):
/// strain over the instantaneous strain at τ = t/t_f.
#[derive(Clone, Debug, Serialize)]
pub struct CurveComparison {
    /// The lab test's stress over its UCS, if its file says.
    pub stress_fraction: Option<f64>,
    /// The τ sampled.
    pub tau: Vec<f64>,
    /// The lab test's time to failure, s.
    pub lab_failure_time_s: f64,
    /// Its strain at the creep start.
    pub lab_instantaneous_strain: f64,
    /// `ε(τ)/ε₀` of the lab curve at each τ.
    pub lab_shape: Vec<f64>,
    /// The lab readings (t, ε) (for the figure; not serialised).
    #[serde(skip)]
    pub lab_curve: Vec<(f64, f64)>,
    /// The simulated runs.
    pub simulated: Vec<SimulatedCurve>,
    /// Runs left out, and why.
    pub note: Option<String>,
}

/// One simulated run in a [`CurveComparison`].
#[derive(Clone, Debug, Serialize)]
pub struct SimulatedCurve {
    /// The run (its folder's name).
    pub run: String,
    /// Its time to failure, s.
    pub failure_time_s: f64,
    /// Its strain at the creep start.
    pub instantaneous_strain: f64,
    /// `ε(τ)/ε₀` at each τ.
    pub shape: Vec<f64>,
    /// Root mean square of `shape − lab_shape`.
    pub rms_difference: f64,
    /// Its creep rows (t from the creep start, ε) (for the figure; not serialised).
    #[serde(skip)]
    pub curve: Vec<(f64, f64)>,
}
