//! Scenario files: versioned TOML, SI units, unknown keys rejected.
//!
//! ```toml
//! version = 1
//!
//! [solver]
//! steps = 20000          # or end_time_s = 0.01
//! # dt_s = 1e-6          # fixed step; omit for PFC's automatic step
//! timestep_safety = 0.8  # automatic step safety factor, (0, 1]
//! damping = 0.0          # local damping alpha, [0, 1)
//! gravity_m_s2 = [0.0, 0.0, -9.81]
//! output_interval = 100  # steps between output rows
//!
//! [[materials]]
//! name = "glass"
//! density_kg_m3 = 2500.0
//! friction = 0.5
//! stiffness = { convention = "effective_modulus", emod_pa = 1e8, kratio = 1.5 }
//!
//! [[balls]]
//! id = 1
//! material = "glass"
//! position_m = [0.0, 0.0, 0.01]
//! radius_m = 0.005
//! velocity_m_s = [0.0, 0.0, -1.0]
//!
//! [[walls]]
//! id = 1
//! material = "glass"
//! point_m = [0.0, 0.0, 0.0]
//! normal = [0.0, 0.0, 1.0]
//!
//! # [[clumps]]            # rigid clump of listed balls (mass properties of their
//! # id = 1                # union; starts at rest), e.g. examples/xcheck_clump_drop_*.toml
//! # balls = [1, 2]
//! # density_kg_m3 = 2650.0  # optional: default the first pebble's material density
//! ```
//!
//! # Stress corrosion: `[psc]`
//!
//! With a `[psc]` section, `simulate` first runs the DEM for the `[solver]` length
//! (e.g. to ramp loads in), then the PSC outer loop of [`crate::dem::corrosion::run_psc`]
//! (Potyondy 2007; equilibrate, corrode every bond whose material has `psc` parameters
//! and whose stress is at least σ_a, advance the PSC time) until the assembly fails
//! (no equilibrium within `max_eq_steps`), no bond corrodes any more (static-fatigue
//! limit), or a limit is reached. The keys are those of a creep run's `[creep.psc]`
//! ([`crate::dem::corrosion::PscSettings`]); every key is optional, the defaults are shown:
//!
//! ```toml
//! [psc]
//! ratio_limit = 1e-5       # equilibrium ratio between corrosion steps, (0, 1)
//! check_interval = 50      # DEM steps between ratio checks
//! max_eq_steps = 50000     # no equilibrium within this many steps: failure
//! control = { mode = "accuracy", bound = 0.01 }  # or { mode = "psc_fis", divisor = 4, growth = 2.0 }
//! time_limit = inf         # PSC time limit, s
//! max_psc_steps = 1000000  # corrosion-step guard
//! density_scaling = false  # equal critical steps for all balls (PFC practice for PSC)
//!
//! [output]
//! psc_interval = 1         # corrosion steps between output rows
//! ```
//!
//! `energy.csv` and `cracks.csv` carry the PSC time (`psc_time_s`) and the cracks;
//! `summary.json` gains `psc` (how the loop ended, the PSC time, which is the time to
//! failure when `end` is `failure`, and the corrosion and DEM step counts). A PSC
//! parameter set is given per bond material: `psc = { beta1_m_s = ..., beta2 = ...,
//! sigma_a_pa = ... }` in `[[bond_materials]]`. Example: `examples/psc_single_bond.toml`.
//!
//! See `examples/` for one commented scenario per oracle. Every key is checked by the
//! one validator of every description ([`crate::validate`]): unknown keys are
//! rejected at every level, and every error names the file, the field (full dotted
//! path) and what is accepted.

use crate::dem::corrosion::PscSettings;
use crate::dem::world::ball::Fixity;
use crate::dem::world::material::{Material, Stiffness};
use crate::dem::world::wall::Wall;
use crate::dem::world::{Load, Settings, TimeStep, World};
use crate::error::{Error, Result};
use crate::rng::Rng;
use crate::validate::{self, BondFieldNames, MAX_BALLS, MAX_STEPS, Range, Validator};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::path::Path;

