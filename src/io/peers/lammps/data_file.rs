//! `data.lammps`: header, box, `Atoms` (bpm/sphere), `Velocities`, `Bonds`.

use super::{ALL_FIXED, Model, fmt};
use glam::DVec3;
use std::fmt::Write as _;

/// `data.lammps`.
impl Model<'_> {
    /// The data file of a run of `steps` steps: counts, box, `Atoms` (bpm/sphere),
    /// `Velocities`, `Bonds`.
    pub(super) fn data_file(&self, steps: u64) -> String {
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
