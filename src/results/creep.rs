//! The records of a creep run (paper §2.3; filled by [`crate::procedure::creep`],
//! written by [`crate::io::output::creep`]): history rows, phases, stages as run, the
//! crack classes, the failure-mode kinematics, and summary.json ([`CreepSummary`], which
//! reads back typed: a missing or renamed field is an error naming it).

use crate::creep_law::history::StressHistory;
use crate::creep_law::record::StageBounds;
use crate::dem::energy::EnergyReport;
use crate::dem::equilibrium::Criterion;
use crate::dem::world::World;
use crate::monitor::{CrackPlace, RockDisplacement};
use crate::results::ucs::UcsResult;
use crate::specimen::genesis::Specimen;
use serde::{Deserialize, Serialize};

/// One history row (one equilibrium).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct HistoryRow {
    /// PSC time, s.
    pub psc_time_s: f64,
    /// DEM step.
    pub step: u64,
    /// Stage: 0 for the instantaneous load, then 1, 2, ... for the creep stages, and
    /// one more for the post-failure stage.
    pub stage: usize,
    /// What the row belongs to: load, creep or post-failure.
    pub phase: Phase,
    /// Axial stress on the platens, Pa, compression positive.
    pub axial_stress_pa: f64,
    /// Axial strain, shortening positive (from the specimen's reference state).
    pub axial_strain: f64,
    /// Lateral strain, expansion positive.
    pub lateral_strain: f64,
    /// Volumetric strain `ε_a − 2 ε_lat`, compaction positive.
    pub volumetric_strain: f64,
    /// Tension cracks so far.
    pub cracks_tension: usize,
    /// Shear cracks so far.
    pub cracks_shear: usize,
    /// Cracks in cement-cement bonds outside the joint band.
    pub cracks_matrix: usize,
    /// Cracks in rock-cement bonds.
    pub cracks_interface: usize,
    /// Cracks in rock-rock bonds (bonded clusters).
    pub cracks_rock: usize,
    /// Cracks in cement-cement bonds inside the joint band (not in `cracks_matrix`).
    pub cracks_joint_band: usize,
    /// Of `cracks_joint_band`, those that broke in tension (the rest broke in shear).
    pub cracks_joint_band_tension: usize,
    /// Slip of the rocks above the joint relative to those below, down the dip, m
    /// ([`crate::monitor::joint_kinematics`]).
    pub joint_slip_m: f64,
    /// Opening of the joint (relative centroid displacement along its normal), m.
    pub joint_opening_m: f64,
    /// Mean outward radial displacement of all rocks in the lower half, m.
    pub lower_rocks_radial_m: f64,
    /// Mean outward radial displacement of the lateral surface (gauge balls), m.
    pub surface_radial_m: f64,
    /// Normal stress on the joint plane, Pa, compression positive: the normal part of
    /// the force the balls below the plane exert on those above through the contacts
    /// and bonds that cross it, over the plane's area in the specimen
    /// ([`crate::monitor::joint_crossing`], [`crate::monitor::plane_area_in_cylinder`]);
    /// `σ sin²θ` for a uniaxial stress σ at θ from the axis.
    pub joint_normal_stress_pa: f64,
    /// Shear stress on the joint plane along its up-dip direction, Pa (the resistance to
    /// the upper side's slip down the dip; `σ sin θ cos θ` under a uniaxial σ).
    pub joint_shear_stress_pa: f64,
    /// Active contacts between balls of rocks on opposite sides of the joint.
    pub rock_contacts_across_joint: usize,
    /// The energy ledger.
    pub energy: EnergyReport,
}

/// The part of the experiment a row belongs to.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// The instantaneous load.
    Load,
    /// Creep with corrosion (equilibria).
    Creep,
    /// After failure: corrosion frozen, platen under displacement control.
    PostFailure,
}

impl Phase {
    /// The label written in the CSV files.
    pub fn label(self) -> &'static str {
        match self {
            Phase::Load => "load",
            Phase::Creep => "creep",
            Phase::PostFailure => "post_failure",
        }
    }
}