/// The scenario file as written.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Format version; must be 1.
    pub version: u32,
    /// Solver settings and run length.
    #[serde(default)]
    pub solver: SolverSpec,
    /// Materials.
    #[serde(default)]
    pub materials: Vec<MaterialSpec>,
    /// Individual balls.
    #[serde(default)]
    pub balls: Vec<BallSpec>,
    /// Regular lattices of balls.
    #[serde(default)]
    pub lattice: Vec<LatticeSpec>,
    /// Planar walls.
    #[serde(default)]
    pub walls: Vec<WallSpec>,
    /// Applied loads on balls.
    #[serde(default)]
    pub loads: Vec<LoadSpec>,
    /// Parallel-bond materials.
    #[serde(default)]
    pub bond_materials: Vec<BondMaterialSpec>,
    /// Explicit bonds.
    #[serde(default)]
    pub bonds: Vec<BondSpec>,
    /// Bond installation rules (bond every pair within a gap).
    #[serde(default)]
    pub bond_install: Vec<BondInstallSpec>,
    /// Wall servos.
    #[serde(default)]
    pub servos: Vec<ServoSpec>,
    /// Rigid clumps made of listed balls.
    #[serde(default)]
    pub clumps: Vec<ClumpSpec>,
    /// Which files `simulate` writes.
    #[serde(default)]
    pub output: OutputSpec,
    /// Stress corrosion after the DEM run: the same settings and step controls as a
    /// creep run's `[creep.psc]` ([`crate::dem::corrosion::PscSettings`]).
    #[serde(default)]
    pub psc: Option<PscSettings>,
}

/// `[[clumps]]`: balls that move as one rigid body. Mass, centroid and principal
/// moments are those of the union of the pebbles (overlaps counted once,
/// [`crate::dem::world::mass::mass_properties`]) at `density_kg_m3` (default: the first
/// pebble's material density); the clump starts at rest.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ClumpSpec {
    /// Clump id.
    pub id: u64,
    /// Ball ids of the pebbles.
    pub balls: Vec<u64>,
    /// Density of the clump, kg/m³.
    #[serde(default)]
    pub density_kg_m3: Option<f64>,
}

/// `[solver]`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSpec {
    /// Number of steps to run (total, counting from step 0).
    pub steps: Option<u64>,
    /// Or: DEM time to run to, s.
    pub end_time_s: Option<f64>,
    /// Fixed time step, s; omit for the automatic step.
    pub dt_s: Option<f64>,
    /// Safety factor of the automatic step.
    #[serde(default = "default_safety")]
    pub timestep_safety: f64,
    /// Local damping coefficient.
    #[serde(default)]
    pub damping: f64,
    /// Gravity, m/s².
    #[serde(default)]
    pub gravity_m_s2: [f64; 3],
    /// Verlet skin, m (default: 0.2 × the smallest radius).
    pub skin_m: Option<f64>,
    /// Steps between output rows.
    #[serde(default = "default_interval")]
    pub output_interval: u64,
    /// Runaway kinetic energy factor (see [`Settings::runaway_factor`]).
    #[serde(default = "default_runaway")]
    pub runaway_factor: f64,
}

fn default_safety() -> f64 {
    0.8
}
fn default_interval() -> u64 {
    100
}
fn default_runaway() -> f64 {
    10.0
}

impl Default for SolverSpec {
    fn default() -> Self {
        SolverSpec {
            steps: None,
            end_time_s: None,
            dt_s: None,
            timestep_safety: default_safety(),
            damping: 0.0,
            gravity_m_s2: [0.0; 3],
            skin_m: None,
            output_interval: default_interval(),
            runaway_factor: default_runaway(),
        }
    }
}

/// `[[materials]]`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Name balls and walls refer to.
    pub name: String,
    /// Density, kg/m³ (required for ball materials; walls ignore it).
    #[serde(default)]
    pub density_kg_m3: f64,
    /// Friction coefficient.
    #[serde(default)]
    pub friction: f64,
    /// Linear stiffness, see [`Stiffness`].
    pub stiffness: Stiffness,
}

/// `[[balls]]`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BallSpec {
    /// Unique id.
    pub id: u64,
    /// Material name.
    pub material: String,
    /// Centre, m.
    pub position_m: [f64; 3],
    /// Radius, m.
    pub radius_m: f64,
    /// Initial velocity, m/s.
    #[serde(default)]
    pub velocity_m_s: [f64; 3],
    /// Initial spin, rad/s.
    #[serde(default)]
    pub spin_rad_s: [f64; 3],
    /// Fixed degrees of freedom (`vx vy vz wx wy wz`).
    #[serde(default)]
    pub fix: Vec<String>,
}

