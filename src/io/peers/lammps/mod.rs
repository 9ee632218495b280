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

use crate::contact::linear::LinearParams;
use crate::contact::parallel_bond;
use crate::error::{Error, Result};
use crate::world::World;
use crate::world::ball::Balls;
use crate::world::material::{ball_ball_params, ball_wall_params};
use crate::world::wall::{Wall, WallShape};
use glam::DVec3;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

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

/// An atom type: a material at one radius (exact, or a radius class's mean).
struct AtomType {
    material: u32,
    radius: f64,
}

/// Atom types (material, radius class) and each ball's type.
///
/// LAMMPS's `hooke` stiffness is per pair of atom types, not per radius, so a type is
/// a material at one radius: each distinct radius of a material is its own type while
/// the material has at most `max_radius_classes` of them; beyond that the material's
/// radius range is cut into that many equal-width classes, and a class's radius (so its
/// contact stiffness) is the mean radius of its balls. Types are 0-based here, in
/// material order and ascending radius within a material; LAMMPS numbers them from 1.
struct AtomTypes {
    types: Vec<AtomType>,
    /// Type of each ball.
    of_ball: Vec<usize>,
}

impl AtomTypes {
    /// Types for the balls of `world`, with a note for each material put in classes.
    fn classify(world: &World, max_radius_classes: usize, notes: &mut Vec<String>) -> Self {
        let b = &world.balls;
        let n = b.len();
        let nc = max_radius_classes.max(1);
        let mut at = AtomTypes {
            types: Vec::new(),
            of_ball: vec![0usize; n],
        };
        for m in 0..world.materials.len() as u32 {
            let members: Vec<usize> = (0..n).filter(|&i| b.material[i] == m).collect();
            if members.is_empty() {
                continue;
            }
            let mut radii: Vec<f64> = members.iter().map(|&i| b.radius[i]).collect();
            radii.sort_by(f64::total_cmp);
            radii.dedup();
            if radii.len() <= nc {
                at.exact(b, m, &members, &radii);
            } else {
                let classes = at.classes(b, m, &members, (radii[0], radii[radii.len() - 1]), nc);
                notes.push(format!(
                    "material `{}`: {} distinct radii put in {} radius classes; contact \
                     stiffness is the class mean's",
                    world.materials[m as usize].name,
                    radii.len(),
                    classes
                ));
            }
        }
        at
    }

    /// One type per distinct radius (`radii`, ascending) of material `m`'s `members`.
    fn exact(&mut self, b: &Balls, m: u32, members: &[usize], radii: &[f64]) {
        let first = self.types.len();
        for &r in radii {
            self.types.push(AtomType {
                material: m,
                radius: r,
            });
        }
        for &i in members {
            let k = radii.iter().position(|&r| r == b.radius[i]).unwrap();
            self.of_ball[i] = first + k;
        }
    }

    /// `nc` equal-width classes over `(lo, hi)` for material `m`'s `members`, each at
    /// its balls' mean radius; empty classes get no type. Returns the classes used.
    fn classes(
        &mut self,
        b: &Balls,
        m: u32,
        members: &[usize],
        (lo, hi): (f64, f64),
        nc: usize,
    ) -> usize {
        let class = |r: f64| (((r - lo) / (hi - lo) * nc as f64) as usize).min(nc - 1);
        let mut sum = vec![(0.0f64, 0usize); nc];
        for &i in members {
            let c = class(b.radius[i]);
            sum[c].0 += b.radius[i];
            sum[c].1 += 1;
        }
        let mut index = vec![usize::MAX; nc];
        for (c, &(total, count)) in sum.iter().enumerate() {
            if count > 0 {
                index[c] = self.types.len();
                self.types.push(AtomType {
                    material: m,
                    radius: total / count as f64,
                });
            }
        }
        for &i in members {
            self.of_ball[i] = index[class(b.radius[i])];
        }
        index.iter().filter(|&&x| x != usize::MAX).count()
    }

    /// The linear contact between types `ta` and `tb`: the native ball-ball law at the
    /// types' materials and radii (a `pair_coeff` line).
    fn pair_params(&self, world: &World, ta: usize, tb: usize) -> LinearParams {
        let (a, c) = (&self.types[ta], &self.types[tb]);
        ball_ball_params(
            &world.materials[a.material as usize],
            a.radius,
            &world.materials[c.material as usize],
            c.radius,
        )
    }

