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
//! See `examples/` for one commented scenario per oracle. Every error names the
//! file, the field (dotted path) and what is accepted.

use crate::error::{Error, Result};
use crate::rng::Rng;
use crate::world::ball::Fixity;
use crate::world::material::{Material, Stiffness};
use crate::world::wall::Wall;
use crate::world::{Load, Settings, TimeStep, World};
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
}

/// `[[clumps]]`: balls that move as one rigid body. Mass, centroid and principal
/// moments are those of the union of the pebbles (overlaps counted once,
/// [`crate::world::mass::mass_properties`]) at `density_kg_m3` (default: the first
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
/// [`crate::contact::parallel_bond`]).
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
    pub psc: Option<crate::world::bond::PscParams>,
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
    pub linear: crate::world::bond::LinearAtBonding,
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
    pub linear: crate::world::bond::LinearAtBonding,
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

/// Deserialise TOML text into `T`; an error names `file` and the field's path (after
/// `prefix`), on one line.
pub(crate) fn deserialize_toml<T: serde::de::DeserializeOwned>(
    text: &str,
    file: &str,
    prefix: &str,
) -> Result<T> {
    let de = toml::Deserializer::parse(text).map_err(|e| {
        let at = if prefix.is_empty() {
            "<document>"
        } else {
            prefix.trim_end_matches('.')
        };
        Error::scenario(file, at, one_line(&e.to_string()))
    })?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let field = if path.is_empty() || path == "." {
            if prefix.is_empty() {
                "<document>".to_string()
            } else {
                prefix.trim_end_matches('.').to_string()
            }
        } else {
            format!("{prefix}{path}")
        };
        Error::scenario(file, field, one_line(&e.into_inner().to_string()))
    })
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

struct Check<'a> {
    file: &'a str,
}

impl Check<'_> {
    fn err(&self, field: impl Into<String>, msg: impl Into<String>) -> Error {
        Error::scenario(self.file, field, msg)
    }
    fn finite3(&self, field: String, v: [f64; 3]) -> Result<DVec3> {
        if v.iter().all(|x| x.is_finite()) {
            Ok(DVec3::from_array(v))
        } else {
            Err(self.err(field, "every component must be a finite number"))
        }
    }
    fn positive(&self, field: String, v: f64) -> Result<f64> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(self.err(field, format!("must be finite and > 0 (got {v})")))
        }
    }
    fn non_negative(&self, field: String, v: f64) -> Result<f64> {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(self.err(field, format!("must be finite and >= 0 (got {v})")))
        }
    }
}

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