/// `[[lattice]]`: `count` balls on a simple cubic lattice from `origin_m`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LatticeSpec {
    /// Id of the first ball; the others follow consecutively (x fastest).
    pub id_start: u64,
    /// Material name.
    pub material: String,
    /// Radius, m.
    pub radius_m: f64,
    /// Centre of the first ball, m.
    pub origin_m: [f64; 3],
    /// Balls along x, y, z.
    pub count: [u32; 3],
    /// Lattice spacing, m.
    pub spacing_m: f64,
    /// Common initial velocity, m/s.
    #[serde(default)]
    pub velocity_m_s: [f64; 3],
    /// Each velocity component gets a uniform random addition in ±this, m/s.
    #[serde(default)]
    pub velocity_jitter_m_s: f64,
    /// Seed of the jitter.
    #[serde(default)]
    pub seed: u64,
}

/// `[[walls]]`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct WallSpec {
    /// Unique id (walls have their own id space).
    pub id: u64,
    /// Material name.
    pub material: String,
    /// A point of the plane, m.
    pub point_m: [f64; 3],
    /// Normal towards the balls (normalised on reading).
    pub normal: [f64; 3],
    /// Velocity, m/s.
    #[serde(default)]
    pub velocity_m_s: [f64; 3],
}

/// `[[loads]]`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LoadSpec {
    /// Ball id.
    pub ball: u64,
    /// Force, N.
    #[serde(default)]
    pub force_n: [f64; 3],
    /// Moment, N m.
    #[serde(default)]
    pub moment_n_m: [f64; 3],
    /// Start time, s.
    #[serde(default)]
    pub start_s: f64,
    /// Ramp duration, s.
    #[serde(default)]
    pub ramp_s: f64,
}

/// `[[bond_materials]]`: a parallel-bond material (see
/// [`crate::laws::parallel_bond`]).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BondMaterialSpec {
    /// Name.
    pub name: String,
    /// Bond modulus Ē, Pa.
    pub emod_pa: f64,
    /// κ̄ = k̄_n/k̄_s (0: no shear stiffness).
    pub kratio: f64,
    /// Radius multiplier λ̄.
    #[serde(default = "one")]
    pub radius_multiplier: f64,
    /// Mean tensile strength σ̄_c, Pa.
    pub tensile_strength_pa: f64,
    /// Its standard deviation, Pa.
    #[serde(default)]
    pub tensile_strength_sd_pa: f64,
    /// Mean cohesion c̄, Pa.
    pub cohesion_pa: f64,
    /// Its standard deviation, Pa.
    #[serde(default)]
    pub cohesion_sd_pa: f64,
    /// Friction angle φ̄, degrees.
    #[serde(default)]
    pub friction_angle_deg: f64,
    /// Stress corrosion parameters.
    pub psc: Option<crate::dem::world::bond::PscParams>,
}

fn one() -> f64 {
    1.0
}

/// `[[bonds]]`: bond two balls by id.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BondSpec {
    /// The two ball ids.
    pub balls: [u64; 2],
    /// Bond material name.
    pub material: String,
    /// Linear part at bonding.
    #[serde(default)]
    pub linear: crate::dem::world::bond::LinearAtBonding,
    /// Seed of the strength draw.
    #[serde(default)]
    pub seed: u64,
}

/// `[[bond_install]]`: bond every pair with gap ≤ `gap_m`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BondInstallSpec {
    /// Bond material name.
    pub material: String,
    /// Installation gap, m.
    #[serde(default)]
    pub gap_m: f64,
    /// Only between balls of these two materials.
    pub between: Option<[String; 2]>,
    /// Linear part at bonding.
    #[serde(default)]
    pub linear: crate::dem::world::bond::LinearAtBonding,
    /// Seed of the strength draws.
    #[serde(default)]
    pub seed: u64,
}

/// `[[servos]]`: drive a wall to hold a compressive force.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ServoSpec {
    /// Wall id.
    pub wall: u64,
    /// Target compressive force, N.
    pub target_force_n: f64,
    /// Speed limit, m/s.
    pub velocity_limit_m_s: f64,
    /// Gain factor α.
    #[serde(default = "half")]
    pub gain: f64,
    /// Steps between gain refreshes.
    #[serde(default = "refresh")]
    pub refresh_steps: u32,
}

fn half() -> f64 {
    0.5
}
fn refresh() -> u32 {
    25
}