    /// Largest relative normal-stiffness error that radius classes cause, over the
    /// world's actual contacts (0 when every radius has its own type).
    fn contact_stiffness_error(&self, world: &World) -> f64 {
        let c = &world.contacts;
        let mut err = 0.0f64;
        for k in 0..c.len() {
            let (i, j) = (c.a[k] as usize, c.b[k] as usize);
            let exact = c.params[k].kn;
            let typed = self.pair_params(world, self.of_ball[i], self.of_ball[j]).kn;
            if exact > 0.0 {
                err = err.max((typed - exact).abs() / exact);
            }
        }
        err
    }
}

/// A bond type: (bond material, lower atom type, higher atom type).
type BondKey = (u32, usize, usize);

/// Sums over a bond type's bonds of its `bond_coeff` values (the coefficients written
/// are their means).
#[derive(Default)]
struct BondAcc {
    kr: f64,
    ks: f64,
    kt: f64,
    kb: f64,
    fcr: f64,
    fcs: f64,
    tct: f64,
    tcb: f64,
    count: usize,
}

/// Intact parallel bonds as `bond_style bpm/rotational` bonds.
///
/// Per bond of radius R̄ (area Ā, inertia Ī, polar J̄): stiffnesses `Kr = k̄nĀ, Ks = k̄sĀ,
/// Kt = k̄sJ̄, Kb = k̄nĪ` and break limits `Fcr = σ̄cĀ, Fcs = c̄Ā, Tct = c̄J̄/R̄, Tcb =
/// σ̄cĪ/R̄` (bpm/rotational breaks on the sum of the four ratios, which is not
/// Formula (1)); a bond type's coefficients are the means over its bonds. Types are
/// numbered from 1 in key order, bonds from 1 in the world's order; broken bonds are
/// left out.
struct BondTypes {
    types: BTreeMap<BondKey, BondAcc>,
    /// LAMMPS bond type of each key.
    index: BTreeMap<BondKey, usize>,
    /// Intact bonds: type and the two balls (0-based).
    rows: Vec<(BondKey, usize, usize)>,
}

impl BondTypes {
    /// Bond types of `world`'s intact bonds (balls typed by `of_ball`), with notes for
    /// broken bonds, bonds installed with `linear = "reset"` and strengths averaged
    /// over a type.
    fn collect(world: &World, of_ball: &[usize], notes: &mut Vec<String>) -> Self {
        let bl = &world.bonds;
        let mut types: BTreeMap<BondKey, BondAcc> = BTreeMap::new();
        let mut rows = Vec::new();
        let mut reset = 0usize;
        let mut broken = 0usize;
        for m in 0..bl.len() {
            if !bl.intact[m] {
                broken += 1;
                continue;
            }
            if bl.linear_ref[m] != 0.0 {
                reset += 1;
            }
            let (i, j) = (bl.a[m] as usize, bl.b[m] as usize);
            let key = (
                bl.material[m],
                of_ball[i].min(of_ball[j]),
                of_ball[i].max(of_ball[j]),
            );
            let r = bl.radius[m];
            let (area, inertia, polar) = (
                parallel_bond::area(r),
                parallel_bond::inertia(r),
                parallel_bond::polar(r),
            );
            let acc = types.entry(key).or_default();
            acc.kr += bl.kn[m] * area;
            acc.ks += bl.ks[m] * area;
            acc.kt += bl.ks[m] * polar;
            acc.kb += bl.kn[m] * inertia;
            acc.fcr += bl.sigma_c[m] * area;
            acc.fcs += bl.cohesion[m] * area;
            acc.tct += bl.cohesion[m] * polar / r;
            acc.tcb += bl.sigma_c[m] * inertia / r;
            acc.count += 1;
            rows.push((key, i, j));
        }
        let index = types
            .keys()
            .enumerate()
            .map(|(k, key)| (*key, k + 1))
            .collect();
        if broken > 0 {
            notes.push(format!("{broken} broken bonds are not exported"));
        }
        if reset > 0 {
            notes.push(format!(
                "{reset} bonds were installed with linear = \"reset\": LAMMPS has no reference \
                 gap, so their contact acts on the full overlap (native: overlap less the \
                 overlap at bonding)"
            ));
        }
        if types.values().any(|a| a.count > 1) {
            let spread = rows.len() > types.len();
            if spread && (0..bl.len()).any(|m| bl.intact[m] && bl.sigma_c[m] != bl.sigma_c[0]) {
                notes.push(
                    "bond strengths vary bond by bond: break limits are the bond type's mean"
                        .into(),
                );
            }
        }
        BondTypes { types, index, rows }
    }
}

