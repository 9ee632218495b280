//! Export a [`World`] to LAMMPS (22 Jul 2025, GRANULAR + BPM packages): a data file and
//! an input script that rerun the state with `lmp -in in.lammps` or
//! `mpirun -np N lmp -in in.lammps`, for specimens that outgrow one machine.
//!
//! What is kept (VALIDATION.md, *LAMMPS export*, says why each choice is the nearest):
//! * balls: exact positions, radii, densities and velocities (`atom_style bpm/sphere`);
//!   leapfrog velocities `v(t − Δt/2)` are moved to `v(t)` when the world has forces;
//! * linear contacts: `pair_style granular` `hooke kn 0` with `tangential
//!   linear_history ks 0 μ` (zero damping), per pair of atom types. LAMMPS's hooke
//!   stiffness is per type pair, not per radius, so atom types are (material, radius
//!   class): exact while a material has at most `max_radius_classes` distinct radii,
//!   otherwise equal-width classes whose stiffness is that of the class's mean radius
//!   (the summary reports the largest relative stiffness error this causes);
//! * intact parallel bonds: `bond_style bpm/rotational` with `smooth no`,
//!   `Kr = k̄nĀ, Ks = k̄sĀ, Kt = k̄sJ̄, Kb = k̄nĪ` per bond type (bond material and the
//!   two atom types), break limits `Fcr = σ̄cĀ, Fcs = c̄Ā, Tct = c̄J̄/R̄, Tcb = σ̄cĪ/R̄`
//!   (bpm/rotational adds the four ratios: it is not Formula (1)); bonded pairs keep
//!   their contact (`overlay/pair yes`, `special_bonds lj 1 1 1`), which acts only in
//!   compression, as the native linear part with reference gap 0 (`keep`);
//! * planar walls: `fix wall/gran/region` on `plane` regions, one fix per wall and
//!   atom type (ball-wall stiffness depends on the ball), moving walls (platens) as
//!   regions moving at the wall's constant velocity; each wall's force on the balls is
//!   reduced from the fix's `contacts` array and written to `walls.csv`;
//! * rigid clumps: one `fix rigid` body per clump (`bodystyle molecule`, molecule id =
//!   clump index + 1, free balls molecule 0 and integrated by `nve/bpm/sphere`), pair
//!   interactions inside a clump excluded (`neigh_modify exclude molecule/intra`).
//!   LAMMPS computes a body's mass properties from its pebbles as separate spheres,
//!   which counts overlaps twice; the export scales each clump's pebble densities so
//!   that their total is the native clump mass (the union's), so the mass agrees and the
//!   centroid and inertia differ by the overlap lenses (reported in the summary);
//! * gravity (`fix gravity`), the time step, the run length.
//!
//! Dropped, with a note in the summary: local damping (no LAMMPS counterpart), applied
//! loads, partial fixity (fully fixed balls are kept out of the integrator), wall
//! servos, PSC (no LAMMPS counterpart), broken bonds, the linear part's reference
//! gap of bonds installed with `linear = "reset"` (LAMMPS has no reference gap), and
//! cylinder walls (a specimen's vessel is removed before its UCS anyway).
//!
//! [`export_specimen`] writes a specimen with its static UCS loading: both platens
//! closing at `ε̇ H/2`, as [`crate::procedure::ucs::run_ucs`].

mod data_file;
mod script;
mod specimen;
mod types;

pub use specimen::{export_specimen, specimen_steps};

use crate::dem::world::World;
use crate::dem::world::wall::{Wall, WallShape};
use crate::error::{Error, Result};
use glam::DVec3;
use std::path::Path;
use types::{AtomTypes, BondTypes, ClumpBodies};

/// Export options.
#[derive(Clone, Debug)]
pub struct ExportOptions {
    /// Steps the LAMMPS run takes.
    pub steps: u64,
    /// Time step, s (`None`: the world's, or its automatic step).
    pub dt: Option<f64>,
    /// Distinct radii per material kept exact before radius classes are used.
    pub max_radius_classes: usize,
    /// Steps between rows of `walls.csv` and thermo lines.
    pub output_every: u64,
    /// Also dump every ball each this many steps (0: no dump).
    pub dump_every: u64,
    /// One wall fix per wall and atom type (exact ball-wall stiffness per radius
    /// class); `false`: one fix per wall with the ball-count mean of the types'
    /// parameters (LAMMPS then loops over the atoms once per wall, not once per wall
    /// and type; the summary notes the largest wall-stiffness error).
    pub wall_fix_per_type: bool,
    /// Extra comment lines for the top of `in.lammps` (without the `# `).
    pub header: Vec<String>,
}

impl Default for ExportOptions {
    fn default() -> Self {
        ExportOptions {
            steps: 10_000,
            dt: None,
            max_radius_classes: 16,
            output_every: 100,
            dump_every: 0,
            wall_fix_per_type: true,
            header: Vec::new(),
        }
    }
}

/// What an export wrote and what it left out.
#[derive(Clone, Debug, Default)]
pub struct ExportSummary {
    /// Atoms written.
    pub atoms: usize,
    /// Atom types (material, radius class).
    pub atom_types: usize,
    /// Bonds written (intact ones).
    pub bonds: usize,
    /// Bond types.
    pub bond_types: usize,
    /// Largest relative error of a contact or bond stiffness from radius classes.
    pub max_stiffness_error: f64,
    /// Time step written, s.
    pub dt: f64,
    /// Rigid clumps written as `fix rigid` bodies.
    pub clumps: usize,
    /// Largest relative difference between LAMMPS's clump moment of inertia (the
    /// pebbles as separate spheres, densities scaled to the native mass) and the native
    /// principal moments (trace over trace).
    pub max_clump_inertia_error: f64,
    /// What was dropped or approximated, one line each.
    pub notes: Vec<String>,
}