/// A stage as run.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct StageRun {
    /// Axial stress, Pa.
    pub stress_pa: f64,
    /// PSC time at the start, s.
    pub start_s: f64,
    /// PSC time at the end, s.
    pub end_s: f64,
    /// How it ended.
    pub end: String,
}

/// summary.json.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CreepSummary {
    /// Crate version.
    pub version: String,
    /// How the run ended.
    pub status: RunStatus,
    /// Specimen type.
    pub specimen_type: String,
    /// Seed.
    pub seed: u64,
    /// FNV-1a hash of the scenario's canonical TOML and its resolved specimen
    /// description ([`crate::procedure::creep::cache::scenario_hash`]).
    pub scenario_hash: String,
    /// Time to failure in PSC time, s (none if it did not fail).
    pub failure_time_s: Option<f64>,
    /// Stage reached (1-based).
    pub stage_reached: usize,
    /// Stages as run.
    pub stages: Vec<StageRun>,
    /// Axial strain at the last equilibrium before failure (or at the end).
    pub axial_strain_at_end: f64,
    /// Lateral strain at the same point.
    pub lateral_strain_at_end: f64,
    /// Volumetric strain at the same point.
    pub volumetric_strain_at_end: f64,
    /// Axial strain at the end of loading.
    pub axial_strain_after_load: f64,
    /// Creep stages from the strain rate.
    pub creep_stages: CreepStages,
    /// UCS of the specimen, Pa.
    pub ucs_pa: f64,
    /// Monitored rocks and their displacement at the last equilibrium.
    pub monitored_rocks: Vec<RockDisplacement>,
    /// Mean outward lateral displacement of the monitored rocks, m.
    pub monitored_mean_lateral_m: f64,
    /// Mean axial displacement of the monitored rocks, m.
    pub monitored_mean_axial_m: f64,
    /// Tension and shear cracks at the end.
    pub cracks: (usize, usize),
    /// Balls.
    pub balls: usize,
    /// Bonds at the start of creep.
    pub bonds: usize,
    /// Corrosion steps.
    pub corrosion_steps: u64,
    /// DEM steps of loading and creep.
    pub dem_steps: u64,
    /// Strain rate of the load stage (platen speed limit over the height), 1/s.
    pub load_strain_rate_per_s: f64,
    /// Bonds broken during the load stage.
    pub bonds_broken_in_loading: usize,
    /// Failure-mode kinematics at the end of the instantaneous load (its last row);
    /// absent from the summaries of builds before it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kinematics_after_load: Option<Kinematics>,
    /// Failure-mode kinematics at the last equilibrium before failure.
    pub kinematics_at_last_equilibrium: Kinematics,
    /// Failure-mode kinematics at the end of the run (after the post-failure stage).
    pub kinematics_at_end: Kinematics,
    /// Cracks by place and by angle to the joint, per phase.
    pub crack_classes: CrackSummary,
    /// The post-failure stage, if one ran.
    pub post_failure: Option<PostFailure>,
    /// The equilibria between corrosion steps: cycles and ratios reached.
    pub equilibrium: EquilibriumSummary,
    /// Wall time of the whole run, s (up to summary.json; the files follow), summed
    /// over its sittings.
    pub wall_time_s: f64,
    /// Command runs the creep run took: 1, or more when it was stopped and resumed
    /// from a checkpoint ([`crate::procedure::creep::checkpoint`]).
    pub sittings: u32,
    /// Source hashes of the builds that ran it (build.rs): one, unless a checkpoint
    /// was resumed by another build (`--resume-other-build`).
    pub builds: Vec<String>,
    /// Wall time per phase, s.
    pub phase_wall_times_s: PhaseTimes,
    /// Eq (2) and eq (7) fitted to the creep curve
    /// ([`crate::creep_law::record::fit_creep_record`]), with the reason for any fit that
    /// failed; none if fitting is switched off.
    pub fits: Option<crate::creep_law::record::CreepFitReport>,
}

/// Wall time per phase of a creep run, s (0 for a phase that did not run or was read
/// from the cache: a cached specimen or UCS costs only its reading).
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct PhaseTimes {
    /// Genesis (or reading the cached specimen).
    pub specimen: f64,
    /// The UCS test (or reading its cache).
    pub ucs: f64,
    /// The instantaneous load stage.
    pub load: f64,
    /// The creep stages to failure.
    pub creep: f64,
    /// The post-failure stage and its snapshots.
    pub post_failure: f64,
    /// The final snapshot and energy row, stage detection and the creep-law fits.
    pub fits: f64,
}

