//! What a specimen is made of: the typed, validated description that genesis
//! ([`crate::specimen::genesis`]) turns into a [`crate::world::World`].
//!
//! Everything is SI. The presets follow the paper's section 2.2 (φ75 × 150 mm
//! cylinders, waste rocks with 5-10 mm gaps, a centre joint at 40-50° (Type-I) or
//! 60-70° (Type-II) from the specimen axis) and its Table 1 (see VALIDATION.md, "Table 1
//! mapping", for how each printed value maps onto a parameter). The resolution presets
//! scale the ball size, and with it the rock gaps and sizes, so that a gap always holds
//! at least one cement-tailings ball across.

use crate::error::{Error, Result};
use crate::world::bond::{BondMaterial, LinearAtBonding};
use crate::world::material::{Material, Stiffness};
use serde::{Deserialize, Serialize};

/// Specimen type (paper, Fig. 2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
pub enum SpecimenType {
    /// Steep centre joint (40-50° from the axis), rocks left and right: slip.
    #[serde(rename = "I")]
    #[value(name = "I", alias = "i", alias = "1")]
    I,
    /// Flat centre joint (60-70° from the axis), rocks above and below: tension.
    #[serde(rename = "II")]
    #[value(name = "II", alias = "ii", alias = "2")]
    II,
}

impl SpecimenType {
    /// The paper's range of the joint angle from the axis, degrees.
    pub fn angle_range_deg(self) -> (f64, f64) {
        match self {
            SpecimenType::I => (40.0, 50.0),
            SpecimenType::II => (60.0, 70.0),
        }
    }
    /// Label as printed.
    pub fn label(self) -> &'static str {
        match self {
            SpecimenType::I => "I",
            SpecimenType::II => "II",
        }
    }
}

/// Resolution preset.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum Resolution {
    /// About a thousand balls: a full creep run to failure in seconds (tests).
    Test,
    /// About four thousand balls: the main job, minutes on 2 cores.
    Default,
    /// About twenty thousand balls, close to PFC practice.
    Fine,
}

/// How waste rocks are modelled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum RockModel {
    /// Rigid clumps of pebbles (the paper's "clump functions"): rocks cannot crack.
    Clump,
    /// Balls bonded with the phyllite bond: rocks can crack.
    Cluster,
}

/// A Table 1 material for homogeneous specimens.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum HomogeneousMaterial {
    /// Cement-tailings backfill particles and bonds.
    Cement,
    /// Phyllite (waste rock) particles and bonds.
    Phyllite,
}

/// How the joint angle is measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AngleFrom {
    /// From the specimen axis (the convention argued in VALIDATION.md).
    Axis,
    /// From the horizontal (end) plane: angle = 90° − angle from the axis.
    Horizontal,
}

/// Genesis controls (FishTank-like; `shared/reference/pfc-psc.md` §5).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GenesisControls {
    /// Radii of the initial cloud as a fraction of the final radii.
    pub initial_radius_fraction: f64,
    /// Number of radius-expansion stages.
    pub expansion_stages: u32,
    /// Cycles per expansion stage.
    pub steps_per_stage: u64,
    /// Equilibrium ratio that ends each equilibration.
    pub equilibrium_ratio: f64,
    /// Cap on the cycles of each equilibration.
    pub max_equilibrium_steps: u64,
    /// A ball with fewer neighbours within the installation gap than this is a floater.
    pub floater_contacts: u32,
    /// Time-step safety factor during genesis.
    pub timestep_safety: f64,
}

impl Default for GenesisControls {
    fn default() -> Self {
        GenesisControls {
            initial_radius_fraction: 0.6,
            expansion_stages: 8,
            steps_per_stage: 300,
            equilibrium_ratio: 1e-3,
            max_equilibrium_steps: 10_000,
            floater_contacts: 3,
            timestep_safety: 0.5,
        }
    }
}