/// `[output]`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Write balls.csv.
    #[serde(default = "yes")]
    pub balls: bool,
    /// Write contacts.csv.
    #[serde(default = "yes")]
    pub contacts: bool,
    /// Write energy.csv.
    #[serde(default = "yes")]
    pub energy: bool,
    /// With `[psc]`: corrosion steps between output rows (the first and last
    /// equilibria are always written).
    #[serde(default = "one_u64")]
    pub psc_interval: u64,
}

fn one_u64() -> u64 {
    1
}

fn yes() -> bool {
    true
}

impl Default for OutputSpec {
    fn default() -> Self {
        OutputSpec {
            balls: true,
            contacts: true,
            energy: true,
            psc_interval: 1,
        }
    }
}

/// When a run stops.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum RunLength {
    /// At this total step count.
    Steps(u64),
    /// At this DEM time, s.
    EndTime(f64),
}

/// What to run and write, besides the world.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunSpec {
    /// When to stop.
    pub length: RunLength,
    /// Steps between output rows.
    pub output_interval: u64,
    /// Which files.
    pub output: OutputSpec,
    /// Stress corrosion after the DEM run ([`crate::dem::corrosion::run_psc`]), if any.
    #[serde(default)]
    pub psc: Option<PscSettings>,
}

/// A parsed, validated scenario.
#[derive(Debug)]
pub struct Scenario {
    /// The initial state.
    pub world: World,
    /// Run length and outputs.
    pub run: RunSpec,
}

/// Read and validate a scenario file.
pub fn load(path: &Path) -> Result<Scenario> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    parse(&text, &path.display().to_string())
}

/// Parse and validate scenario text; `file` names it in errors.
pub fn parse(text: &str, file: &str) -> Result<Scenario> {
    build(&parse_file(text, file)?, file)
}

fn parse_file(text: &str, file: &str) -> Result<ScenarioFile> {
    deserialize_toml(text, file, "")
}

pub(crate) use crate::validate::deserialize_toml;

/// Validate a parsed scenario and build its world.
pub fn build(spec: &ScenarioFile, file: &str) -> Result<Scenario> {
    build_checked(spec, file, true)
}

/// Read a scenario that only gives the run length and outputs of a run whose world
/// comes from elsewhere (`simulate --resume` or `--specimen`): it may have no balls.
pub fn load_run(path: &Path) -> Result<RunSpec> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let file = path.display().to_string();
    let spec = parse_file(&text, &file)?;
    Ok(build_checked(&spec, &file, false)?.run)
}

/// The checked `[solver]` section: run length, world settings (skin still 0).
fn solver(v: &Validator, s: &SolverSpec) -> Result<(RunLength, Settings)> {
    let length = match (s.steps, s.end_time_s) {
        (Some(n), None) => RunLength::Steps(v.count("steps", n, 0, MAX_STEPS)?),
        (None, Some(t)) => RunLength::EndTime(v.real("end_time_s", t, Range::NON_NEGATIVE)?),
        (Some(_), Some(_)) => {
            return Err(v.error(
                "steps",
                "give either steps or end_time_s, not both; accepted: one of them",
            ));
        }
        (None, None) => {
            return Err(v.error(
                "steps",
                "missing: give steps (a whole number) or end_time_s (seconds)",
            ));
        }
    };
    // The safety factor is checked even with a fixed step, where it is unused: a value
    // out of range is a mistake either way.
    let safety = v.real("timestep_safety", s.timestep_safety, Range::UNIT)?;
    let timestep = match s.dt_s {
        Some(dt) => TimeStep::Fixed(v.real("dt_s", dt, Range::POSITIVE)?),
        None => TimeStep::Auto { safety },
    };
    let damping = v.real("damping", s.damping, Range::FRACTION)?;
    let gravity = v.vec3("gravity_m_s2", s.gravity_m_s2)?;
    v.count("output_interval", s.output_interval, 1, MAX_STEPS)?;
    let runaway_factor = v.real("runaway_factor", s.runaway_factor, Range::above(1.0))?;
    v.opt_real("skin_m", s.skin_m, Range::POSITIVE)?;
    Ok((
        length,
        Settings {
            timestep,
            damping,
            gravity,
            skin: 0.0,
            runaway_factor,
        },
    ))
}

