//! What a specimen is made of: the typed, validated description that genesis
//! ([`crate::specimen::genesis`]) turns into a [`crate::dem::world::World`].
//!
//! Everything is SI. The presets follow the paper's section 2.2 (φ75 × 150 mm
//! cylinders, waste rocks with 5-10 mm gaps, a centre joint at 40-50° (Type-I) or
//! 60-70° (Type-II) from the specimen axis) and its Table 1 (see VALIDATION.md, "Table 1
//! mapping", for how each printed value maps onto a parameter). The resolution presets
//! scale the ball size, and with it the rock gaps and sizes, so that a gap always holds
//! at least one cement-tailings ball across.

use crate::dem::world::bond::{BondMaterial, LinearAtBonding};
use crate::dem::world::material::{Material, Stiffness};
use crate::error::Result;
use crate::validate::{self, BondFieldNames, MAX_BALLS, MAX_ITEMS, MAX_STEPS, Range, Validator};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// One value's spellings: its name, the other spellings accepted for it, and a
/// one-line description (its doc's summary) that `--help` lists.
#[derive(Clone, Copy, Debug)]
pub struct Spelling<T> {
    /// The value.
    pub value: T,
    /// Its name (what [`fmt::Display`] writes).
    pub name: &'static str,
    /// Other spellings accepted for it.
    pub aliases: &'static [&'static str],
    /// One line on what it is.
    pub help: &'static str,
}

/// A closed set of values with fixed spellings (the command line's). [`FromStr`]
/// accepts exactly the names and aliases, case sensitive; [`fmt::Display`] writes the
/// name.
pub trait Spellings: Copy + PartialEq + 'static {
    /// What a value is, for error messages (e.g. "specimen type").
    const WHAT: &'static str;
    /// Every value's spellings, in the order they are listed.
    const SPELLINGS: &'static [Spelling<Self>];
    /// The value's name.
    fn name(self) -> &'static str {
        Self::SPELLINGS
            .iter()
            .find(|s| s.value == self)
            .map_or("", |s| s.name)
    }
}

/// A spelling that names no value of a [`Spellings`] set.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownSpelling {
    /// The text given.
    pub given: String,
    /// What a value is ([`Spellings::WHAT`]).
    pub what: &'static str,
    /// The accepted names ([`Spellings::name`] of every value).
    pub accepted: Vec<&'static str>,
}

impl fmt::Display for UnknownSpelling {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "`{}` is not a {}; accepted: {}",
            self.given,
            self.what,
            self.accepted.join(", ")
        )
    }
}

impl std::error::Error for UnknownSpelling {}

/// The value of `T` that `text` spells (its name or an alias, case sensitive).
pub fn parse_spelling<T: Spellings>(text: &str) -> std::result::Result<T, UnknownSpelling> {
    T::SPELLINGS
        .iter()
        .find(|s| s.name == text || s.aliases.contains(&text))
        .map(|s| s.value)
        .ok_or_else(|| UnknownSpelling {
            given: text.to_string(),
            what: T::WHAT,
            accepted: T::SPELLINGS.iter().map(|s| s.name).collect(),
        })
}

/// [`FromStr`] through [`parse_spelling`] and [`fmt::Display`] through
/// [`Spellings::name`], for each type listed.
macro_rules! spelled {
    ($($t:ty),+) => {$(
        impl FromStr for $t {
            type Err = UnknownSpelling;
            fn from_str(text: &str) -> std::result::Result<Self, UnknownSpelling> {
                parse_spelling(text)
            }
        }
        impl fmt::Display for $t {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.name())
            }
        }
    )+};
}

spelled!(SpecimenType, Resolution, RockModel, HomogeneousMaterial);

/// Specimen type (paper, Fig. 2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum SpecimenType {
    /// Steep centre joint (40-50° from the axis), rocks left and right: slip.
    #[serde(rename = "I")]
    I,
    /// Flat centre joint (60-70° from the axis), rocks above and below: tension.
    #[serde(rename = "II")]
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

impl Spellings for SpecimenType {
    const WHAT: &'static str = "specimen type";
    const SPELLINGS: &'static [Spelling<Self>] = &[
        Spelling {
            value: SpecimenType::I,
            name: "I",
            aliases: &["i", "1"],
            help: "Steep centre joint (40-50° from the axis), rocks left and right: slip",
        },
        Spelling {
            value: SpecimenType::II,
            name: "II",
            aliases: &["ii", "2"],
            help: "Flat centre joint (60-70° from the axis), rocks above and below: tension",
        },
    ];
}

/// Resolution preset.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Resolution {
    /// About a thousand balls: a full creep run to failure in one to three minutes (tests).
    Test,
    /// About four thousand balls: the main job, about 20 minutes on one core.
    Default,
    /// About twenty thousand balls, close to PFC practice.
    Fine,
}