/// Rigid clumps as `fix rigid` bodies (`bodystyle molecule`).
///
/// Molecule id = clump index + 1, free balls molecule 0. LAMMPS computes a body's mass
/// properties from its pebbles as separate spheres, which counts overlaps twice, so
/// each clump's pebble densities are scaled for their total to be the native clump
/// mass (the union's); the centroid and inertia then differ by the overlap lenses.
struct ClumpBodies {
    /// Molecule id of each ball.
    molecule: Vec<usize>,
    /// Factor on each ball's density (1 off clumps).
    density_scale: Vec<f64>,
    /// Largest relative difference of LAMMPS's moment-of-inertia trace (spheres,
    /// parallel axes, scaled masses) from the native principal moments'.
    max_inertia_error: f64,
}

impl ClumpBodies {
    fn new(world: &World) -> Self {
        let b = &world.balls;
        let n = b.len();
        let mut bodies = ClumpBodies {
            molecule: vec![0usize; n],
            density_scale: vec![1.0f64; n],
            max_inertia_error: 0.0,
        };
        for (c, cl) in world.clumps.iter().enumerate() {
            let sum: f64 = cl.pebbles.iter().map(|&p| b.mass[p as usize]).sum();
            let k = if sum > 0.0 { cl.mass / sum } else { 1.0 };
            let mut com = DVec3::ZERO;
            for &p in &cl.pebbles {
                let p = p as usize;
                bodies.molecule[p] = c + 1;
                bodies.density_scale[p] = k;
                com += b.pos[p] * (b.mass[p] * k);
            }
            com /= cl.mass;
            let mut trace = 0.0;
            for &p in &cl.pebbles {
                let p = p as usize;
                let m = b.mass[p] * k;
                trace += 3.0 * 0.4 * m * b.radius[p].powi(2)
                    + 2.0 * m * (b.pos[p] - com).length_squared();
            }
            let native = cl.moments.x + cl.moments.y + cl.moments.z;
            if native > 0.0 {
                bodies.max_inertia_error = bodies
                    .max_inertia_error
                    .max((trace - native).abs() / native);
            }
        }
        bodies
    }

    /// Notes on what the `clumps` bodies approximate (none without clumps).
    fn note(&self, clumps: usize, notes: &mut Vec<String>) {
        if clumps == 0 {
            return;
        }
        notes.push(format!(
            "{} clumps as fix rigid bodies (molecule ids); LAMMPS sums the pebbles as separate \
             spheres, so overlaps count twice: pebble densities are scaled to the native \
             clump mass, and the moments of inertia differ from the native ones by up to \
             {:.2e} (trace)",
            clumps, self.max_inertia_error
        ));
        notes.push(
            "fix rigid does not turn a pebble's bpm/sphere quaternion: the bending and \
             twisting springs of bonds on clump pebbles do not see the clump's rotation"
                .into(),
        );
    }
}