/// The checked `[[materials]]`.
fn materials(v: &Validator, specs: &[MaterialSpec]) -> Result<Vec<Material>> {
    let mut materials = Vec::new();
    let mut names = BTreeSet::new();
    for (k, m) in specs.iter().enumerate() {
        let vk = v.item(k);
        if m.name.is_empty() {
            return Err(vk.error("name", "must not be empty; accepted: a name"));
        }
        if !names.insert(m.name.clone()) {
            return Err(vk.error(
                "name",
                format!(
                    "duplicate material name `{}`; accepted: a name not used before",
                    m.name
                ),
            ));
        }
        let mat = Material {
            name: m.name.clone(),
            density: m.density_kg_m3,
            friction: m.friction,
            stiffness: m.stiffness.clone(),
        };
        validate::material(&vk, &mat, "density_kg_m3", false)?;
        materials.push(mat);
    }
    Ok(materials)
}

/// The number of balls of a lattice, checked against [`MAX_BALLS`].
fn lattice_size(v: &Validator, count: [u32; 3]) -> Result<u64> {
    if count.contains(&0) {
        return Err(v.error(
            "count",
            format!("{count:?} is out of range; accepted: every count >= 1"),
        ));
    }
    let n = count.iter().map(|&c| c as u128).product::<u128>();
    if n > MAX_BALLS as u128 {
        return Err(v.error(
            "count",
            format!("{count:?} makes {n} balls, out of range; accepted: at most {MAX_BALLS} balls"),
        ));
    }
    Ok(n as u64)
}

/// Validate `spec` and build its world, section by section, in the order the errors
/// are reported: header and `[solver]`, `[output]`, `[psc]`, materials, balls and
/// lattices, clumps, walls, loads, bond materials, bonds, bond installation, servos,
/// and last the neighbour skin. `need_balls`: a scenario without balls is an error.
fn build_checked(spec: &ScenarioFile, file: &str, need_balls: bool) -> Result<Scenario> {
    let root = Validator::new(file);
    if spec.version != 1 {
        return Err(root.error(
            "version",
            format!("unsupported version {}; accepted: 1", spec.version),
        ));
    }
    let (length, settings) = solver(&root.at("solver"), &spec.solver)?;
    root.at("output")
        .count("psc_interval", spec.output.psc_interval, 1, MAX_STEPS)?;
    if let Some(p) = &spec.psc {
        validate::psc_settings(&root.at("psc"), p)?;
    }
    let materials = materials(&root.at("materials"), &spec.materials)?;
    let mut world = World::new(settings);
    balls(&root, spec, &materials, &mut world)?;
    if need_balls && world.balls.is_empty() {
        return Err(root.error(
            "balls",
            "the scenario has no balls; add [[balls]] or [[lattice]]",
        ));
    }
    clumps(&root.at("clumps"), &spec.clumps, &materials, &mut world)?;
    walls(&root.at("walls"), &spec.walls, &materials, &mut world)?;
    loads(&root.at("loads"), &spec.loads, &mut world)?;
    world.materials = materials.clone();
    bond_materials(&root.at("bond_materials"), &spec.bond_materials, &mut world)?;
    bonds(&root.at("bonds"), spec, &mut world)?;
    bond_install(&root.at("bond_install"), spec, &materials, &mut world)?;
    servos(&root.at("servos"), &spec.servos, &mut world)?;
    let rmin = world
        .balls
        .radius
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    world.settings.skin = match spec.solver.skin_m {
        Some(v) => v,
        None => 0.2 * rmin,
    };
    Ok(Scenario {
        world,
        run: RunSpec {
            length,
            output_interval: spec.solver.output_interval,
            output: spec.output.clone(),
            psc: spec.psc.clone(),
        },
    })
}

/// The index of material `name` in `materials`; the error at `field` lists the known
/// names.
fn mat_index(materials: &[Material], v: &Validator, field: &str, name: &str) -> Result<u32> {
    materials
        .iter()
        .position(|m| m.name == name)
        .map(|i| i as u32)
        .ok_or_else(|| {
            let known: Vec<&str> = materials.iter().map(|m| m.name.as_str()).collect();
            v.error(
                field,
                format!("unknown material `{name}`; defined: {}", known.join(", ")),
            )
        })
}

/// The density of ball material `m`; balls need one `> 0`.
fn ball_density(materials: &[Material], v: &Validator, m: u32) -> Result<f64> {
    let d = materials[m as usize].density;
    if d > 0.0 {
        Ok(d)
    } else {
        Err(v.error(
            "material",
            format!(
                "material `{}` has no density: balls need density_kg_m3 > 0",
                materials[m as usize].name
            ),
        ))
    }
}