/// `fixity` bits of a ball fixed in all six degrees of freedom: such balls are kept out
/// of the integrator (group `frozen`) and written at rest.
const ALL_FIXED: u8 = 0b11_1111;

fn fmt(x: f64) -> String {
    format!("{x:.17e}")
}

fn is_plane(w: &Wall) -> bool {
    matches!(w.shape, WallShape::Plane)
}

/// Write `data.lammps` and `in.lammps` for `world` into `dir` (created if needed).
pub fn export(world: &World, opts: &ExportOptions, dir: &Path) -> Result<ExportSummary> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    if world.balls.is_empty() {
        return Err(Error::argument(
            "world",
            "export lammps: the world has no balls",
        ));
    }
    let mut notes = Vec::new();
    let model = Model::new(world, opts, &mut notes)?;
    let mut s = ExportSummary {
        atoms: world.balls.len(),
        atom_types: model.types.types.len(),
        bonds: model.bonds.rows.len(),
        bond_types: model.bonds.types.len(),
        max_stiffness_error: model.types.contact_stiffness_error(world),
        dt: model.dt,
        clumps: world.clumps.len(),
        max_clump_inertia_error: model.clumps.max_inertia_error,
        notes,
    };
    let data_path = dir.join("data.lammps");
    std::fs::write(&data_path, model.data_file(opts.steps))
        .map_err(|e| Error::io(&data_path, e))?;
    // The script's header lists the notes so far; the wall-fix notes the script itself
    // adds go to the summary only.
    let script = model.input_script(opts, &mut s.notes);
    let in_path = dir.join("in.lammps");
    std::fs::write(&in_path, script).map_err(|e| Error::io(&in_path, e))?;
    Ok(s)
}

/// The world mapped to what LAMMPS needs: atom types, bond types, rigid bodies, the
/// frozen balls and the time step. Both files are written from it.
struct Model<'a> {
    world: &'a World,
    types: AtomTypes,
    bonds: BondTypes,
    clumps: ClumpBodies,
    /// Fully fixed balls (0-based), ascending.
    frozen: Vec<usize>,
    /// Time step written, s.
    dt: f64,
    /// Largest ball radius, m.
    rmax: f64,
}

impl<'a> Model<'a> {
    /// Map `world` (with at least one ball), pushing onto `notes` what is dropped or
    /// approximated, in this order: radius classes, bonds, what has no counterpart,
    /// clumps, cylinder walls.
    fn new(world: &'a World, opts: &ExportOptions, notes: &mut Vec<String>) -> Result<Self> {
        let b = &world.balls;
        let types = AtomTypes::classify(world, opts.max_radius_classes, notes);
        let bonds = BondTypes::collect(world, &types.of_ball, notes);
        let frozen: Vec<usize> = (0..b.len())
            .filter(|&i| b.fixity[i].0 == ALL_FIXED)
            .collect();
        dropped_notes(world, &frozen, notes);
        let clumps = ClumpBodies::new(world);
        clumps.note(world.clumps.len(), notes);
        let cylinders = world.walls.iter().filter(|w| !is_plane(w)).count();
        if cylinders > 0 {
            notes.push(format!("{cylinders} cylinder walls are not exported"));
        }
        Ok(Model {
            world,
            types,
            bonds,
            clumps,
            frozen,
            dt: time_step(world, opts.dt)?,
            rmax: b.radius.iter().copied().fold(0.0f64, f64::max),
        })
    }
}

/// The time step: `dt` if given, else the world's, else the automatic step of a
/// prepared copy of the world.
fn time_step(world: &World, dt: Option<f64>) -> Result<f64> {
    Ok(match dt {
        Some(dt) => dt,
        None if world.dt > 0.0 => world.dt,
        None => {
            let mut w = world.clone();
            w.prepare()?;
            w.dt
        }
    })
}

/// Notes for what has no LAMMPS counterpart and is dropped or simplified: local
/// damping, applied loads, wall servos, PSC, partial fixity (exported free) and
/// velocities of fully fixed balls (exported at rest).
fn dropped_notes(world: &World, frozen: &[usize], notes: &mut Vec<String>) {
    let b = &world.balls;
    if world.settings.damping > 0.0 {
        notes.push(format!(
            "local damping {} dropped (LAMMPS has no local damping); the run is undamped",
            world.settings.damping
        ));
    }
    if !world.loads.is_empty() {
        notes.push(format!("{} applied loads dropped", world.loads.len()));
    }
    if !world.servos.is_empty() {
        notes.push(format!(
            "{} wall servos dropped: walls move at their current velocity",
            world.servos.len()
        ));
    }
    if world.bond_materials.iter().any(|m| m.psc.is_some()) {
        notes
            .push("parallel-bond stress corrosion (PSC) has no LAMMPS counterpart: dropped".into());
    }
    let partial = b
        .fixity
        .iter()
        .filter(|f| f.0 != 0 && f.0 != ALL_FIXED)
        .count();
    if partial > 0 {
        notes.push(format!(
            "{partial} balls with some degrees of freedom fixed are exported free"
        ));
    }
    if frozen.iter().any(|&i| b.vel[i] != DVec3::ZERO) {
        notes.push("fully fixed balls with a velocity are exported at rest".into());
    }
}