/// `data.lammps`.
impl Model<'_> {
    /// The data file of a run of `steps` steps: counts, box, `Atoms` (bpm/sphere),
    /// `Velocities`, `Bonds`.
    fn data_file(&self, steps: u64) -> String {
        let mut d = String::new();
        self.data_header(&mut d, steps as f64 * self.dt);
        self.atoms_section(&mut d);
        self.velocities_section(&mut d);
        self.bonds_section(&mut d);
        d
    }

    /// Counts (bonds with room for the most bonds and specials of one atom: 4 specials
    /// per bond) and the box; `travel` is the run's duration, s.
    fn data_header(&self, d: &mut String, travel: f64) {
        let n = self.world.balls.len();
        let rows = &self.bonds.rows;
        let _ = writeln!(
            d,
            "LAMMPS data file written by backfill-creep (export lammps)\n"
        );
        let _ = writeln!(d, "{n} atoms\n{} atom types", self.types.types.len());
        if !rows.is_empty() {
            let mut per_atom = vec![0usize; n];
            for (_, i, j) in rows {
                per_atom[*i] += 1;
                per_atom[*j] += 1;
            }
            let maxb = per_atom.iter().copied().max().unwrap_or(0);
            let _ = writeln!(
                d,
                "{} bonds\n{} bond types\n{} extra bond per atom\n{} extra special per atom",
                rows.len(),
                self.bonds.types.len(),
                maxb,
                4 * maxb.max(1)
            );
        }
        let _ = writeln!(d);
        let (lo, hi) = self.simulation_box(travel);
        for (c, name) in ["x", "y", "z"].iter().enumerate() {
            let _ = writeln!(d, "{} {} {name}lo {name}hi", fmt(lo[c]), fmt(hi[c]));
        }
    }

    /// Box: balls and wall points with a margin of the largest diameter plus the travel
    /// of moving walls over `travel` seconds.
    fn simulation_box(&self, travel: f64) -> (DVec3, DVec3) {
        let b = &self.world.balls;
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for (p, &r) in b.pos.iter().zip(&b.radius) {
            lo = lo.min(*p - DVec3::splat(r));
            hi = hi.max(*p + DVec3::splat(r));
        }
        for w in &self.world.walls {
            for p in [w.point, w.point + w.velocity * travel] {
                for c in 0..3 {
                    // only bound along the wall's own normal direction
                    if w.normal[c].abs() > 0.5 {
                        lo[c] = lo[c].min(p[c]);
                        hi[c] = hi[c].max(p[c]);
                    }
                }
            }
        }
        let margin = 2.0 * self.rmax + 1e-12;
        (lo - DVec3::splat(margin), hi + DVec3::splat(margin))
    }

    /// `Atoms`: the density is the ball's (a clump pebble's scaled to the clump mass).
    fn atoms_section(&self, d: &mut String) {
        let b = &self.world.balls;
        // bpm/sphere columns: id molecule type diameter density x y z
        let _ = writeln!(d, "\nAtoms # bpm/sphere\n");
        for i in 0..b.len() {
            let density = b.mass[i] * self.clumps.density_scale[i]
                / (4.0 / 3.0 * std::f64::consts::PI * b.radius[i].powi(3));
            let _ = writeln!(
                d,
                "{} {} {} {} {} {} {} {}",
                i + 1,
                self.clumps.molecule[i],
                self.types.of_ball[i] + 1,
                fmt(2.0 * b.radius[i]),
                fmt(density),
                fmt(b.pos[i].x),
                fmt(b.pos[i].y),
                fmt(b.pos[i].z)
            );
        }
    }

    /// `Velocities`: velocity and spin at the state's time `t` (velocity Verlet's),
    /// see [`Model::velocity`].
    fn velocities_section(&self, d: &mut String) {
        let _ = writeln!(d, "\nVelocities\n");
        let half = if self.world.initialized {
            0.5 * self.world.dt
        } else {
            0.0
        };
        for i in 0..self.world.balls.len() {
            let (v, w) = self.velocity(i, half);
            let _ = writeln!(
                d,
                "{} {} {} {} {} {} {}",
                i + 1,
                fmt(v.x),
                fmt(v.y),
                fmt(v.z),
                fmt(w.x),
                fmt(w.y),
                fmt(w.z)
            );
        }
    }

    /// Velocity and spin of ball `i`: a clump pebble's from its clump, a fully fixed
    /// ball's zero, and a free ball's leapfrog `v(t − Δt/2)` moved to `v(t)` with its
    /// current force and moment when the world has forces (`half` = Δt/2, else 0).
    fn velocity(&self, i: usize, half: f64) -> (DVec3, DVec3) {
        let (world, b) = (self.world, &self.world.balls);
        let (mut v, mut w) = (b.vel[i], b.spin[i]);
        let molecule = self.clumps.molecule[i];
        if molecule > 0 {
            // a pebble moves with its clump (fix rigid re-derives the body's velocity
            // and angular momentum from these at set-up); the half-step shift is left out
            let cl = &world.clumps[molecule - 1];
            v = cl.vel + cl.spin.cross(b.pos[i] - cl.pos);
            w = cl.spin;
        } else if b.fixity[i].0 == ALL_FIXED {
            v = DVec3::ZERO;
            w = DVec3::ZERO;
        } else if half > 0.0 {
            let m = b.mass[i] * b.mass_scale[i];
            v += (b.force[i] + world.settings.gravity * b.mass[i]) * (half / m);
            w += b.moment[i] * (half / (b.inertia[i] * b.mass_scale[i]));
        }
        (v, w)
    }

    /// `Bonds`: id, bond type, the two atoms.
    fn bonds_section(&self, d: &mut String) {
        if self.bonds.rows.is_empty() {
            return;
        }
        let _ = writeln!(d, "\nBonds\n");
        for (k, (key, i, j)) in self.bonds.rows.iter().enumerate() {
            let _ = writeln!(d, "{} {} {} {}", k + 1, self.bonds.index[key], i + 1, j + 1);
        }
    }
}

/// A wall fix: fix id, its group, its ball-wall contact.
type WallFix = (String, String, LinearParams);