impl Resolution {
    /// The PSC β₂ of this resolution's presets: calibrated per resolution against one
    /// target, a Type-I specimen under 0.8 of its UCS failing in one day of PSC time
    /// (VALIDATION.md, "PSC time scale"). At one β₂ the time to failure changes with the
    /// resolution (the bonds' stress ratios do), so the presets keep the time scale by
    /// each carrying its own calibrated β₂; β₁ is Table 1's at every resolution. The fine
    /// preset is not calibrated (one fine trial takes about an hour): it takes the
    /// default's value.
    pub fn calibrated_beta2(self) -> f64 {
        match self {
            Resolution::Test => crate::dem::world::bond::BETA2_TEST_RESOLUTION,
            Resolution::Default | Resolution::Fine => {
                crate::dem::world::bond::BETA2_DEFAULT_RESOLUTION
            }
        }
    }
}

impl Spellings for Resolution {
    const WHAT: &'static str = "resolution";
    const SPELLINGS: &'static [Spelling<Self>] = &[
        Spelling {
            value: Resolution::Test,
            name: "test",
            aliases: &[],
            help: "About a thousand balls: a full creep run to failure in one to three minutes \
                   (tests)",
        },
        Spelling {
            value: Resolution::Default,
            name: "default",
            aliases: &[],
            help: "About four thousand balls: the main job, about 20 minutes on one core",
        },
        Spelling {
            value: Resolution::Fine,
            name: "fine",
            aliases: &[],
            help: "About twenty thousand balls, close to PFC practice",
        },
    ];
}

/// How waste rocks are modelled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RockModel {
    /// Rigid clumps of pebbles (the paper's "clump functions"): rocks cannot crack.
    Clump,
    /// Balls bonded with the phyllite bond: rocks can crack.
    Cluster,
}

impl Spellings for RockModel {
    const WHAT: &'static str = "rock model";
    const SPELLINGS: &'static [Spelling<Self>] = &[
        Spelling {
            value: RockModel::Clump,
            name: "clump",
            aliases: &[],
            help: "Rigid clumps of pebbles (the paper's \"clump functions\"): rocks cannot crack",
        },
        Spelling {
            value: RockModel::Cluster,
            name: "cluster",
            aliases: &[],
            help: "Balls bonded with the phyllite bond: rocks can crack",
        },
    ];
}

/// A Table 1 material for homogeneous specimens.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HomogeneousMaterial {
    /// Cement-tailings backfill particles and bonds.
    Cement,
    /// Phyllite (waste rock) particles and bonds.
    Phyllite,
}

impl Spellings for HomogeneousMaterial {
    const WHAT: &'static str = "homogeneous material";
    const SPELLINGS: &'static [Spelling<Self>] = &[
        Spelling {
            value: HomogeneousMaterial::Cement,
            name: "cement",
            aliases: &[],
            help: "Cement-tailings backfill particles and bonds",
        },
        Spelling {
            value: HomogeneousMaterial::Phyllite,
            name: "phyllite",
            aliases: &[],
            help: "Phyllite (waste rock) particles and bonds",
        },
    ];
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
    /// Storage order of the balls from bonding on (not written when `generation`, so
    /// descriptions and hashes made before the field existed are unchanged).
    #[serde(skip_serializing_if = "BallOrder::is_generation")]
    pub ball_order: BallOrder,
}

/// Storage order of a specimen's ball table ([`crate::dem::world::order`]). It changes no
/// physics: the same balls, bonds and strengths (drawn by ball id), stored in another
/// order. It changes the order of floating-point sums (the force loop's, a clump's mass
/// properties), so the two orders agree to rounding at first and, like any two runs of
/// a chaotic system, part later (VALIDATION.md, row S9).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BallOrder {
    /// The order of creation (random with respect to position): the test and default
    /// presets', whose records were made in it; at their 1 000-4 000 balls the working
    /// set fits the caches and the order costs nothing.
    #[default]
    Generation,
    /// Z-curve order of cells one largest ball diameter wide, set when the floaters are
    /// gone and before bonds and clumps are made: the fine preset's (20 000 balls, where
    /// the order of creation doubles the cost per cycle).
    Spatial,
}