/// `[[balls]]` then `[[lattice]]` (at `root.balls` and `root.lattice`): ball ids
/// unique across both, the total capped at [`MAX_BALLS`].
fn balls(
    root: &Validator,
    spec: &ScenarioFile,
    materials: &[Material],
    world: &mut World,
) -> Result<()> {
    let mut ids = BTreeSet::new();
    single_balls(root, spec, materials, world, &mut ids)?;
    let mut total_balls = spec.balls.len() as u64;
    for (k, l) in spec.lattice.iter().enumerate() {
        let v = root.at("lattice").item(k);
        lattice(&v, l, materials, world, &mut ids, &mut total_balls)?;
    }
    Ok(())
}

/// `[[balls]]` at `root.balls`: each id not in `ids` (and added to it).
fn single_balls(
    root: &Validator,
    spec: &ScenarioFile,
    materials: &[Material],
    world: &mut World,
    ids: &mut BTreeSet<u64>,
) -> Result<()> {
    for (k, b) in spec.balls.iter().enumerate() {
        let v = root.at("balls").item(k);
        if !ids.insert(b.id) {
            return Err(v.error(
                "id",
                format!(
                    "duplicate ball id {}; accepted: an id not used before",
                    b.id
                ),
            ));
        }
        let m = mat_index(materials, &v, "material", &b.material)?;
        let density = ball_density(materials, &v, m)?;
        let r = v.real("radius_m", b.radius_m, Range::POSITIVE)?;
        let x = v.vec3("position_m", b.position_m)?;
        let vel = v.vec3("velocity_m_s", b.velocity_m_s)?;
        let w = v.vec3("spin_rad_s", b.spin_rad_s)?;
        let fix =
            Fixity::from_names(b.fix.iter().map(|s| s.as_str())).map_err(|e| v.error("fix", e))?;
        world.balls.push(b.id, x, vel, w, r, density, m, fix);
    }
    Ok(())
}

/// One `[[lattice]]` at `v`: its balls' ids not in `ids` (and added to it), the
/// running ball count `total_balls` capped at [`MAX_BALLS`].
fn lattice(
    v: &Validator,
    l: &LatticeSpec,
    materials: &[Material],
    world: &mut World,
    ids: &mut BTreeSet<u64>,
    total_balls: &mut u64,
) -> Result<()> {
    let m = mat_index(materials, v, "material", &l.material)?;
    let density = ball_density(materials, v, m)?;
    let r = v.real("radius_m", l.radius_m, Range::POSITIVE)?;
    let a = v.real("spacing_m", l.spacing_m, Range::POSITIVE)?;
    let o = v.vec3("origin_m", l.origin_m)?;
    let vel = v.vec3("velocity_m_s", l.velocity_m_s)?;
    let j = v.real(
        "velocity_jitter_m_s",
        l.velocity_jitter_m_s,
        Range::NON_NEGATIVE,
    )?;
    let n = lattice_size(v, l.count)?;
    *total_balls += n;
    let total_balls = *total_balls;
    if total_balls > MAX_BALLS {
        return Err(v.error(
            "count",
            format!(
                "the scenario reaches {total_balls} balls here, out of range; accepted: \
                 at most {MAX_BALLS} balls"
            ),
        ));
    }
    if l.id_start.checked_add(n - 1).is_none() {
        return Err(v.out_of_range(
            "id_start",
            l.id_start,
            format!("0 to {} (the last id must fit 64 bits)", u64::MAX - (n - 1)),
        ));
    }
    let mut rng = Rng::new(l.seed);
    let mut id = l.id_start;
    for iz in 0..l.count[2] {
        for iy in 0..l.count[1] {
            for ix in 0..l.count[0] {
                if !ids.insert(id) {
                    return Err(v.error(
                        "id_start",
                        format!(
                            "ball id {id} of this lattice is already taken; accepted: \
                             ids not used before"
                        ),
                    ));
                }
                let x = o + DVec3::new(ix as f64, iy as f64, iz as f64) * a;
                let dv = DVec3::new(
                    rng.uniform_in(-j, j),
                    rng.uniform_in(-j, j),
                    rng.uniform_in(-j, j),
                );
                world
                    .balls
                    .push(id, x, vel + dv, DVec3::ZERO, r, density, m, Fixity::FREE);
                id = id.wrapping_add(1);
            }
        }
    }
    Ok(())
}