/// `in.lammps`.
impl Model<'_> {
    /// The input script; wall-fix choices that approximate are noted in `notes` (after
    /// the header has listed the notes so far).
    fn input_script(&self, opts: &ExportOptions, notes: &mut Vec<String>) -> String {
        let mut t = String::new();
        script_header(&mut t, opts, notes);
        self.setup(&mut t);
        self.pair_coeffs(&mut t);
        self.bond_coeffs(&mut t);
        let per_type = self.wall_fix_per_type(opts, notes);
        self.groups_and_integration(&mut t, per_type);
        self.gravity(&mut t);
        let mut wall_force_terms = Vec::new();
        for (k, w) in self.world.walls.iter().enumerate() {
            if is_plane(w) {
                wall_force_terms.extend(self.plane_wall(&mut t, k + 1, w, per_type, notes));
            }
        }
        self.output_and_run(&mut t, opts, &wall_force_terms);
        t
    }

    /// Units, atom style, boundary, `read_data`, neighbour list (the world's skin, else
    /// 0.2 R_max) and the ghost cutoff for long bonds.
    fn setup(&self, t: &mut String) {
        let b = &self.world.balls;
        let _ = writeln!(
            t,
            "units           si\n\
             atom_style      bpm/sphere\n\
             atom_modify     map array\n\
             boundary        m m m\n\
             newton          on off\n\
             comm_modify     vel yes\n\
             read_data       data.lammps"
        );
        let skin = if self.world.settings.skin > 0.0 {
            self.world.settings.skin
        } else {
            0.2 * self.rmax
        };
        let _ = writeln!(
            t,
            "neighbor        {} bin\nneigh_modify    delay 0 every 1 check yes",
            fmt(skin)
        );
        // Ghost atoms must reach across the longest bond (LAMMPS's estimate is 1.5 times
        // its length); the default cutoff is the pair cutoff 2 R_max plus the skin.
        let longest = self
            .bonds
            .rows
            .iter()
            .map(|(_, i, j)| (b.pos[*i] - b.pos[*j]).length())
            .fold(0.0f64, f64::max);
        if 1.5 * longest > 2.0 * self.rmax {
            let _ = writeln!(t, "comm_modify     cutoff {}", fmt(1.5 * longest + skin));
        }
    }

    /// `pair_style granular`: per pair of atom types `hooke kn 0` with `tangential
    /// linear_history ks 0 μ` (zero damping).
    fn pair_coeffs(&self, t: &mut String) {
        let nt = self.types.types.len();
        let _ = writeln!(t, "pair_style      granular");
        for ta in 0..nt {
            for tb in ta..nt {
                let p = self.types.pair_params(self.world, ta, tb);
                let _ = writeln!(
                    t,
                    "pair_coeff      {} {} hooke {} 0.0 tangential linear_history {} 0.0 {}",
                    ta + 1,
                    tb + 1,
                    fmt(p.kn),
                    fmt(p.ks),
                    fmt(p.mu)
                );
            }
        }
    }

    /// `bond_style bpm/rotational` with `smooth no`, one `bond_coeff` per bond type
    /// (the means of [`BondTypes`], zero damping). Bonded pairs keep their contact
    /// (`overlay/pair yes`, `special_bonds lj 1 1 1`).
    fn bond_coeffs(&self, t: &mut String) {
        if self.bonds.rows.is_empty() {
            return;
        }
        let _ = writeln!(
            t,
            "special_bonds   lj 1 1 1 coul 1 1 1\n\
             bond_style      bpm/rotational overlay/pair yes smooth no"
        );
        for (key, acc) in &self.bonds.types {
            let c = acc.count as f64;
            let _ = writeln!(
                t,
                "bond_coeff      {} {} {} {} {} {} {} {} {} 0.0 0.0 0.0 0.0",
                self.bonds.index[key],
                fmt(acc.kr / c),
                fmt(acc.ks / c),
                fmt(acc.kt / c),
                fmt(acc.kb / c),
                fmt(acc.fcr / c),
                fmt(acc.fcs / c),
                fmt(acc.tct / c),
                fmt(acc.tcb / c)
            );
        }
    }

    /// Whether walls get one fix per atom type (exact ball-wall stiffness): as asked
    /// (always with a single type), if the type groups fit in LAMMPS's group limit;
    /// a note when they do not.
    fn wall_fix_per_type(&self, opts: &ExportOptions, notes: &mut Vec<String>) -> bool {
        let nt = self.types.types.len();
        let (frozen, clumps) = (!self.frozen.is_empty(), !self.world.clumps.is_empty());
        // LAMMPS allows 32 groups (with `all`): per-type wall fixes need one per atom type
        // besides `all`, `frozen`, `clumps` and `mobile`.
        let fixed_groups =
            1 + usize::from(frozen) + 2 * usize::from(clumps) + usize::from(frozen && !clumps);
        let fits = nt + fixed_groups <= 32;
        if opts.wall_fix_per_type && !fits {
            notes.push(format!(
                "{} atom types exceed LAMMPS's 32 groups for per-type wall fixes: one wall fix \
                 per wall with the mean stiffness (use --max-radius-classes {} for exact ones)",
                nt,
                (32 - fixed_groups) / self.world.materials.len().max(1)
            ));
        }
        (opts.wall_fix_per_type || nt == 1) && fits
    }

    /// Groups (`t<k>` per atom type for per-type wall fixes, `frozen`, `clumps`,
    /// `mobile` = all but those) and integrators: `nve/bpm/sphere` for the free balls,
    /// `fix rigid` (molecule bodies, pair interactions inside a clump excluded) for the
    /// clumps; frozen balls are not integrated.
    fn groups_and_integration(&self, t: &mut String, per_type: bool) {
        let (frozen, clumps) = (!self.frozen.is_empty(), !self.world.clumps.is_empty());
        if per_type {
            for k in 1..=self.types.types.len() {
                let _ = writeln!(t, "group           t{k} type {k}");
            }
        }
        if frozen {
            let ids: Vec<String> = self.frozen.iter().map(|i| (i + 1).to_string()).collect();
            let _ = writeln!(t, "group           frozen id {}", ids.join(" "));
        }
        if clumps {
            let _ = writeln!(t, "group           clumps molecule > 0");
        }
        let mobile = match (frozen, clumps) {
            (false, false) => None,
            (true, false) => Some("frozen"),
            (false, true) => Some("clumps"),
            (true, true) => Some("frozen clumps"),
        };
        if let Some(fixed) = mobile {
            let _ = writeln!(t, "group           mobile subtract all {fixed}");
        }
        let free_group = if mobile.is_some() { "mobile" } else { "all" };
        let _ = writeln!(t, "fix             integ {free_group} nve/bpm/sphere");
        if clumps {
            let _ = writeln!(
                t,
                "neigh_modify    exclude molecule/intra clumps\n\
                 fix             rigid clumps rigid molecule"
            );
        }
    }

    /// `fix gravity` (none without gravity).
    fn gravity(&self, t: &mut String) {
        let g = self.world.settings.gravity;
        if g != DVec3::ZERO {
            let _ = writeln!(
                t,
                "fix             grav all gravity {} vector {} {} {}",
                fmt(g.length()),
                fmt(g.x / g.length()),
                fmt(g.y / g.length()),
                fmt(g.z / g.length())
            );
        }
    }

    /// Planar wall `id` (1-based wall index): a `plane` region (moving at the wall's
    /// constant velocity if it moves: displacement variables `w<id>d<axis>`), its
    /// `wall/gran/region` fixes with `contacts`, the fixes' force on the balls reduced
    /// per axis, and the force of the balls on the wall as variables `w<id>f<axis>`,
    /// whose names are returned.
    fn plane_wall(
        &self,
        t: &mut String,
        id: usize,
        w: &Wall,
        per_type: bool,
        notes: &mut Vec<String>,
    ) -> Vec<String> {
        let mv = if w.velocity != DVec3::ZERO {
            for (c, axis) in ["x", "y", "z"].iter().enumerate() {
                let _ = writeln!(
                    t,
                    "variable        w{id}d{axis} equal {}*time",
                    fmt(w.velocity[c])
                );
            }
            format!(" move v_w{id}dx v_w{id}dy v_w{id}dz")
        } else {
            String::new()
        };
        let _ = writeln!(
            t,
            "region          w{id} plane {} {} {} {} {} {} side in{mv}",
            fmt(w.point.x),
            fmt(w.point.y),
            fmt(w.point.z),
            fmt(w.normal.x),
            fmt(w.normal.y),
            fmt(w.normal.z)
        );
        let mut terms = [Vec::new(), Vec::new(), Vec::new()];
        for (fid, group, p) in &self.wall_fixes(id, w, per_type, notes) {
            let _ = writeln!(
                t,
                "fix             {fid} {group} wall/gran/region granular hooke {} 0.0 tangential \
                 linear_history {} 0.0 {} region w{id} contacts",
                fmt(p.kn),
                fmt(p.ks),
                fmt(p.mu)
            );
            for (c, term) in terms.iter_mut().enumerate() {
                let _ = writeln!(
                    t,
                    "compute         {fid}f{c} {group} reduce sum f_{fid}[{}]",
                    c + 2
                );
                term.push(format!("c_{fid}f{c}"));
            }
        }
        let mut names = Vec::new();
        for (c, axis) in ["x", "y", "z"].iter().enumerate() {
            // force of the balls on the wall: minus the wall's force on the balls
            let _ = writeln!(
                t,
                "variable        w{id}f{axis} equal -({})",
                terms[c].join("+")
            );
            names.push(format!("w{id}f{axis}"));
        }
        names
    }

    /// The fixes of wall `id`: per type, fix `w<id>t<k>` on group `t<k>` with the
    /// native ball-wall law at the type's radius; otherwise one fix `w<id>` on `all`
    /// with the ball-count mean of the types' parameters (and a note of the largest
    /// stiffness error this causes).
    fn wall_fixes(
        &self,
        id: usize,
        w: &Wall,
        per_type: bool,
        notes: &mut Vec<String>,
    ) -> Vec<WallFix> {
        let world = self.world;
        let params: Vec<_> = self
            .types
            .types
            .iter()
            .map(|at| {
                ball_wall_params(
                    &world.materials[at.material as usize],
                    at.radius,
                    &world.materials[w.material as usize],
                )
            })
            .collect();
        if per_type {
            return params
                .iter()
                .enumerate()
                .map(|(ty, p)| (format!("w{id}t{}", ty + 1), format!("t{}", ty + 1), *p))
                .collect();
        }
        let mut count = vec![0usize; params.len()];
        for &ty in &self.types.of_ball {
            count[ty] += 1;
        }
        let total = world.balls.len() as f64;
        let mean = |f: &dyn Fn(&LinearParams) -> f64| {
            params
                .iter()
                .zip(&count)
                .map(|(p, &c)| f(p) * c as f64)
                .sum::<f64>()
                / total
        };
        let p = LinearParams {
            kn: mean(&|p| p.kn),
            ks: mean(&|p| p.ks),
            mu: mean(&|p| p.mu),
        };
        let err = params
            .iter()
            .map(|q| (q.kn - p.kn).abs() / q.kn)
            .fold(0.0f64, f64::max);
        notes.push(format!(
            "wall {}: one wall fix with the mean ball-wall stiffness (largest relative \
             stiffness error {err:.2e})",
            w.id
        ));
        vec![(format!("w{id}"), "all".into(), p)]
    }

    /// Time step, `walls.csv` (step, time, moving walls' displacements, every planar
    /// wall's force; written by `fix print` each `output_every` steps), the optional
    /// ball dump, thermo and the run.
    fn output_and_run(&self, t: &mut String, opts: &ExportOptions, wall_force_terms: &[String]) {
        let world = self.world;
        let _ = writeln!(t, "timestep        {}", fmt(self.dt));
        let mut cols = vec!["step".to_string(), "time".to_string()];
        let mut vals = vec!["$(step)".to_string(), "$(time:%.16e)".to_string()];
        for (k, w) in world.walls.iter().enumerate() {
            if w.velocity != DVec3::ZERO && is_plane(w) {
                for axis in ["x", "y", "z"] {
                    cols.push(format!("wall{}_d{axis}", k + 1));
                    vals.push(format!("$(v_w{}d{axis}:%.16e)", k + 1));
                }
            }
        }
        for v in wall_force_terms {
            cols.push(v.replace('w', "wall").replace('f', "_f"));
            vals.push(format!("$(v_{v}:%.16e)"));
        }
        if !world.walls.is_empty() {
            let _ = writeln!(
                t,
                "fix             out all print {} \"{}\" file walls.csv screen no title \"{}\"",
                opts.output_every.max(1),
                vals.join(","),
                cols.join(",")
            );
        }
        if opts.dump_every > 0 {
            let _ = writeln!(
                t,
                "dump            d all custom {} balls.dump id type radius x y z vx vy vz fx fy fz\n\
                 dump_modify     d sort id format float %.16e",
                opts.dump_every
            );
        }
        let _ = writeln!(
            t,
            "thermo_style    custom step time atoms{}\nthermo          {}\nrun             {}",
            // with fix rigid bodies the default temperature compute counts too few degrees
            // of freedom (all of a clump's are removed from its atoms) and stops the run
            if world.clumps.is_empty() { " ke" } else { "" },
            opts.output_every.max(1),
            opts.steps
        );
    }
}