/// Everything a creep run produced (also written to its folder).
#[derive(Clone, Debug)]
pub struct CreepRun {
    /// The specimen it started from.
    pub specimen: Specimen,
    /// The UCS result.
    pub ucs: UcsResult,
    /// History rows, one per equilibrium.
    pub history: Vec<HistoryRow>,
    /// Rock displacements at each history row (same order), by ascending rock id.
    pub rocks: Vec<Vec<RockDisplacement>>,
    /// Every crack with its place and angle to the joint.
    pub crack_classes: Vec<CrackClass>,
    /// Summary.
    pub summary: CreepSummary,
    /// The final state.
    pub world: World,
}

/// The equilibria of a run (summary.json): criterion, cycles per equilibrium and the
/// ratios reached.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct EquilibriumSummary {
    /// The implicit solve's counts (`creep.equilibrium = "implicit"` only): solves,
    /// iterations, factorisations and each kind of fallback to cycling.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub implicit: Option<crate::dem::implicit::ImplicitCounts>,
    /// The criterion and its limits.
    pub criterion: Criterion,
    /// Limit of the average ratio.
    pub average_limit: f64,
    /// Limit of the maximum ratio.
    pub maximum_limit: f64,
    /// Cycles before the first check: under `eq_wave_floor = "every"` the larger of
    /// `psc.min_eq_steps` and the wave-crossing minimum, under `"after_crack"`
    /// `psc.min_eq_steps`.
    pub min_cycles: u64,
    /// One stress-wave crossing of the specimen, in cycles.
    pub wave_crossing_cycles: f64,
    /// Which equilibria run the wave-crossing minimum (`creep.eq_wave_floor`).
    pub wave_floor: WaveFloor,
    /// Cycles an equilibrium runs after a bond breaks before it can pass (0: none;
    /// the wave-crossing minimum under `eq_wave_floor = "after_crack"`).
    pub settle_after_crack_cycles: u64,
    /// Cap: no equilibrium within it is failure.
    pub max_cycles: u64,
    /// Equilibria reached.
    pub count: usize,
    /// Cycles per equilibrium: smallest, median, largest.
    pub cycles_min: u64,
    /// Median cycles per equilibrium.
    pub cycles_median: u64,
    /// Largest cycles per equilibrium.
    pub cycles_max: u64,
    /// Equilibria that passed at the first check.
    pub at_first_check: usize,
    /// Average ratio reached: median and largest over the equilibria.
    pub average_ratio_median: f64,
    /// Largest average ratio reached.
    pub average_ratio_max: f64,
    /// Maximum ratio reached: median and largest over the equilibria.
    pub maximum_ratio_median: f64,
    /// Largest maximum ratio reached.
    pub maximum_ratio_max: f64,
}

/// The failure-mode kinematics of one row (summary.json): the relative movement of the
/// rock groups on either side of the joint, and two measures that do not depend on
/// which rocks moved most.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Kinematics {
    /// Which row.
    pub at: String,
    /// Axial strain there.
    pub axial_strain: f64,
    /// Slip of the upper group down the joint's dip relative to the lower, m.
    pub slip_m: f64,
    /// Opening along the joint normal, m.
    pub opening_m: f64,
    /// `opening / slip` (none when there is no slip).
    pub opening_over_slip: Option<f64>,
    /// Dilatancy angle `atan2(opening, |slip|)`, degrees.
    pub dilatancy_angle_deg: f64,
    /// `slip`, `opening` or `closing`, by [`Kinematics::RULE`].
    pub mode: String,
    /// The classification rule.
    pub rule: String,
    /// Mean outward radial displacement of all lower-half rocks, m.
    pub lower_rocks_radial_m: f64,
    /// Mean outward radial displacement of the lateral surface, m.
    pub surface_radial_m: f64,
    /// Normal stress on the joint plane, Pa ([`HistoryRow::joint_normal_stress_pa`]).
    /// This and the next four are absent from the summaries of builds before them
    /// (issue 29, point 5), so that those still read typed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_normal_stress_pa: Option<f64>,
    /// Up-dip shear stress on the joint plane, Pa.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_shear_stress_pa: Option<f64>,
    /// Active rock-rock contacts across the joint.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rock_contacts_across_joint: Option<usize>,
    /// Joint-band cracks so far that broke in tension.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_band_cracks_tension: Option<usize>,
    /// Joint-band cracks so far that broke in shear.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_band_cracks_shear: Option<usize>,
}