impl BallOrder {
    /// Is this the order of creation (the default)?
    pub fn is_generation(&self) -> bool {
        *self == BallOrder::Generation
    }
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
            ball_order: BallOrder::Generation,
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
            phyllite_bond: BondMaterial::table1_phyllite()
                .with_beta2(resolution.calibrated_beta2()),
            cement_bond: BondMaterial::table1_cement_tailings()
                .with_beta2(resolution.calibrated_beta2()),
            platen_friction: 0.0,
            genesis: GenesisControls {
                ball_order: match resolution {
                    Resolution::Fine => BallOrder::Spatial,
                    Resolution::Test | Resolution::Default => BallOrder::Generation,
                },
                ..GenesisControls::default()
            },
        }
    }

    /// A homogeneous specimen of one Table 1 material (no rocks, no joint band): all
    /// balls and bonds are `material`'s. For calibrating each material alone.
    pub fn homogeneous(material: HomogeneousMaterial, resolution: Resolution) -> Self {
        SpecimenSpec::preset(SpecimenType::I, resolution).into_homogeneous(material)
    }

    /// This description made homogeneous in one of its materials (its own, which may
    /// come from a material file): no rocks, and every ball and bond `material`'s.
    pub fn into_homogeneous(mut self, material: HomogeneousMaterial) -> Self {
        self.rock_volume_fraction = 0.0;
        if material == HomogeneousMaterial::Phyllite {
            self.cement = self.phyllite.clone();
            self.cement_bond = self.phyllite_bond.clone();
        }
        self
    }

    /// The joint angle from the specimen axis, radians.
    pub fn joint_angle_from_axis(&self) -> f64 {
        match self.angle_from {
            AngleFrom::Axis => self.joint_angle_deg.to_radians(),
            AngleFrom::Horizontal => (90.0 - self.joint_angle_deg).to_radians(),
        }
    }

    /// Check every field's range; `origin` names the source in errors, and fields are
    /// named `specimen.<field>`.
    pub fn validate(&self, origin: &str) -> Result<()> {
        self.check(&Validator::new(origin).at("specimen"))
    }

    /// Check every field's range at node `v` (e.g. `specimen.overrides` of a creep
    /// scenario), with the one validator of every description ([`crate::validate`]).
    pub fn check(&self, v: &Validator) -> Result<()> {
        v.real("radius_m", self.radius_m, Range::POSITIVE)?;
        v.real("height_m", self.height_m, Range::POSITIVE)?;
        v.real("ball_radius_min_m", self.ball_radius_min_m, Range::POSITIVE)?;
        v.real(
            "ball_radius_ratio",
            self.ball_radius_ratio,
            Range::closed(1.0, 10.0),
        )?;
        self.check_ball_count(v)?;
        v.real(
            "isotropic_stress_pa",
            self.isotropic_stress_pa,
            Range::POSITIVE,
        )?;
        v.real(
            "joint_angle_deg",
            self.joint_angle_deg,
            Range::closed(0.0, 90.0),
        )?;
        v.real("joint_thickness_m", self.joint_thickness_m, Range::POSITIVE)?;
        v.real("joint_penetration", self.joint_penetration, Range::UNIT)?;
        v.real("rock_size_m", self.rock_size_m, Range::POSITIVE)?;
        v.real("rock_gap_min_m", self.rock_gap_min_m, Range::POSITIVE)?;
        v.real(
            "rock_gap_max_m",
            self.rock_gap_max_m,
            Range::at_least(self.rock_gap_min_m),
        )?;
        v.real(
            "rock_volume_fraction",
            self.rock_volume_fraction,
            Range::closed_open(0.0, 0.9),
        )?;
        v.real(
            "install_gap_ratio",
            self.install_gap_ratio,
            Range::closed(0.0, 1.0),
        )?;
        validate::material(&v.at("phyllite"), &self.phyllite, "density", true)?;
        validate::material(&v.at("cement"), &self.cement, "density", true)?;
        validate::bond_material(
            &v.at("phyllite_bond"),
            &self.phyllite_bond,
            &BondFieldNames::SPECIMEN,
        )?;
        validate::bond_material(
            &v.at("cement_bond"),
            &self.cement_bond,
            &BondFieldNames::SPECIMEN,
        )?;
        v.real("platen_friction", self.platen_friction, Range::NON_NEGATIVE)?;
        self.genesis.check(&v.at("genesis"))
    }

    /// The ball sizes against the specimen, for [`SpecimenSpec::check`]: the largest ball
    /// against the specimen's radius and height, the porosity, and the ball count genesis
    /// would create against [`MAX_BALLS`].
    fn check_ball_count(&self, v: &Validator) -> Result<()> {
        let rmax = self.ball_radius_min_m * self.ball_radius_ratio;
        if rmax * 4.0 > self.radius_m || rmax * 4.0 > self.height_m {
            return Err(v.error(
                "ball_radius_min_m",
                format!(
                    "balls up to {rmax} m do not fit a specimen of radius {} m and height {} m \
                     (accepted: largest ball radius at most a quarter of either)",
                    self.radius_m, self.height_m
                ),
            ));
        }
        v.real("porosity", self.porosity, Range::open(0.2, 0.8))?;
        // The ball count genesis would create: the vessel's solid volume over the mean
        // ball volume of radii uniform in [R_min, ratio R_min].
        let (r0, r1) = (self.ball_radius_min_m, rmax);
        let mean_r3 = if r1 > r0 {
            (r1.powi(4) - r0.powi(4)) / (4.0 * (r1 - r0))
        } else {
            r0.powi(3)
        };
        let balls =
            (1.0 - self.porosity) * self.radius_m.powi(2) * self.height_m / ((4.0 / 3.0) * mean_r3);
        if balls.is_nan() || balls > MAX_BALLS as f64 {
            return Err(v.error(
                "ball_radius_min_m",
                format!(
                    "{} m makes about {balls:.3e} balls, out of range; accepted: at most \
                     {MAX_BALLS} balls",
                    self.ball_radius_min_m
                ),
            ));
        }
        Ok(())
    }
}