/// `[[clumps]]` at `v`: unique ids, existing balls not yet pebbles, mass properties
/// from the pebbles at the clump's density (default: its first pebble's material's).
fn clumps(
    v: &Validator,
    specs: &[ClumpSpec],
    materials: &[Material],
    world: &mut World,
) -> Result<()> {
    let mut clump_ids = BTreeSet::new();
    for (k, cs) in specs.iter().enumerate() {
        let v = v.item(k);
        if !clump_ids.insert(cs.id) {
            return Err(v.error(
                "id",
                format!(
                    "duplicate clump id {}; accepted: an id not used before",
                    cs.id
                ),
            ));
        }
        if cs.balls.is_empty() {
            return Err(v.error("balls", "a clump needs at least one ball"));
        }
        let mut idx = Vec::with_capacity(cs.balls.len());
        for &id in &cs.balls {
            let i = world
                .ball_index(id)
                .ok_or_else(|| v.error("balls", format!("no ball with id {id}")))?;
            if world.balls.is_pebble(i) || idx.contains(&(i as u32)) {
                return Err(v.error("balls", format!("ball {id} is already a pebble of a clump")));
            }
            idx.push(i as u32);
        }
        let density = match cs.density_kg_m3 {
            Some(d) => v.real("density_kg_m3", d, Range::POSITIVE)?,
            None => materials[world.balls.material[idx[0] as usize] as usize].density,
        };
        let centres: Vec<DVec3> = idx.iter().map(|&i| world.balls.pos[i as usize]).collect();
        let radii: Vec<f64> = idx
            .iter()
            .map(|&i| world.balls.radius[i as usize])
            .collect();
        let mp = crate::dem::world::mass::mass_properties(&centres, &radii, density, 1e-6);
        let (moments, orient) = crate::dem::world::mass::principal_axes(mp.inertia);
        world.add_clump(cs.id, idx, mp.mass, mp.centroid, moments, orient);
    }
    Ok(())
}

/// `[[walls]]` at `v`: unique ids, a wall material (not `ball_modulus`), a non-zero
/// normal.
fn walls(
    v: &Validator,
    specs: &[WallSpec],
    materials: &[Material],
    world: &mut World,
) -> Result<()> {
    let mut wall_ids = BTreeSet::new();
    for (k, w) in specs.iter().enumerate() {
        let v = v.item(k);
        if !wall_ids.insert(w.id) {
            return Err(v.error(
                "id",
                format!(
                    "duplicate wall id {}; accepted: an id not used before",
                    w.id
                ),
            ));
        }
        let m = mat_index(materials, &v, "material", &w.material)?;
        if matches!(
            materials[m as usize].stiffness,
            Stiffness::BallModulus { .. }
        ) {
            return Err(v.error(
                "material",
                "a wall material must use the effective_modulus or direct stiffness \
                 convention (ball_modulus is defined for balls only)",
            ));
        }
        let p = v.vec3("point_m", w.point_m)?;
        let n = v.vec3("normal", w.normal)?;
        if !(n.length() > 1e-12 && n.length().is_finite()) {
            return Err(v.error(
                "normal",
                "must be a non-zero vector; accepted: a finite vector of length > 1e-12",
            ));
        }
        let vel = v.vec3("velocity_m_s", w.velocity_m_s)?;
        world.walls.push(Wall::new(w.id, p, n, vel, m));
    }
    Ok(())
}

/// `[[loads]]` at `v` on existing balls, sorted by ball index.
fn loads(v: &Validator, specs: &[LoadSpec], world: &mut World) -> Result<()> {
    for (k, l) in specs.iter().enumerate() {
        let v = v.item(k);
        let ball = world
            .ball_index(l.ball)
            .ok_or_else(|| v.error("ball", format!("no ball with id {}", l.ball)))?;
        world.loads.push(Load {
            ball: ball as u32,
            force: v.vec3("force_n", l.force_n)?,
            moment: v.vec3("moment_n_m", l.moment_n_m)?,
            start: v.real("start_s", l.start_s, Range::NON_NEGATIVE)?,
            ramp: v.real("ramp_s", l.ramp_s, Range::NON_NEGATIVE)?,
        });
    }
    world.loads.sort_by_key(|l| l.ball);
    Ok(())
}