/// A specimen: geometry, particles, rocks, joint, materials and genesis controls.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpecimenSpec {
    /// Type-I or Type-II.
    pub specimen_type: SpecimenType,
    /// Resolution preset the spec was made from (informative).
    pub resolution: Resolution,
    /// Seed of every random choice of genesis.
    pub seed: u64,
    /// Specimen radius, m.
    pub radius_m: f64,
    /// Specimen height, m.
    pub height_m: f64,
    /// Smallest ball radius, m (radii uniform in `[R_min, ratio R_min]`).
    pub ball_radius_min_m: f64,
    /// Largest over smallest ball radius.
    pub ball_radius_ratio: f64,
    /// Target porosity `1 − Σ V_ball / V_vessel` of the radius expansion.
    pub porosity: f64,
    /// Low isotropic stress the packing is then brought to by grain scaling, Pa.
    pub isotropic_stress_pa: f64,
    /// Joint angle, degrees, measured as `angle_from` says.
    pub joint_angle_deg: f64,
    /// Convention of `joint_angle_deg`.
    pub angle_from: AngleFrom,
    /// Thickness of the cement-tailings joint band, m.
    pub joint_thickness_m: f64,
    /// Fraction of the joint's trace across the specimen that the band covers (0, 1].
    pub joint_penetration: f64,
    /// Rock model.
    pub rock_model: RockModel,
    /// Mean equivalent diameter of a rock, m.
    pub rock_size_m: f64,
    /// Smallest gap between neighbouring rocks, m.
    pub rock_gap_min_m: f64,
    /// Largest gap between neighbouring rocks, m.
    pub rock_gap_max_m: f64,
    /// Target rock volume fraction of the specimen.
    pub rock_volume_fraction: f64,
    /// Bond installation gap as a fraction of the smallest ball radius.
    pub install_gap_ratio: f64,
    /// Linear part of overlapping pairs at bonding.
    pub linear_at_bonding: LinearAtBonding,
    /// Waste-rock (phyllite) particles.
    pub phyllite: Material,
    /// Cement-tailings particles.
    pub cement: Material,
    /// Bonds inside a bonded-cluster rock.
    pub phyllite_bond: BondMaterial,
    /// Bonds of the cement-tailings matrix, and between rock and matrix.
    pub cement_bond: BondMaterial,
    /// Friction of the platens (and of the vessel, which has no shear stiffness).
    pub platen_friction: f64,
    /// Genesis controls.
    #[serde(default)]
    pub genesis: GenesisControls,
}

/// Table 1 phyllite particles: PFC4 ball modulus 33.5 GPa, kn/ks = 1.0, μ = 0.6; density
/// 2750 kg/m³ (not in the paper: a typical phyllite).
pub fn table1_phyllite_particles() -> Material {
    Material {
        name: "phyllite".into(),
        density: 2750.0,
        friction: 0.6,
        stiffness: Stiffness::BallModulus {
            emod_pa: 33.5e9,
            kratio: 1.0,
        },
    }
}

/// Table 1 cement-tailings particles: PFC4 ball modulus 7.0 GPa, kn/ks = 0.8, μ = 0.4;
/// density 2000 kg/m³ (not in the paper: a typical cemented tailings backfill).
pub fn table1_cement_particles() -> Material {
    Material {
        name: "cement-tailings".into(),
        density: 2000.0,
        friction: 0.4,
        stiffness: Stiffness::BallModulus {
            emod_pa: 7.0e9,
            kratio: 0.8,
        },
    }
}

impl SpecimenSpec {
    /// The preset for a type and resolution (seed 1).
    pub fn preset(specimen_type: SpecimenType, resolution: Resolution) -> Self {
        // Ball size, and rock gaps and sizes scaled so a gap holds a ball across.
        // The porosity is set near the jamming point of a frictionless packing of this
        // size in the vessel (wall effects raise it in small specimens), so the low
        // isotropic stress is reached with little grain scaling.
        let (rmin, gap_min, gap_max, rock, porosity) = match resolution {
            Resolution::Test => (3.4e-3, 9.0e-3, 18.0e-3, 40.0e-3, 0.42),
            Resolution::Default => (2.2e-3, 6.0e-3, 12.0e-3, 30.0e-3, 0.40),
            Resolution::Fine => (1.25e-3, 5.0e-3, 10.0e-3, 25.0e-3, 0.385),
        };
        let (lo, hi) = specimen_type.angle_range_deg();
        SpecimenSpec {
            specimen_type,
            resolution,
            seed: 1,
            radius_m: 0.0375,
            height_m: 0.150,
            ball_radius_min_m: rmin,
            ball_radius_ratio: 1.66,
            porosity,
            isotropic_stress_pa: 1e5,
            joint_angle_deg: 0.5 * (lo + hi),
            angle_from: AngleFrom::Axis,
            joint_thickness_m: gap_max,
            joint_penetration: 0.8,
            rock_model: RockModel::Clump,
            rock_size_m: rock,
            rock_gap_min_m: gap_min,
            rock_gap_max_m: gap_max,
            rock_volume_fraction: 0.35,
            install_gap_ratio: 0.1,
            linear_at_bonding: LinearAtBonding::Keep,
            phyllite: table1_phyllite_particles(),
            cement: table1_cement_particles(),
            phyllite_bond: BondMaterial::table1_phyllite(),
            cement_bond: BondMaterial::table1_cement_tailings(),
            platen_friction: 0.0,
            genesis: GenesisControls::default(),
        }
    }

    /// A homogeneous specimen of one Table 1 material (no rocks, no joint band): all
    /// balls and bonds are `material`'s. For calibrating each material alone.
    pub fn homogeneous(material: HomogeneousMaterial, resolution: Resolution) -> Self {
        let mut s = SpecimenSpec::preset(SpecimenType::I, resolution);
        s.rock_volume_fraction = 0.0;
        if material == HomogeneousMaterial::Phyllite {
            s.cement = s.phyllite.clone();
            s.cement_bond = s.phyllite_bond.clone();
        }
        s
    }