impl GenesisControls {
    /// Check every field at node `v`: the initial radius fraction in `(0, 1]`; stage,
    /// step and equilibration counts 1 to [`MAX_STEPS`] (stages to [`MAX_ITEMS`]); the
    /// equilibrium ratio in `(0, 1)`; the floater threshold 0 to 20 (a dense packing gives
    /// a ball about 12 neighbours: a larger threshold would delete every ball); the time-step
    /// safety in `(0, 1]`.
    pub fn check(&self, v: &Validator) -> Result<()> {
        v.real(
            "initial_radius_fraction",
            self.initial_radius_fraction,
            Range::UNIT,
        )?;
        v.count(
            "expansion_stages",
            self.expansion_stages.into(),
            1,
            MAX_ITEMS,
        )?;
        v.count("steps_per_stage", self.steps_per_stage, 1, MAX_STEPS)?;
        v.real(
            "equilibrium_ratio",
            self.equilibrium_ratio,
            Range::OPEN_UNIT,
        )?;
        v.count(
            "max_equilibrium_steps",
            self.max_equilibrium_steps,
            1,
            MAX_STEPS,
        )?;
        v.count("floater_contacts", self.floater_contacts.into(), 0, 20)?;
        v.real("timestep_safety", self.timestep_safety, Range::UNIT)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each preset's bonds (matrix and rock) carry their resolution's calibrated β₂, the
    /// constants `tests/calibrate02_shipped_beta2.rs` checks against the records.
    #[test]
    fn presets_carry_their_resolutions_calibrated_beta2() {
        for (r, b) in [
            (Resolution::Test, 54.8),
            (Resolution::Default, 61.4),
            (Resolution::Fine, 61.4),
        ] {
            for t in [SpecimenType::I, SpecimenType::II] {
                let s = SpecimenSpec::preset(t, r);
                assert_eq!(s.cement_bond.psc.unwrap().beta2, b, "{r:?} {t:?}");
                assert_eq!(s.phyllite_bond.psc.unwrap().beta2, b, "{r:?} {t:?}");
            }
        }
    }

    /// The spellings the command line accepted (clap's `ValueEnum` names and aliases)
    /// parse to their values, are case sensitive, and the names round-trip through
    /// `Display`.
    #[test]
    fn spellings_are_the_command_lines() {
        let t = |x: &str| x.parse::<SpecimenType>().ok();
        assert_eq!(t("I"), Some(SpecimenType::I));
        assert_eq!(t("i"), Some(SpecimenType::I));
        assert_eq!(t("1"), Some(SpecimenType::I));
        assert_eq!(t("II"), Some(SpecimenType::II));
        assert_eq!(t("ii"), Some(SpecimenType::II));
        assert_eq!(t("2"), Some(SpecimenType::II));
        assert_eq!(t("Ii"), None);
        assert_eq!(
            "fine".parse::<Resolution>().ok(),
            Some(Resolution::Fine),
            "resolution"
        );
        assert!("Fine".parse::<Resolution>().is_err());
        assert_eq!(
            "cluster".parse::<RockModel>().ok(),
            Some(RockModel::Cluster)
        );
        assert_eq!(
            "phyllite".parse::<HomogeneousMaterial>().ok(),
            Some(HomogeneousMaterial::Phyllite)
        );
        for r in Resolution::SPELLINGS {
            assert_eq!(
                r.value.to_string().parse::<Resolution>().ok(),
                Some(r.value)
            );
        }
        assert_eq!(SpecimenType::II.to_string(), SpecimenType::II.label());
        assert_eq!(
            "coarse".parse::<Resolution>().unwrap_err().to_string(),
            "`coarse` is not a resolution; accepted: test, default, fine"
        );
    }
}