/// `[[bond_materials]]` at `v`: unique non-empty names, every field range-checked by
/// the shared bond rule ([`validate::bond_material`]).
fn bond_materials(v: &Validator, specs: &[BondMaterialSpec], world: &mut World) -> Result<()> {
    let mut bnames = BTreeSet::new();
    for (k, m) in specs.iter().enumerate() {
        let v = v.item(k);
        if m.name.is_empty() || !bnames.insert(m.name.clone()) {
            return Err(v.error(
                "name",
                format!(
                    "empty or duplicate name `{}`; accepted: a name not used before",
                    m.name
                ),
            ));
        }
        let bm = crate::dem::world::bond::BondMaterial {
            name: m.name.clone(),
            emod: m.emod_pa,
            kratio: m.kratio,
            radius_multiplier: m.radius_multiplier,
            tensile_strength: m.tensile_strength_pa,
            tensile_strength_sd: m.tensile_strength_sd_pa,
            cohesion: m.cohesion_pa,
            cohesion_sd: m.cohesion_sd_pa,
            friction_angle_deg: m.friction_angle_deg,
            psc: m.psc,
        };
        validate::bond_material(&v, &bm, &BondFieldNames::SCENARIO)?;
        world.bond_materials.push(bm);
    }
    Ok(())
}

/// The index of bond material `name` among `spec`'s bond materials.
fn bond_mat(spec: &ScenarioFile, v: &Validator, name: &str) -> Result<u32> {
    spec.bond_materials
        .iter()
        .position(|m| m.name == name)
        .map(|i| i as u32)
        .ok_or_else(|| v.error("material", format!("unknown bond material `{name}`")))
}

/// `[[bonds]]` at `v`: explicit bonds between two different existing balls, each pair
/// once.
fn bonds(v: &Validator, spec: &ScenarioFile, world: &mut World) -> Result<()> {
    for (k, b) in spec.bonds.iter().enumerate() {
        let v = v.item(k);
        let m = bond_mat(spec, &v, &b.material)?;
        let i = world
            .ball_index(b.balls[0])
            .ok_or_else(|| v.error("balls", format!("no ball with id {}", b.balls[0])))?;
        let j = world
            .ball_index(b.balls[1])
            .ok_or_else(|| v.error("balls", format!("no ball with id {}", b.balls[1])))?;
        if i == j {
            return Err(v.error("balls", "a bond needs two different balls"));
        }
        let mut rng = Rng::new(b.seed);
        if !world.add_bond(i, j, m, b.linear, &mut rng) {
            return Err(v.error("balls", "this pair is already bonded"));
        }
    }
    Ok(())
}

/// `[[bond_install]]` at `v`: bond every pair within a gap, optionally between two
/// materials.
fn bond_install(
    v: &Validator,
    spec: &ScenarioFile,
    materials: &[Material],
    world: &mut World,
) -> Result<()> {
    for (k, r) in spec.bond_install.iter().enumerate() {
        let v = v.item(k);
        let material = bond_mat(spec, &v, &r.material)?;
        let gap = v.real("gap_m", r.gap_m, Range::FINITE)?;
        let between = match &r.between {
            Some([m1, m2]) => Some((
                mat_index(materials, &v, "between", m1)?,
                mat_index(materials, &v, "between", m2)?,
            )),
            None => None,
        };
        world.install_bonds(
            &crate::dem::world::bond::BondInstall {
                material,
                gap,
                between,
                linear: r.linear,
            },
            r.seed,
        );
    }
    Ok(())
}

/// `[[servos]]` at `v`: a force servo on an existing wall.
fn servos(v: &Validator, specs: &[ServoSpec], world: &mut World) -> Result<()> {
    for (k, sv) in specs.iter().enumerate() {
        let v = v.item(k);
        let w = world
            .walls
            .iter()
            .position(|w| w.id == sv.wall)
            .ok_or_else(|| v.error("wall", format!("no wall with id {}", sv.wall)))?;
        v.real("target_force_n", sv.target_force_n, Range::NON_NEGATIVE)?;
        v.real("velocity_limit_m_s", sv.velocity_limit_m_s, Range::POSITIVE)?;
        v.real("gain", sv.gain, Range::UNIT)?;
        v.count("refresh_steps", sv.refresh_steps.into(), 1, u32::MAX.into())?;
        let mut servo = crate::dem::world::servo::Servo::new(
            w as u32,
            sv.target_force_n,
            sv.velocity_limit_m_s,
        );
        servo.alpha = sv.gain;
        servo.refresh = sv.refresh_steps;
        world.servos.push(servo);
    }
    Ok(())
}