impl Kinematics {
    /// The rule that names the failure mode.
    pub const RULE: &str = "slip if |slip| >= |opening| (|dilatancy angle| <= 45 deg), else \
                            opening if the joint opens, closing if it closes";

    /// The kinematics of row `r`, labelled `at`.
    pub fn of(r: &HistoryRow, at: &str) -> Self {
        let k = crate::monitor::JointKinematics {
            relative: glam::DVec3::ZERO,
            slip: r.joint_slip_m,
            opening: r.joint_opening_m,
        };
        Kinematics {
            at: at.into(),
            axial_strain: r.axial_strain,
            slip_m: k.slip,
            opening_m: k.opening,
            opening_over_slip: (k.slip != 0.0).then(|| k.opening / k.slip),
            dilatancy_angle_deg: k.dilatancy_angle_deg(),
            mode: k.mode().into(),
            rule: Self::RULE.into(),
            lower_rocks_radial_m: r.lower_rocks_radial_m,
            surface_radial_m: r.surface_radial_m,
            joint_normal_stress_pa: Some(r.joint_normal_stress_pa),
            joint_shear_stress_pa: Some(r.joint_shear_stress_pa),
            rock_contacts_across_joint: Some(r.rock_contacts_across_joint),
            joint_band_cracks_tension: Some(r.cracks_joint_band_tension),
            joint_band_cracks_shear: Some(r.cracks_joint_band - r.cracks_joint_band_tension),
        }
    }
}

/// Crack counts of one phase by place and by the angle of the crack plane to the joint.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct CrackCounts {
    /// Cracks in the joint band.
    pub joint_band: usize,
    /// At a rock-matrix interface.
    pub interface: usize,
    /// In the matrix elsewhere.
    pub matrix: usize,
    /// Inside a clustered rock.
    pub rock: usize,
    /// Counts by the angle of the crack plane to the joint in 15° bins: 0-15, ..., 75-90.
    pub angle_bins_15deg: [usize; 6],
    /// Mean angle of the crack plane to the joint, degrees.
    pub mean_angle_deg: Option<f64>,
}

/// Crack classes of a run per phase (summary.json).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct CrackSummary {
    /// During loading.
    pub load: CrackCounts,
    /// During creep.
    pub creep: CrackCounts,
    /// During the post-failure stage.
    pub post_failure: CrackCounts,
}

impl CrackSummary {
    /// Count `cracks` by phase, place and angle to the joint.
    pub fn of(cracks: &[CrackClass]) -> Self {
        use crate::monitor::CrackPlace;
        let mut s = CrackSummary::default();
        let mut sums = [0.0f64; 3];
        for c in cracks {
            let (k, t) = match c.phase {
                Phase::Load => (0, &mut s.load),
                Phase::Creep => (1, &mut s.creep),
                Phase::PostFailure => (2, &mut s.post_failure),
            };
            match c.place {
                CrackPlace::JointBand => t.joint_band += 1,
                CrackPlace::Interface => t.interface += 1,
                CrackPlace::Matrix => t.matrix += 1,
                CrackPlace::Rock => t.rock += 1,
            }
            t.angle_bins_15deg[((c.angle_to_joint_deg / 15.0) as usize).min(5)] += 1;
            sums[k] += c.angle_to_joint_deg;
        }
        for (k, t) in [&mut s.load, &mut s.creep, &mut s.post_failure]
            .into_iter()
            .enumerate()
        {
            let n = t.joint_band + t.interface + t.matrix + t.rock;
            t.mean_angle_deg = (n > 0).then(|| sums[k] / n as f64);
        }
        s
    }
}
/// Creep-stage boundaries detected from the strain rate (PSC time, s; see
/// [`crate::procedure::creep::detect_stages`]).
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct CreepStages {
    /// End of decelerating (primary) creep.
    pub primary_end_s: Option<f64>,
    /// Start of accelerating (tertiary) creep.
    pub tertiary_start_s: Option<f64>,
    /// The smallest strain rate (steady creep), 1/s.
    pub min_rate_per_s: Option<f64>,
    /// Mean strain rate over the first fifth of the creep time, 1/s.
    pub early_rate_per_s: Option<f64>,
    /// Mean strain rate over the last fifth before failure, 1/s.
    pub late_rate_per_s: Option<f64>,
}