/// The comment header: what the file is, `opts.header`, then `notes` (`# note: `).
fn script_header(t: &mut String, opts: &ExportOptions, notes: &[String]) {
    let _ = writeln!(
        t,
        "# LAMMPS input written by backfill-creep (export lammps); LAMMPS 22 Jul 2025\n\
         # (GRANULAR, BPM). Run: lmp -in in.lammps   or   mpirun -np N lmp -in in.lammps\n\
         # Kept and dropped: see VALIDATION.md (LAMMPS export) and the notes below.\n#"
    );
    for line in &opts.header {
        let _ = writeln!(t, "# {line}");
    }
    for note in notes {
        let _ = writeln!(t, "# note: {note}");
    }
}

/// Export `specimen` with a static UCS loading: both platens closing at `ε̇ H/2`
/// (the convention of [`crate::procedure::ucs::run_ucs`]), the lateral surface free.
/// `in.lammps` opens with what the export keeps of the specimen model; `walls.csv`
/// gives the platen displacements and forces (wall 1 bottom, wall 2 top).
pub fn export_specimen(
    specimen: &crate::specimen::genesis::Specimen,
    strain_rate_per_s: f64,
    opts: &ExportOptions,
    dir: &Path,
) -> Result<ExportSummary> {
    use crate::specimen::genesis::{BOTTOM, TOP};
    if !(strain_rate_per_s > 0.0 && strain_rate_per_s.is_finite()) {
        return Err(Error::argument(
            "--strain-rate",
            format!("{strain_rate_per_s} is out of range; accepted: > 0"),
        ));
    }
    let mut world = specimen.world.clone();
    let v = 0.5 * strain_rate_per_s * specimen.height_ref_m;
    world.walls[BOTTOM].velocity = DVec3::Z * v;
    world.walls[TOP].velocity = -DVec3::Z * v;
    world.servos.clear();
    let mut opts = opts.clone();
    let keep = matches!(
        specimen.spec.linear_at_bonding,
        crate::world::bond::LinearAtBonding::Keep
    );
    let mut header = vec![
        format!(
            "Specimen: Type-{} ({:?} resolution, seed {}), radius {} m, reference height {} m.",
            specimen.spec.specimen_type.label(),
            specimen.spec.resolution,
            specimen.spec.seed,
            specimen.spec.radius_m,
            specimen.height_ref_m
        ),
        format!(
            "Static UCS: both platens close at {v:e} m/s (strain rate {strain_rate_per_s:e} /s, \
             each platen at rate*H/2); axial stress = (bottom + top platen force)/2 / (pi R^2)."
        ),
        "Kept: balls, linear contacts (hooke + linear_history, no damping), intact parallel \
         bonds (bpm/rotational, smooth no, break limits by bpm's sum rule, not Formula (1)), \
         rock clumps as fix rigid bodies, the two platens (wall/gran/region)."
            .into(),
        "Not kept: PSC (stress corrosion has no LAMMPS counterpart: this is the bonded-particle \
         model at its current bond radii under static loading); local damping (LAMMPS has \
         none: the run is undamped, the native UCS uses 0.7)."
            .into(),
        if keep {
            "Linear part at bonding: the specimen was bonded with linear_at_bonding = keep, \
             which is what LAMMPS does (no reference gap): contacts of bonded pairs act on \
             the full overlap."
                .into()
        } else {
            "Linear part at bonding: the specimen was bonded with linear_at_bonding = reset; \
             LAMMPS has no reference gap, so bonded contacts act on the full overlap here \
             (native: overlap less the overlap at bonding). Only keep matches."
                .into()
        },
        "Clump mass properties: LAMMPS computes them from the pebbles as separate spheres \
         (overlaps count twice); pebble densities are scaled to the native clump mass."
            .into(),
    ];
    header.append(&mut opts.header);
    opts.header = header;
    export(&world, &opts, dir)
}

/// Steps for a specimen export to reach `max_strain` at `strain_rate_per_s` with the
/// time step `dt` (`None`: the specimen world's, or its automatic step).
pub fn specimen_steps(
    specimen: &crate::specimen::genesis::Specimen,
    strain_rate_per_s: f64,
    max_strain: f64,
    dt: Option<f64>,
) -> Result<u64> {
    if !(max_strain > 0.0 && max_strain < 0.5) {
        return Err(Error::argument(
            "--max-strain",
            format!("{max_strain} is out of range; accepted: (0, 0.5)"),
        ));
    }
    let dt = time_step(&specimen.world, dt)?;
    Ok((max_strain / strain_rate_per_s / dt).ceil() as u64)
}