    /// The joint angle from the specimen axis, radians.
    pub fn joint_angle_from_axis(&self) -> f64 {
        match self.angle_from {
            AngleFrom::Axis => self.joint_angle_deg.to_radians(),
            AngleFrom::Horizontal => (90.0 - self.joint_angle_deg).to_radians(),
        }
    }

    /// Check every field's range; `origin` names the source in errors.
    pub fn validate(&self, origin: &str) -> Result<()> {
        let err = |field: &str, message: String| Error::Scenario {
            file: origin.into(),
            field: format!("specimen.{field}"),
            message,
        };
        let positive = |field: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(err(
                    field,
                    format!("{v} is out of range; accepted: a finite value > 0"),
                ))
            }
        };
        positive("radius_m", self.radius_m)?;
        positive("height_m", self.height_m)?;
        positive("ball_radius_min_m", self.ball_radius_min_m)?;
        positive("rock_size_m", self.rock_size_m)?;
        positive("joint_thickness_m", self.joint_thickness_m)?;
        positive("isotropic_stress_pa", self.isotropic_stress_pa)?;
        if !(self.ball_radius_ratio >= 1.0 && self.ball_radius_ratio <= 10.0) {
            return Err(err(
                "ball_radius_ratio",
                format!(
                    "{} is out of range; accepted: 1 to 10",
                    self.ball_radius_ratio
                ),
            ));
        }
        let rmax = self.ball_radius_min_m * self.ball_radius_ratio;
        if rmax * 4.0 > self.radius_m || rmax * 4.0 > self.height_m {
            return Err(err(
                "ball_radius_min_m",
                format!(
                    "balls up to {rmax} m do not fit a specimen of radius {} m and height {} m \
                     (accepted: largest ball radius at most a quarter of either)",
                    self.radius_m, self.height_m
                ),
            ));
        }
        if !(self.porosity > 0.2 && self.porosity < 0.8) {
            return Err(err(
                "porosity",
                format!(
                    "{} is out of range; accepted: 0.2 to 0.8 (exclusive)",
                    self.porosity
                ),
            ));
        }
        if !(self.joint_angle_deg >= 0.0 && self.joint_angle_deg <= 90.0) {
            return Err(err(
                "joint_angle_deg",
                format!(
                    "{} is out of range; accepted: 0 to 90",
                    self.joint_angle_deg
                ),
            ));
        }
        if !(self.joint_penetration > 0.0 && self.joint_penetration <= 1.0) {
            return Err(err(
                "joint_penetration",
                format!(
                    "{} is out of range; accepted: (0, 1]",
                    self.joint_penetration
                ),
            ));
        }
        if !(self.rock_gap_min_m > 0.0 && self.rock_gap_max_m >= self.rock_gap_min_m) {
            return Err(err(
                "rock_gap_min_m",
                format!(
                    "gaps [{}, {}] m are out of range; accepted: 0 < min <= max",
                    self.rock_gap_min_m, self.rock_gap_max_m
                ),
            ));
        }
        if !(self.rock_volume_fraction >= 0.0 && self.rock_volume_fraction < 0.9) {
            return Err(err(
                "rock_volume_fraction",
                format!(
                    "{} is out of range; accepted: 0 to 0.9 (exclusive)",
                    self.rock_volume_fraction
                ),
            ));
        }
        if !(self.install_gap_ratio >= 0.0 && self.install_gap_ratio <= 1.0) {
            return Err(err(
                "install_gap_ratio",
                format!(
                    "{} is out of range; accepted: 0 to 1",
                    self.install_gap_ratio
                ),
            ));
        }
        if !(self.platen_friction >= 0.0 && self.platen_friction.is_finite()) {
            return Err(err(
                "platen_friction",
                format!("{} is out of range; accepted: >= 0", self.platen_friction),
            ));
        }
        for (name, m) in [("phyllite", &self.phyllite), ("cement", &self.cement)] {
            if !(m.density > 0.0 && m.density.is_finite()) {
                return Err(err(
                    &format!("{name}.density"),
                    format!("{} is out of range; accepted: > 0", m.density),
                ));
            }
            if !(m.friction >= 0.0 && m.friction.is_finite()) {
                return Err(err(
                    &format!("{name}.friction"),
                    format!("{} is out of range; accepted: >= 0", m.friction),
                ));
            }
        }
        let g = &self.genesis;
        if !(g.initial_radius_fraction > 0.0 && g.initial_radius_fraction <= 1.0) {
            return Err(err(
                "genesis.initial_radius_fraction",
                format!(
                    "{} is out of range; accepted: (0, 1]",
                    g.initial_radius_fraction
                ),
            ));
        }
        if g.expansion_stages == 0 {
            return Err(err(
                "genesis.expansion_stages",
                "0 is out of range; accepted: >= 1".into(),
            ));
        }
        if !(g.timestep_safety > 0.0 && g.timestep_safety <= 1.0) {
            return Err(err(
                "genesis.timestep_safety",
                format!("{} is out of range; accepted: (0, 1]", g.timestep_safety),
            ));
        }
        Ok(())
    }
}