fn build_checked(spec: &ScenarioFile, file: &str, need_balls: bool) -> Result<Scenario> {
    let c = Check { file };
    if spec.version != 1 {
        return Err(c.err(
            "version",
            format!("unsupported version {}; accepted: 1", spec.version),
        ));
    }
    let s = &spec.solver;
    let length = match (s.steps, s.end_time_s) {
        (Some(n), None) => RunLength::Steps(n),
        (None, Some(t)) => RunLength::EndTime(c.non_negative("solver.end_time_s".into(), t)?),
        (Some(_), Some(_)) => {
            return Err(c.err("solver.steps", "give either steps or end_time_s, not both"));
        }
        (None, None) => {
            return Err(c.err(
                "solver.steps",
                "missing: give steps (a whole number) or end_time_s (seconds)",
            ));
        }
    };
    let timestep = match s.dt_s {
        Some(dt) => TimeStep::Fixed(c.positive("solver.dt_s".into(), dt)?),
        None => {
            if !(s.timestep_safety > 0.0 && s.timestep_safety <= 1.0) {
                return Err(c.err(
                    "solver.timestep_safety",
                    format!("must be in (0, 1] (got {})", s.timestep_safety),
                ));
            }
            TimeStep::Auto {
                safety: s.timestep_safety,
            }
        }
    };
    if !(s.damping >= 0.0 && s.damping < 1.0) {
        return Err(c.err(
            "solver.damping",
            format!("must be in [0, 1) (got {})", s.damping),
        ));
    }
    let gravity = c.finite3("solver.gravity_m_s2".into(), s.gravity_m_s2)?;
    if s.output_interval == 0 {
        return Err(c.err("solver.output_interval", "must be >= 1 (steps)"));
    }
    if !(s.runaway_factor.is_finite() && s.runaway_factor > 1.0) {
        return Err(c.err(
            "solver.runaway_factor",
            format!("must be finite and > 1 (got {})", s.runaway_factor),
        ));
    }

    // Materials.
    let mut materials = Vec::new();
    let mut names = BTreeSet::new();
    for (k, m) in spec.materials.iter().enumerate() {
        let f = |x: &str| format!("materials[{k}].{x}");
        if m.name.is_empty() {
            return Err(c.err(f("name"), "must not be empty"));
        }
        if !names.insert(m.name.clone()) {
            return Err(c.err(f("name"), format!("duplicate material name `{}`", m.name)));
        }
        c.non_negative(f("density_kg_m3"), m.density_kg_m3)?;
        c.non_negative(f("friction"), m.friction)?;
        match m.stiffness {
            Stiffness::EffectiveModulus { emod_pa, kratio }
            | Stiffness::BallModulus { emod_pa, kratio } => {
                c.positive(f("stiffness.emod_pa"), emod_pa)?;
                c.non_negative(f("stiffness.kratio"), kratio)?;
            }
            Stiffness::Direct { kn_n_m, ks_n_m } => {
                c.positive(f("stiffness.kn_n_m"), kn_n_m)?;
                c.non_negative(f("stiffness.ks_n_m"), ks_n_m)?;
            }
        }
        materials.push(Material {
            name: m.name.clone(),
            density: m.density_kg_m3,
            friction: m.friction,
            stiffness: m.stiffness.clone(),
        });
    }
    let mat_index = |field: String, name: &str| -> Result<u32> {
        materials
            .iter()
            .position(|m| m.name == name)
            .map(|i| i as u32)
            .ok_or_else(|| {
                let known: Vec<&str> = materials.iter().map(|m| m.name.as_str()).collect();
                c.err(
                    field,
                    format!("unknown material `{name}`; defined: {}", known.join(", ")),
                )
            })
    };
    let ball_density = |field: String, m: u32| -> Result<f64> {
        let d = materials[m as usize].density;
        if d > 0.0 {
            Ok(d)
        } else {
            Err(c.err(
                field,
                format!(
                    "material `{}` has no density: balls need density_kg_m3 > 0",
                    materials[m as usize].name
                ),
            ))
        }
    };

    let mut world = World::new(Settings {
        timestep,
        damping: s.damping,
        gravity,
        skin: 0.0,
        runaway_factor: s.runaway_factor,
    });
    let mut ids = BTreeSet::new();
    for (k, b) in spec.balls.iter().enumerate() {
        let f = |x: &str| format!("balls[{k}].{x}");
        if !ids.insert(b.id) {
            return Err(c.err(f("id"), format!("duplicate ball id {}", b.id)));
        }
        let m = mat_index(f("material"), &b.material)?;
        let density = ball_density(f("material"), m)?;
        let r = c.positive(f("radius_m"), b.radius_m)?;
        let x = c.finite3(f("position_m"), b.position_m)?;
        let v = c.finite3(f("velocity_m_s"), b.velocity_m_s)?;
        let w = c.finite3(f("spin_rad_s"), b.spin_rad_s)?;
        let fix =
            Fixity::from_names(b.fix.iter().map(|s| s.as_str())).map_err(|e| c.err(f("fix"), e))?;
        world.balls.push(b.id, x, v, w, r, density, m, fix);
    }
    for (k, l) in spec.lattice.iter().enumerate() {
        let f = |x: &str| format!("lattice[{k}].{x}");
        let m = mat_index(f("material"), &l.material)?;
        let density = ball_density(f("material"), m)?;
        let r = c.positive(f("radius_m"), l.radius_m)?;
        let a = c.positive(f("spacing_m"), l.spacing_m)?;
        let o = c.finite3(f("origin_m"), l.origin_m)?;
        let v = c.finite3(f("velocity_m_s"), l.velocity_m_s)?;
        let j = c.non_negative(f("velocity_jitter_m_s"), l.velocity_jitter_m_s)?;
        if l.count.contains(&0) {
            return Err(c.err(f("count"), "every count must be >= 1"));
        }
        let mut rng = Rng::new(l.seed);
        let mut id = l.id_start;
        for iz in 0..l.count[2] {
            for iy in 0..l.count[1] {
                for ix in 0..l.count[0] {
                    if !ids.insert(id) {
                        return Err(c.err(
                            f("id_start"),
                            format!("ball id {id} of this lattice is already taken"),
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
                        .push(id, x, v + dv, DVec3::ZERO, r, density, m, Fixity::FREE);
                    id += 1;
                }
            }
        }
    }
    if need_balls && world.balls.is_empty() {
        return Err(c.err(
            "balls",
            "the scenario has no balls; add [[balls]] or [[lattice]]",
        ));
    }
    let mut clump_ids = BTreeSet::new();
    for (k, cs) in spec.clumps.iter().enumerate() {
        let f = |x: &str| format!("clumps[{k}].{x}");
        if !clump_ids.insert(cs.id) {
            return Err(c.err(f("id"), format!("duplicate clump id {}", cs.id)));
        }
        if cs.balls.is_empty() {
            return Err(c.err(f("balls"), "a clump needs at least one ball"));
        }
        let mut idx = Vec::with_capacity(cs.balls.len());
        for &id in &cs.balls {
            let i = world
                .ball_index(id)
                .ok_or_else(|| c.err(f("balls"), format!("no ball with id {id}")))?;
            if world.balls.is_pebble(i) || idx.contains(&(i as u32)) {
                return Err(c.err(
                    f("balls"),
                    format!("ball {id} is already a pebble of a clump"),
                ));
            }
            idx.push(i as u32);
        }
        let density = match cs.density_kg_m3 {
            Some(d) => c.positive(f("density_kg_m3"), d)?,
            None => materials[world.balls.material[idx[0] as usize] as usize].density,
        };
        let centres: Vec<DVec3> = idx.iter().map(|&i| world.balls.pos[i as usize]).collect();
        let radii: Vec<f64> = idx
            .iter()
            .map(|&i| world.balls.radius[i as usize])
            .collect();
        let mp = crate::world::mass::mass_properties(&centres, &radii, density, 1e-6);
        let (moments, orient) = crate::world::mass::principal_axes(mp.inertia);
        world.add_clump(cs.id, idx, mp.mass, mp.centroid, moments, orient);
    }
    let mut wall_ids = BTreeSet::new();
    for (k, w) in spec.walls.iter().enumerate() {
        let f = |x: &str| format!("walls[{k}].{x}");
        if !wall_ids.insert(w.id) {
            return Err(c.err(f("id"), format!("duplicate wall id {}", w.id)));
        }
        let m = mat_index(f("material"), &w.material)?;
        if matches!(
            materials[m as usize].stiffness,
            Stiffness::BallModulus { .. }
        ) {
            return Err(c.err(
                f("material"),
                "a wall material must use the effective_modulus or direct stiffness \
                 convention (ball_modulus is defined for balls only)",
            ));
        }
        let p = c.finite3(f("point_m"), w.point_m)?;
        let n = c.finite3(f("normal"), w.normal)?;
        if n.length() <= 1e-12 {
            return Err(c.err(f("normal"), "must be a non-zero vector"));
        }
        let v = c.finite3(f("velocity_m_s"), w.velocity_m_s)?;
        world.walls.push(Wall::new(w.id, p, n, v, m));
    }
    for (k, l) in spec.loads.iter().enumerate() {
        let f = |x: &str| format!("loads[{k}].{x}");
        let ball = world
            .ball_index(l.ball)
            .ok_or_else(|| c.err(f("ball"), format!("no ball with id {}", l.ball)))?;
        world.loads.push(Load {
            ball: ball as u32,
            force: c.finite3(f("force_n"), l.force_n)?,
            moment: c.finite3(f("moment_n_m"), l.moment_n_m)?,
            start: c.non_negative(f("start_s"), l.start_s)?,
            ramp: c.non_negative(f("ramp_s"), l.ramp_s)?,
        });
    }
    world.loads.sort_by_key(|l| l.ball);
    world.materials = materials.clone();
    let mut bnames = BTreeSet::new();
    for (k, m) in spec.bond_materials.iter().enumerate() {
        let f = |x: &str| format!("bond_materials[{k}].{x}");
        if m.name.is_empty() || !bnames.insert(m.name.clone()) {
            return Err(c.err(f("name"), format!("empty or duplicate name `{}`", m.name)));
        }
        c.positive(f("emod_pa"), m.emod_pa)?;
        c.non_negative(f("kratio"), m.kratio)?;
        c.positive(f("radius_multiplier"), m.radius_multiplier)?;
        c.positive(f("tensile_strength_pa"), m.tensile_strength_pa)?;
        c.non_negative(f("tensile_strength_sd_pa"), m.tensile_strength_sd_pa)?;
        c.positive(f("cohesion_pa"), m.cohesion_pa)?;
        c.non_negative(f("cohesion_sd_pa"), m.cohesion_sd_pa)?;
        if !(m.friction_angle_deg >= 0.0 && m.friction_angle_deg < 90.0) {
            return Err(c.err(
                f("friction_angle_deg"),
                format!("must be in [0, 90) (got {})", m.friction_angle_deg),
            ));
        }
        if let Some(p) = m.psc {
            c.positive(f("psc.beta1_m_s"), p.beta1_m_s)?;
            c.non_negative(f("psc.beta2"), p.beta2)?;
            c.non_negative(f("psc.sigma_a_pa"), p.sigma_a_pa)?;
        }
        world.bond_materials.push(crate::world::bond::BondMaterial {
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
        });
    }
    let bond_mat = |field: String, name: &str| -> Result<u32> {
        spec.bond_materials
            .iter()
            .position(|m| m.name == name)
            .map(|i| i as u32)
            .ok_or_else(|| c.err(field, format!("unknown bond material `{name}`")))
    };
    for (k, b) in spec.bonds.iter().enumerate() {
        let f = |x: &str| format!("bonds[{k}].{x}");
        let m = bond_mat(f("material"), &b.material)?;
        let i = world
            .ball_index(b.balls[0])
            .ok_or_else(|| c.err(f("balls"), format!("no ball with id {}", b.balls[0])))?;
        let j = world
            .ball_index(b.balls[1])
            .ok_or_else(|| c.err(f("balls"), format!("no ball with id {}", b.balls[1])))?;
        if i == j {
            return Err(c.err(f("balls"), "a bond needs two different balls"));
        }
        let mut rng = Rng::new(b.seed);
        if !world.add_bond(i, j, m, b.linear, &mut rng) {
            return Err(c.err(f("balls"), "this pair is already bonded"));
        }
    }
    for (k, r) in spec.bond_install.iter().enumerate() {
        let f = |x: &str| format!("bond_install[{k}].{x}");
        let material = bond_mat(f("material"), &r.material)?;
        if !r.gap_m.is_finite() {
            return Err(c.err(f("gap_m"), "must be a finite number of metres"));
        }
        let between = match &r.between {
            Some([m1, m2]) => Some((mat_index(f("between"), m1)?, mat_index(f("between"), m2)?)),
            None => None,
        };
        world.install_bonds(
            &crate::world::bond::BondInstall {
                material,
                gap: r.gap_m,
                between,
                linear: r.linear,
            },
            r.seed,
        );
    }
    for (k, sv) in spec.servos.iter().enumerate() {
        let f = |x: &str| format!("servos[{k}].{x}");
        let w = world
            .walls
            .iter()
            .position(|w| w.id == sv.wall)
            .ok_or_else(|| c.err(f("wall"), format!("no wall with id {}", sv.wall)))?;
        c.non_negative(f("target_force_n"), sv.target_force_n)?;
        c.positive(f("velocity_limit_m_s"), sv.velocity_limit_m_s)?;
        if !(sv.gain > 0.0 && sv.gain <= 1.0) {
            return Err(c.err(f("gain"), format!("must be in (0, 1] (got {})", sv.gain)));
        }
        if sv.refresh_steps == 0 {
            return Err(c.err(f("refresh_steps"), "must be >= 1"));
        }
        let mut servo =
            crate::servo::Servo::new(w as u32, sv.target_force_n, sv.velocity_limit_m_s);
        servo.alpha = sv.gain;
        servo.refresh = sv.refresh_steps;
        world.servos.push(servo);
    }
    let rmin = world
        .balls
        .radius
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    world.settings.skin = match s.skin_m {
        Some(v) => c.positive("solver.skin_m".into(), v)?,
        None => 0.2 * rmin,
    };
    Ok(Scenario {
        world,
        run: RunSpec {
            length,
            output_interval: s.output_interval,
            output: spec.output.clone(),
        },
    })
}
