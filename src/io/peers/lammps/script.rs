//! `in.lammps`: setup, pair and bond coefficients, groups and integration, gravity,
//! wall fixes, outputs and the run.

use super::{ExportOptions, Model, fmt, is_plane};
use crate::dem::world::material::ball_wall_params;
use crate::dem::world::wall::Wall;
use crate::laws::linear::LinearParams;
use glam::DVec3;
use std::fmt::Write as _;

/// A wall fix: fix id, its group, its ball-wall contact.
type WallFix = (String, String, LinearParams);

/// `in.lammps`.
impl Model<'_> {
    /// The input script; wall-fix choices that approximate are noted in `notes` (after
    /// the header has listed the notes so far).
    pub(super) fn input_script(&self, opts: &ExportOptions, notes: &mut Vec<String>) -> String {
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