/// How the post-failure stage went (summary.json).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct PostFailure {
    /// DEM step at its start (the boundary between creep and post-failure).
    pub start_step: u64,
    /// History row index of its first row.
    pub start_row: usize,
    /// Axial strain at its start.
    pub start_axial_strain: f64,
    /// Platen speed, m/s.
    pub platen_speed_m_s: f64,
    /// Extra axial strain reached.
    pub extra_axial_strain: f64,
    /// Cycles run.
    pub cycles: u64,
    /// DEM time the stage ran, s.
    pub dem_time_s: f64,
    /// Cracks during the stage.
    pub cracks: usize,
    /// `strain target reached` or `cycle cap reached`.
    pub end: String,
}
/// One classified crack (crack_classes.csv).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
pub struct CrackClass {
    /// DEM step of the break.
    pub step: u64,
    /// PSC time of the break, s.
    pub psc_time_s: f64,
    /// Load, creep or post-failure.
    pub phase: Phase,
    /// Where it is.
    pub place: CrackPlace,
    /// Angle of the crack plane to the joint plane, degrees.
    pub angle_to_joint_deg: f64,
    /// Tension (true) or shear.
    pub tension: bool,
}

/// The creep curve as [`crate::creep_law::record::fit_creep_record`] takes it: time from the end of loading, total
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

/// Which equilibria of the creep stage must run `eq_min_wave_crossings` stress-wave
/// crossings.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WaveFloor {
    /// Every equilibrium runs the crossings before its first check. The default (C14
    /// in VALIDATION.md).
    #[default]
    Every,
    /// Only an equilibrium in which (or in whose corrosion step) a bond broke: it
    /// cannot pass until the crossings have run since the last break. The others are
    /// checked from `psc.min_eq_steps` on, and are left to the ratio test, so pair this
    /// with `psc.criterion = "both"` (the maximum ratio sees a body left unbalanced).
    /// About three times faster; its seed means agree with the default's, but single
    /// seeds can take another branch (C14).
    AfterCrack,
}

/// How a creep run ended: summary.json's `status`, written (and read back) as the
/// sentence [`std::fmt::Display`] gives, which earlier builds wrote as free text.
#[derive(Clone, Debug, PartialEq)]
pub enum RunStatus {
    /// Creep failure: a lost equilibrium (PSC's rule) or the strain limit.
    Failed,
    /// The corrosion-step limit (`creep.psc.max_psc_steps`) stopped the run.
    StepLimit,
    /// No bond above σ_a in a stage without an end: the static-fatigue limit.
    StaticFatigueLimit,
    /// Every stage ran to its end without failure.
    StagesEnded,
    /// The instantaneous load found no equilibrium at the stage stress.
    LoadingFailed {
        /// The stress, Pa (read back at the printed precision, 1 kPa).
        stress_pa: f64,
        /// The cycle cap it ran to (`creep.max_load_steps`).
        max_cycles: u64,
    },
}

impl RunStatus {
    const FAILED: &str = "failed";
    const STEP_LIMIT: &str = "stopped: corrosion-step limit reached";
    const STATIC_FATIGUE: &str = "no failure: static-fatigue limit (no bond above sigma_a)";
    const STAGES_ENDED: &str = "no failure: all stages ended";
    const LOADING: (&str, &str, &str) = (
        "failed during loading: no equilibrium at ",
        " MPa within ",
        " cycles",
    );

    /// Whether the run failed in creep.
    pub fn failed(&self) -> bool {
        matches!(self, RunStatus::Failed)
    }
}

impl std::fmt::Display for RunStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunStatus::Failed => f.write_str(Self::FAILED),
            RunStatus::StepLimit => f.write_str(Self::STEP_LIMIT),
            RunStatus::StaticFatigueLimit => f.write_str(Self::STATIC_FATIGUE),
            RunStatus::StagesEnded => f.write_str(Self::STAGES_ENDED),
            RunStatus::LoadingFailed {
                stress_pa,
                max_cycles,
            } => {
                let (a, b, c) = Self::LOADING;
                write!(f, "{a}{:.3}{b}{max_cycles}{c}", stress_pa / 1e6)
            }
        }
    }
}

impl std::str::FromStr for RunStatus {
    type Err = String;

    fn from_str(s: &str) -> std::result::Result<Self, String> {
        Ok(match s {
            Self::FAILED => RunStatus::Failed,
            Self::STEP_LIMIT => RunStatus::StepLimit,
            Self::STATIC_FATIGUE => RunStatus::StaticFatigueLimit,
            Self::STAGES_ENDED => RunStatus::StagesEnded,
            _ => {
                let (a, b, c) = Self::LOADING;
                let loading = s
                    .strip_prefix(a)
                    .and_then(|r| r.strip_suffix(c))
                    .and_then(|r| r.split_once(b))
                    .and_then(|(mpa, n)| Some((mpa.parse::<f64>().ok()?, n.parse().ok()?)));
                let Some((mpa, max_cycles)) = loading else {
                    return Err(format!(
                        "unknown run status {s:?}; accepted: {:?}, {:?}, {:?}, {:?} or \
                         \"{a}<MPa>{b}<cycles>{c}\"",
                        Self::FAILED,
                        Self::STEP_LIMIT,
                        Self::STATIC_FATIGUE,
                        Self::STAGES_ENDED
                    ));
                };
                RunStatus::LoadingFailed {
                    stress_pa: mpa * 1e6,
                    max_cycles,
                }
            }
        })
    }
}

impl Serialize for RunStatus {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for RunStatus {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let text = String::deserialize(d)?;
        text.parse().map_err(serde::de::Error::custom)
    }
}

/// A loading outcome as the checkpoint keeps it: the empty string for "loaded" (none),
/// else the status sentence (the layout of earlier builds' checkpoints).
pub mod optional_status {
    use super::RunStatus;
    use serde::{Deserialize, Deserializer, Serializer};

    /// Write `None` as `""`, a status as its sentence.
    pub fn serialize<S: Serializer>(v: &Option<RunStatus>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            None => s.serialize_str(""),
            Some(st) => s.collect_str(st),
        }
    }

    /// Read `""` as `None`, anything else as a status sentence.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<RunStatus>, D::Error> {
        let text = String::deserialize(d)?;
        if text.is_empty() {
            return Ok(None);
        }
        text.parse().map(Some).map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::RunStatus;

    /// Every status reads back from the sentence it writes, and the sentences are the
    /// ones earlier builds wrote (summary.json files of older runs read typed).
    #[test]
    fn run_status_round_trips_through_its_sentence() {
        let all = [
            (RunStatus::Failed, "failed"),
            (
                RunStatus::StepLimit,
                "stopped: corrosion-step limit reached",
            ),
            (
                RunStatus::StaticFatigueLimit,
                "no failure: static-fatigue limit (no bond above sigma_a)",
            ),
            (RunStatus::StagesEnded, "no failure: all stages ended"),
            (
                RunStatus::LoadingFailed {
                    stress_pa: 5.2e6,
                    max_cycles: 200000,
                },
                "failed during loading: no equilibrium at 5.200 MPa within 200000 cycles",
            ),
        ];
        for (st, text) in all {
            assert_eq!(st.to_string(), text);
            assert_eq!(text.parse::<RunStatus>().unwrap(), st);
            let json = serde_json::to_string(&st).unwrap();
            assert_eq!(serde_json::from_str::<RunStatus>(&json).unwrap(), st);
        }
        let e = "done".parse::<RunStatus>().unwrap_err();
        assert!(e.contains("unknown run status \"done\""), "{e}");
    }
}
