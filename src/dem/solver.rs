//! One solver cycle, in PFC's order (Itasca PFC *Calculation Cycle*):
//!
//! 1. law of motion for balls and walls, with the forces of the previous cycle
//!    ([`crate::dem::motion`]); the time advances;
//! 2. contact detection: rebuild the candidate lists if the skin rule calls for it
//!    ([`crate::dem::neighbor`]), refreshing the automatic time step;
//! 3. force-displacement: every candidate pair, in key order, through the linear law
//!    ([`crate::laws::linear`]) and, if bonded, the parallel bond
//!    ([`crate::laws::parallel_bond`]) acting beside it, accumulated into balls and
//!    walls in that order, so the result is bitwise repeatable; a bond that fails is
//!    logged as a crack.
//!
//! Wall servos ([`crate::dem::servo`]) set their walls' velocities before step 1.
//!
//! The time-step loop allocates nothing once the contact buffers have grown.

use crate::dem::contacts::{ContactList, NO_BOND};
use crate::dem::energy::EnergyReport;
use crate::dem::motion::ball_step;
use crate::dem::world::ball::{Balls, NO_BODY};
use crate::dem::world::bond::{BondList, BondRec};
use crate::dem::world::clump::{ClumpLoad, gather_loads, place_pebbles};
use crate::dem::world::material::{ball_ball_params, ball_wall_params};
use crate::dem::world::wall::WallShape;
use crate::dem::world::{Crack, TimeStep, World};
use crate::error::{Error, Result};
use crate::laws::geometry::{PlaneRotation, same_bits};
use crate::laws::linear::{linear_force_return_map, return_map_dissipation, strain_energy};
use crate::laws::parallel_bond::{self, FailureMode, Increment};
use glam::DVec3;

impl World {
    /// Build the contact lists, choose the time step and compute the forces of the
    /// initial state; the ledger's initial energy is taken here. Called by the first
    /// [`World::cycle`] if not called before.
    pub fn prepare(&mut self) -> Result<()> {
        if let TimeStep::Fixed(dt) = self.settings.timestep {
            self.dt = dt;
        }
        self.rebuild_contacts()?;
        self.forces(0.0);
        self.dt_prev = 0.0;
        self.initialized = true;
        let e = self.energy();
        self.ledger.initial_total = e.total;
        self.ledger.initial_gravity = e.gravity_potential;
        Ok(())
    }

    /// Advance one time step.
    pub fn cycle(&mut self) -> Result<()> {
        if !self.initialized {
            self.prepare()?;
        }
        if !self.servos.is_empty() {
            crate::dem::servo::apply_servos(
                &mut self.servos,
                &mut self.walls,
                &self.wall_contacts,
                self.dt,
            );
        }
        self.motion()?;
        self.time += self.dt;
        self.step += 1;
        self.dt_prev = self.dt;
        if self
            .neighbor
            .needs_rebuild(&self.balls, &self.walls, self.settings.skin)
        {
            self.rebuild_contacts()?;
        }
        self.forces(self.dt_prev);
        Ok(())
    }

    /// Advance `n` steps.
    pub fn run(&mut self, n: u64) -> Result<()> {
        for _ in 0..n {
            self.cycle()?;
        }
        Ok(())
    }

    /// Rebuild the candidate contact lists and refresh the automatic time step.
    pub fn rebuild_contacts(&mut self) -> Result<()> {
        let mut extra = std::mem::take(&mut self.bond_keys);
        extra.clear();
        for k in 0..self.bonds.len() {
            if self.bonds.rec[k].intact {
                extra.push((self.bonds.a[k], self.bonds.b[k]));
            }
        }
        self.neighbor
            .build(&self.balls, &self.walls, self.settings.skin, &extra);
        self.bond_keys = extra;
        let (balls, materials, walls) = (&self.balls, &self.materials, &self.walls);
        self.contacts
            .merge(&self.neighbor.keys_bb, &mut self.spare, |a, b| {
                let (a, b) = (a as usize, b as usize);
                ball_ball_params(
                    &materials[balls.material[a] as usize],
                    balls.radius[a],
                    &materials[balls.material[b] as usize],
                    balls.radius[b],
                )
            });
        self.wall_contacts
            .merge(&self.neighbor.keys_bw, &mut self.spare, |a, w| {
                let a = a as usize;
                ball_wall_params(
                    &materials[balls.material[a] as usize],
                    balls.radius[a],
                    &materials[walls[w as usize].material as usize],
                )
            });
        self.contacts.link_bonds(&self.bonds.a, &self.bonds.b);
        if let TimeStep::Auto { safety } = self.settings.timestep {
            self.dt = safety * self.critical_timestep()?;
        }
        Ok(())
    }

    /// Per ball: `(k_tran, k_rot)` summed over its candidate contacts and intact bonds
    /// (see [`World::critical_timestep`]).
    pub(crate) fn ball_stiffness(&self) -> (Vec<f64>, Vec<f64>) {
        let n = self.balls.len();
        let mut kt = vec![0.0f64; n];
        let mut kr = vec![0.0f64; n];
        let b = &self.balls;
        for k in 0..self.contacts.len() {
            let (i, j) = (self.contacts.a[k] as usize, self.contacts.b[k] as usize);
            let p = self.contacts.rec[k].params;
            let km = p.kn.max(p.ks);
            kt[i] += km;
            kt[j] += km;
            kr[i] += p.ks * b.radius[i] * b.radius[i];
            kr[j] += p.ks * b.radius[j] * b.radius[j];
            let m = self.contacts.rec[k].bond;
            if m != NO_BOND && self.bonds.rec[m as usize].intact {
                let br = &self.bonds.rec[m as usize];
                let (r, kn, ks) = (br.radius, br.kn, br.ks);
                let a = parallel_bond::area(r);
                let kt_bond = kn.max(ks) * a;
                let kr_bond = (ks * parallel_bond::polar(r)).max(kn * parallel_bond::inertia(r));
                kt[i] += kt_bond;
                kt[j] += kt_bond;
                kr[i] += kr_bond + ks * a * b.radius[i] * b.radius[i];
                kr[j] += kr_bond + ks * a * b.radius[j] * b.radius[j];
            }
        }
        for k in 0..self.wall_contacts.len() {
            let i = self.wall_contacts.a[k] as usize;
            let p = self.wall_contacts.rec[k].params;
            kt[i] += p.kn.max(p.ks);
            kr[i] += p.ks * b.radius[i] * b.radius[i];
        }
        (kt, kr)
    }

    /// Per clump: `(k_tran, k_rot, clump)` from its pebbles' stiffnesses `kt`, `kr`
    /// (from [`World::ball_stiffness`], a contactless pebble already given its
    /// self-contact): `k_tran = Σ k_t,p`, `k_rot = Σ (k_r,p + k_t,p |x_p − x_G|²)`.
    pub(crate) fn clump_stiffness<'a>(
        &'a self,
        kt: &'a [f64],
        kr: &'a [f64],
    ) -> impl Iterator<Item = (f64, f64, &'a crate::dem::world::clump::Clump)> + 'a {
        self.clumps.iter().map(move |c| {
            let (mut t, mut r) = (0.0, 0.0);
            for &p in &c.pebbles {
                let p = p as usize;
                let lever = (self.balls.pos[p] - c.pos).length_squared();
                t += kt[p];
                r += kr[p] + kt[p] * lever;
            }
            (t, r, c)
        })
    }

    /// PFC's critical step estimate: the minimum over free balls of `sqrt(m/k_tran)`
    /// and `sqrt(I/k_rot)`, where `k_tran` sums `max(k_n, k_s)` over the ball's
    /// candidate contacts (plus `max(k̄_n, k̄_s) Ā` for a bond) and `k_rot` sums `k_s ℓ²`
    /// (lever arm ℓ = R; a bond adds `max(k̄_s J̄, k̄_n Ī) + k̄_s Ā ℓ²`). Masses are the
    /// inertial (possibly density-scaled) ones. A clump uses its mass, its smallest
    /// principal moment and its pebbles' summed stiffnesses ([`World::clump_stiffness`]).
    /// A ball with no
    /// candidate contact is given one contact with a ball like itself, so that a
    /// system in free flight gets the step it will need on impact.
    pub fn critical_timestep(&self) -> Result<f64> {
        let n = self.balls.len();
        let (mut kt, mut kr) = self.ball_stiffness();
        let b = &self.balls;
        let mut dt = f64::INFINITY;
        for i in 0..n {
            if b.fixity[i].0 == 0b11_1111 {
                continue;
            }
            if kt[i] == 0.0 {
                let m = &self.materials[b.material[i] as usize];
                let p = ball_ball_params(m, b.radius[i], m, b.radius[i]);
                kt[i] = p.kn.max(p.ks);
                kr[i] = p.ks * b.radius[i] * b.radius[i];
            }
            if b.body[i] != NO_BODY {
                continue;
            }
            let scale = b.mass_scale[i];
            if kt[i] > 0.0 {
                dt = dt.min(libm::sqrt(b.mass[i] * scale / kt[i]));
            }
            if kr[i] > 0.0 {
                dt = dt.min(libm::sqrt(b.inertia[i] * scale / kr[i]));
            }
        }
        for (kt_c, kr_c, c) in self.clump_stiffness(&kt, &kr) {
            let s = c.mass_scale;
            dt = dt.min(libm::sqrt(c.mass * s / kt_c));
            dt = dt.min(libm::sqrt(c.moments.min_element() * s / kr_c));
        }
        if !dt.is_finite() || dt <= 0.0 {
            return Err(Error::Instability {
                step: self.step,
                time: self.time,
                what: "cannot choose an automatic time step: no free ball has any \
                       stiffness; set solver.dt_s"
                    .into(),
            });
        }
        Ok(dt)
    }

    /// Sum of the applied loads on ball `i` at time `t`, walking the sorted load list
    /// from `*cursor`.
    #[inline]
    pub(crate) fn loads_on(&self, i: usize, t: f64, cursor: &mut usize) -> (DVec3, DVec3) {
        let (mut f, mut m) = (DVec3::ZERO, DVec3::ZERO);
        while *cursor < self.loads.len() && (self.loads[*cursor].ball as usize) < i {
            *cursor += 1;
        }
        let mut k = *cursor;
        while k < self.loads.len() && self.loads[k].ball as usize == i {
            let l = &self.loads[k];
            let s = l.factor(t);
            f += l.force * s;
            m += l.moment * s;
            k += 1;
        }
        (f, m)
    }

    /// Sum the pebbles' contact and applied loads of every clump at time `t` into `out`.
    pub(crate) fn gather_clump_loads(&self, t: f64, out: &mut Vec<ClumpLoad>) {
        let mut cursor = 0usize;
        let no_loads = self.loads.is_empty();
        gather_loads(&self.clumps, &self.balls, out, |i| {
            if no_loads {
                (DVec3::ZERO, DVec3::ZERO)
            } else {
                self.loads_on(i, t, &mut cursor)
            }
        });
    }

    /// Step 1 of the cycle: move balls and walls, book the work of this step's forces,
    /// and stop with an error if the state is no longer finite or energy runs away.
    fn motion(&mut self) -> Result<()> {
        let mut sums = MotionSums::default();
        self.move_balls(&mut sums);
        if !self.clumps.is_empty() {
            self.move_clumps(&mut sums);
        }
        let wall = self.move_walls();
        self.book_work(wall, &sums);
        self.check_energy(sums.ke_half, sums.pe)
    }

    /// The law of motion's parameters: gravity, damping, this and the previous time
    /// step, and the time.
    #[inline]
    fn motion_params(&self) -> (DVec3, f64, f64, f64, f64) {
        (
            self.settings.gravity,
            self.settings.damping,
            self.dt,
            self.dt_prev,
            self.time,
        )
    }

    /// Move every free ball (not a pebble) by the law of motion, adding its work and
    /// energy terms to `sums`.
    #[inline]
    fn move_balls(&mut self, sums: &mut MotionSums) {
        let (g, alpha, dt, dt_prev, t) = self.motion_params();
        let mut cursor = 0usize;
        let gravity_on = g != DVec3::ZERO;
        for i in 0..self.balls.len() {
            if self.balls.body[i] != NO_BODY {
                continue;
            }
            let (lf, lm) = if self.loads.is_empty() {
                (DVec3::ZERO, DVec3::ZERO)
            } else {
                self.loads_on(i, t, &mut cursor)
            };
            let s = ball_step(&self.balls, i, lf, lm, g, alpha, dt, dt_prev);
            let b = &mut self.balls;
            b.vel[i] = s.vel;
            b.spin[i] = s.spin;
            let dx = s.vel * dt;
            b.pos[i] += dx;
            b.disp[i] += dx;
            sums.add(s.damp, s.load, s.ke_half);
            sums.fix.0 += s.fix.0;
            sums.fix.1 += s.fix.1;
            if gravity_on {
                sums.pe -= b.mass[i] * g.dot(b.pos[i]);
            }
        }
    }

    /// Move every clump as a rigid body and place its pebbles, adding its work and
    /// energy terms to `sums`.
    #[inline]
    fn move_clumps(&mut self, sums: &mut MotionSums) {
        let (g, alpha, dt, dt_prev, t) = self.motion_params();
        let gravity_on = g != DVec3::ZERO;
        let mut loads = std::mem::take(&mut self.clump_loads);
        self.gather_clump_loads(t, &mut loads);
        for (c, cl) in self.clumps.iter_mut().zip(&loads) {
            let s = c.step(cl, g, alpha, dt, dt_prev);
            c.vel = s.vel;
            c.ang_mom = s.ang_mom;
            c.spin = s.spin;
            c.orient = s.orient;
            let dx = s.vel * dt;
            c.pos += dx;
            c.disp += dx;
            place_pebbles(c, &mut self.balls);
            sums.add(s.damp, s.load, s.ke_half);
            if gravity_on {
                sums.pe -= c.mass * g.dot(c.pos);
            }
        }
        self.clump_loads = loads;
    }

    /// Move every wall (and widen every cylinder) by its velocity over the step;
    /// returns the walls' work on the balls as (lagging, leading) halves.
    #[inline]
    fn move_walls(&mut self) -> (f64, f64) {
        let dt = self.dt;
        let mut wall = (0.0, 0.0);
        for w in &mut self.walls {
            let on_balls = -w.force;
            let step = w.velocity * dt;
            wall.0 += 0.5 * on_balls.dot(w.last_step_disp);
            wall.1 += 0.5 * on_balls.dot(step);
            w.point += step;
            w.disp += step;
            w.last_step_disp = step;
            if let WallShape::Cylinder {
                radius,
                radial_velocity,
            } = &mut w.shape
            {
                // The surface moves outward by dR at every contact: work −F_n dR.
                let dr = *radial_velocity * dt;
                wall.0 -= 0.5 * w.normal_force * w.last_step_dr;
                wall.1 -= 0.5 * w.normal_force * dr;
                *radius += dr;
                w.last_step_dr = dr;
            }
        }
        wall
    }

    /// Book the step's work into the ledger: the lagging halves with the leads kept
    /// from the previous step, the leading halves kept for the next.
    #[inline]
    fn book_work(&mut self, wall: (f64, f64), sums: &MotionSums) {
        let (load, fix, damp) = (sums.load, sums.fix, sums.damp);
        let l = &mut self.ledger;
        let inc_w = l.lead_walls + wall.0;
        let inc_l = l.lead_loads + load.0;
        let inc_f = l.lead_fixity + fix.0;
        l.work_walls += inc_w;
        l.work_loads += inc_l;
        l.work_fixity += inc_f;
        l.damping_work += l.lead_damping + damp.0;
        l.lead_walls = wall.1;
        l.lead_loads = load.1;
        l.lead_fixity = fix.1;
        l.lead_damping = damp.1;
        l.supplied += inc_w.abs() + inc_l.abs() + inc_f.abs();
    }

    /// The error if the half-step kinetic energy `ke_half` is not finite or exceeds
    /// the runaway factor times the energy available (`pe`: the gravity potential).
    fn check_energy(&self, ke_half: f64, pe: f64) -> Result<()> {
        let gravity_on = self.settings.gravity != DVec3::ZERO;
        let l = &self.ledger;
        if !ke_half.is_finite() {
            let b = &self.balls;
            let bad = (0..b.len())
                .find(|&i| !(b.vel[i].is_finite() && b.spin[i].is_finite()))
                .map(|i| b.id[i]);
            return Err(Error::Instability {
                step: self.step,
                time: self.time,
                what: match bad {
                    Some(id) => {
                        format!("velocity of ball {id} is not finite; reduce the time step")
                    }
                    None => "kinetic energy is not finite".into(),
                },
            });
        }
        let available = l.initial_total.abs()
            + l.supplied
            + l.lead_walls.abs()
            + l.lead_loads.abs()
            + l.lead_fixity.abs()
            + if gravity_on {
                (pe - l.initial_gravity).abs()
            } else {
                0.0
            };
        if ke_half > 0.0 && ke_half > self.settings.runaway_factor * available {
            return Err(Error::Instability {
                step: self.step,
                time: self.time,
                what: format!(
                    "kinetic energy {ke_half:e} J exceeds {} times the energy supplied \
                     so far ({available:e} J): the time step is too large or a ball \
                     has passed through a wall",
                    self.settings.runaway_factor
                ),
            });
        }
        Ok(())
    }

    /// Step 3 of the cycle: contact forces from the current positions and the
    /// relative motion of the step just taken (`dt_incr`, 0 for the initial state).
    ///
    /// The passes run in this order and accumulate in this order (bitwise
    /// determinism): ball-ball pairs with their bonds, then ball-wall pairs; one slip
    /// sum runs through both.
    pub(crate) fn forces(&mut self, dt_incr: f64) {
        self.clear_forces();
        let mut slip = 0.0;
        let mut released = 0.0;
        self.ball_ball_forces(dt_incr, &mut slip, &mut released);
        self.ball_wall_forces(dt_incr, &mut slip);
        self.ledger.slip_dissipation += slip;
        self.ledger.bond_break_release += released;
    }

    /// Zero the balls' forces, moments and force magnitudes and the walls' loads.
    #[inline]
    fn clear_forces(&mut self) {
        let b = &mut self.balls;
        b.force.iter_mut().for_each(|f| *f = DVec3::ZERO);
        b.moment.iter_mut().for_each(|m| *m = DVec3::ZERO);
        for w in &mut self.walls {
            w.force = DVec3::ZERO;
            w.normal_force = 0.0;
        }
        b.force_mag.iter_mut().for_each(|f| *f = 0.0);
    }

    /// The ball-ball pass: every candidate pair in key order ([`pair_force`]).
    #[inline]
    fn ball_ball_forces(&mut self, dt_incr: f64, slip: &mut f64, released: &mut f64) {
        let stamp = CrackStamp {
            step: self.step,
            time: self.time,
            psc_time: self.psc_time,
        };
        let rm = &mut self.return_map;
        let mut pass = PairPass {
            hold: self.hold_bonds,
            rm: rm.on.then_some(&mut rm.bb),
            b: &mut self.balls,
            c: &mut self.contacts,
            bonds: &mut self.bonds,
            cracks: &mut self.cracks,
            stamp,
            dt_incr,
        };
        for k in 0..pass.c.a.len() {
            pass.pair_force(k, slip, released);
        }
    }

    /// The ball-wall pass: every candidate ball-wall pair in key order, through the
    /// linear law; the force on the ball is booked against the wall.
    #[inline]
    fn ball_wall_forces(&mut self, dt_incr: f64, slip: &mut f64) {
        let rm = &mut self.return_map;
        let b = &mut self.balls;
        let c = &mut self.wall_contacts;
        for k in 0..c.a.len() {
            let (i, wi) = (c.a[k] as usize, c.b[k] as usize);
            let w = &mut self.walls[wi];
            let (x, r) = (b.pos[i], b.radius[i]);
            let (n, h) = w.geometry(x);
            let overlap = r - h;
            if overlap <= 0.0 {
                if c.rec[k].active {
                    c.deactivate(k);
                }
                if rm.on {
                    rm.bw[k] = [DVec3::ZERO; 2];
                }
                continue;
            }
            let xc = x - n * (r - 0.5 * overlap);
            let spin = b.spin[i];
            let v_rel = b.vel[i] + spin.cross(xc - x) - w.surface_velocity(n);
            let du = v_rel * dt_incr;
            let dus = du - n * du.dot(n);
            let twist = 0.5 * spin.dot(n) * dt_incr;
            let (f, d) = if rm.on {
                wall_return_map(c, k, overlap, n, dus, twist, &mut rm.bw[k])
            } else {
                c.update_linear(k, overlap, overlap, n, dus, twist)
            };
            *slip += d;
            b.force[i] += f;
            b.force_mag[i] += f.length();
            b.moment[i] += (xc - x).cross(f);
            w.force -= f;
            w.normal_force += f.dot(n);
        }
    }

    /// The energy ledger at the current state (after the force step of the current
    /// time): kinetic energy from the half-step velocities either side of now.
    pub fn energy(&self) -> EnergyReport {
        let (g, alpha, dt, dt_prev, t) = (
            self.settings.gravity,
            self.settings.damping,
            self.dt,
            self.dt_prev,
            self.time,
        );
        let mut r = EnergyReport::default();
        let mut cursor = 0usize;
        let mut damp_pending = 0.0;
        let mut load_pending = 0.0;
        let mut fix_pending = 0.0;
        for i in 0..self.balls.len() {
            if self.balls.body[i] != NO_BODY {
                continue;
            }
            let (lf, lm) = if self.loads.is_empty() {
                (DVec3::ZERO, DVec3::ZERO)
            } else {
                self.loads_on(i, t, &mut cursor)
            };
            let s = ball_step(&self.balls, i, lf, lm, g, alpha, dt, dt_prev);
            r.kinetic_translational += s.ke_trans;
            r.kinetic_rotational += s.ke_rot;
            damp_pending += s.damp.0;
            load_pending += s.load.0;
            fix_pending += s.fix.0;
            r.gravity_potential -= self.balls.mass[i] * g.dot(self.balls.pos[i]);
        }
        if !self.clumps.is_empty() {
            let mut loads = Vec::new();
            self.gather_clump_loads(t, &mut loads);
            for (c, load) in self.clumps.iter().zip(&loads) {
                let s = c.step(load, g, alpha, dt, dt_prev);
                r.kinetic_translational += s.ke_trans;
                r.kinetic_rotational += s.ke_rot;
                damp_pending += s.damp.0;
                load_pending += s.load.0;
                r.gravity_potential -= c.mass * g.dot(c.pos);
            }
        }
        for list in [&self.contacts, &self.wall_contacts] {
            for k in 0..list.len() {
                if list.rec[k].active {
                    r.strain_contact +=
                        strain_energy(&list.rec[k].params, list.rec[k].fn_, list.rec[k].fs);
                }
            }
        }
        for br in self.bonds.rec.iter().filter(|br| br.intact) {
            r.strain_bond += parallel_bond::strain_energy(&br.force, br.kn, br.ks, br.radius);
        }
        let wall_pending: f64 = self
            .walls
            .iter()
            .map(|w| 0.5 * ((-w.force).dot(w.last_step_disp) - w.normal_force * w.last_step_dr))
            .sum();
        let l = &self.ledger;
        r.work_walls = l.work_walls + l.lead_walls + wall_pending;
        r.work_loads = l.work_loads + l.lead_loads + load_pending;
        r.work_fixity = l.work_fixity + l.lead_fixity + fix_pending;
        r.damping_dissipation = -(l.damping_work + l.lead_damping + damp_pending);
        r.slip_dissipation = l.slip_dissipation;
        r.bond_break_release = l.bond_break_release;
        r.corrosion_release = l.corrosion_release;
        r.finish(l.initial_total);
        r
    }
}

/// Per-step sums of the law of motion over balls and clumps: the (lagging, leading)
/// halves of the damping, load and fixity work, the half-step kinetic energy and the
/// gravity potential.
#[derive(Default)]
struct MotionSums {
    damp: (f64, f64),
    load: (f64, f64),
    fix: (f64, f64),
    ke_half: f64,
    pe: f64,
}

impl MotionSums {
    /// Add one body's damping and load work halves and half-step kinetic energy.
    #[inline]
    fn add(&mut self, damp: (f64, f64), load: (f64, f64), ke_half: f64) {
        self.damp.0 += damp.0;
        self.damp.1 += damp.1;
        self.load.0 += load.0;
        self.load.1 += load.1;
        self.ke_half += ke_half;
    }
}

/// When a bond that breaks in the force step broke: the world's clocks at the step.
#[derive(Clone, Copy)]
struct CrackStamp {
    step: u64,
    time: f64,
    psc_time: f64,
}

/// What the ball-ball pass works on: the balls, their contact list and bonds, and the
/// crack log.
struct PairPass<'a> {
    /// Bonds are not tested for failure (the implicit solve's iterates).
    hold: bool,
    /// The return-mapping state of the pairs, by index, while the implicit solve's
    /// iterates run ([`crate::dem::world::ReturnMap`]).
    rm: Option<&'a mut Vec<[DVec3; 2]>>,
    b: &'a mut Balls,
    c: &'a mut ContactList,
    bonds: &'a mut BondList,
    cracks: &'a mut Vec<Crack>,
    stamp: CrackStamp,
    dt_incr: f64,
}

/// The relative motion of a touching (or bonded) ball-ball pair over the step.
#[derive(Clone, Copy)]
struct PairMotion {
    /// Unit normal, A to B.
    n: DVec3,
    /// Contact point.
    xc: DVec3,
    /// Relative displacement of B's contact point against A's.
    du: DVec3,
    /// Its normal part `du·n`.
    dun: f64,
    /// Its shear part `du − n (du·n)`.
    dus: DVec3,
    /// Half the summed spins about `n`, times the step.
    twist: f64,
}

/// What a bond did in the force step.
enum BondOutcome {
    /// It holds and carries this force and moment on B.
    Carries(DVec3, DVec3),
    /// It broke in `mode`, releasing `energy`; its radius was `radius`.
    Broke {
        mode: FailureMode,
        energy: f64,
        radius: f64,
    },
}

impl PairPass<'_> {
    /// Pair `k`: the linear contact and, if bonded, the parallel bond beside it, their
    /// force and moment added to both balls (B then A); a bond that fails is logged as
    /// a crack and its released energy added to `released`.
    #[inline]
    fn pair_force(&mut self, k: usize, slip: &mut f64, released: &mut f64) {
        let (b, c) = (&mut *self.b, &mut *self.c);
        let (i, j) = (c.a[k] as usize, c.b[k] as usize);
        let (xi, xj) = (b.pos[i], b.pos[j]);
        let (ri, rj) = (b.radius[i], b.radius[j]);
        let d = xj - xi;
        let sum_r = ri + rj;
        let d2 = d.length_squared();
        let bk = c.rec[k].bond;
        let (bonded, linear_ref) = if bk != NO_BOND {
            let br = &self.bonds.rec[bk as usize];
            (br.intact, br.linear_ref)
        } else {
            (false, 0.0)
        };
        if !bonded && d2 >= sum_r * sum_r {
            if c.rec[k].active {
                c.deactivate(k);
            }
            if let Some(rm) = self.rm.as_deref_mut() {
                rm[k] = [DVec3::ZERO; 2];
            }
            return;
        }
        let dist = libm::sqrt(d2);
        let n = if dist > 0.0 { d / dist } else { DVec3::Z };
        let overlap = sum_r - dist;
        let xc = xi + n * (ri - 0.5 * overlap);
        let (wi, wj) = (b.spin[i], b.spin[j]);
        let v_rel = (b.vel[j] + wj.cross(xc - xj)) - (b.vel[i] + wi.cross(xc - xi));
        let du = v_rel * self.dt_incr;
        let dun = du.dot(n);
        let m = PairMotion {
            n,
            xc,
            du,
            dun,
            dus: du - n * dun,
            twist: 0.5 * (wi + wj).dot(n) * self.dt_incr,
        };
        let rm = self.rm.as_deref_mut().map(|v| &mut v[k]);
        let (mut f, lin_rot) = linear_part(c, k, overlap, overlap - linear_ref, &m, slip, rm);
        let mut m_pure = DVec3::ZERO;
        if bonded {
            let br = &mut self.bonds.rec[bk as usize];
            match bond_part(br, lin_rot, &m, (wj - wi) * self.dt_incr, self.hold) {
                BondOutcome::Carries(fb, mb) => {
                    f += fb;
                    m_pure = mb;
                }
                BondOutcome::Broke {
                    mode,
                    energy,
                    radius,
                } => {
                    *released += energy;
                    self.log_crack(i, j, &m, mode, radius, energy);
                }
            }
        }
        let b = &mut *self.b;
        let fl = f.length();
        b.force_mag[i] += fl;
        b.force_mag[j] += fl;
        b.force[j] += f;
        b.force[i] -= f;
        b.moment[j] += (xc - xj).cross(f) + m_pure;
        b.moment[i] -= (xc - xi).cross(f) + m_pure;
    }

    /// Log the break of the bond between balls `i` and `j`.
    #[inline]
    fn log_crack(
        &mut self,
        i: usize,
        j: usize,
        m: &PairMotion,
        mode: FailureMode,
        bond_radius: f64,
        energy: f64,
    ) {
        self.cracks.push(Crack {
            step: self.stamp.step,
            time: self.stamp.time,
            psc_time: self.stamp.psc_time,
            id_a: self.b.id[i],
            id_b: self.b.id[j],
            mode,
            position: m.xc,
            normal: m.n,
            bond_radius,
            energy,
        });
    }
}

/// The linear contact of pair `k` at geometric `overlap` (the law sees `lin_overlap`,
/// the overlap less the bond's reference): its force on B, with the step's slip added
/// to `slip`; a pair that no longer overlaps is deactivated (zero force).
///
/// Also returns the rotation of the stored linear shear force, `(n_old, rotation)`,
/// kept for the bond: once a bonded pair has been in contact for a step, its linear
/// contact and its bond were stored against the same normal, and one rotation serves
/// both (bitwise the same as building it twice). A rotation is built only for a
/// non-zero stored vector (`apply` leaves a zero one as it is) and not at all for
/// `k_s = 0` (the law ignores it).
#[inline]
fn linear_part(
    c: &mut ContactList,
    k: usize,
    overlap: f64,
    lin_overlap: f64,
    m: &PairMotion,
    slip: &mut f64,
    rm: Option<&mut [DVec3; 2]>,
) -> (DVec3, Option<(DVec3, PlaneRotation)>) {
    if let Some(rm) = rm {
        return linear_part_return_map(c, k, overlap, lin_overlap, m, slip, rm);
    }
    let mut f = DVec3::ZERO;
    let mut lin_rot: Option<(DVec3, PlaneRotation)> = None;
    if lin_overlap > 0.0 {
        let fs_rot = if !c.rec[k].active || c.rec[k].params.ks == 0.0 {
            DVec3::ZERO
        } else if c.rec[k].fs.length_squared() == 0.0 {
            c.rec[k].fs
        } else {
            let n_old = c.rec[k].normal;
            let rot = PlaneRotation::new(n_old, m.n, m.twist);
            lin_rot = Some((n_old, rot));
            rot.apply(c.rec[k].fs)
        };
        let (fl, d) = c.update_linear_rotated(k, overlap, lin_overlap, m.n, m.dus, fs_rot);
        *slip += d;
        f = fl;
    } else if c.rec[k].active {
        c.deactivate(k);
    }
    (f, lin_rot)
}

/// [`linear_part`] in the implicit solve's iterates: the linear contact as a return
/// mapping from the solve's start ([`crate::laws::linear::linear_force_return_map`];
/// `rm` the pair's start force and trial, turned with its stored shear force). The slip
/// booked is the change of the pair's dissipation since the start
/// ([`crate::laws::linear::return_map_dissipation`]), so the solve books the
/// dissipation of its whole step, however its iterates went.
#[inline]
fn linear_part_return_map(
    c: &mut ContactList,
    k: usize,
    overlap: f64,
    lin_overlap: f64,
    m: &PairMotion,
    slip: &mut f64,
    rm: &mut [DVec3; 2],
) -> (DVec3, Option<(DVec3, PlaneRotation)>) {
    let r = &c.rec[k];
    if lin_overlap <= 0.0 {
        if r.active {
            c.deactivate(k);
        }
        *rm = [DVec3::ZERO; 2];
        return (DVec3::ZERO, None);
    }
    let ks = r.params.ks;
    let mut lin_rot: Option<(DVec3, PlaneRotation)> = None;
    let (fs_rot, start, trial) = if !r.active || ks == 0.0 {
        (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO)
    } else {
        let n_old = r.normal;
        let rot = PlaneRotation::new(n_old, m.n, m.twist);
        lin_rot = Some((n_old, rot));
        (rot.apply(r.fs), rot.apply(rm[0]), rot.apply(rm[1]))
    };
    let before = if ks == 0.0 {
        0.0
    } else {
        return_map_dissipation(ks, start, trial, fs_rot)
    };
    let (out, trial) = linear_force_return_map(&r.params, lin_overlap, m.dus, trial, start);
    *slip += out.slip_dissipation - before;
    *rm = [start, trial];
    (c.store(k, overlap, m.n, &out), lin_rot)
}

/// A ball-wall contact in the implicit solve's iterates (as [`linear_part_return_map`]):
/// its force on the ball and the change of its dissipation since the solve's start.
#[inline]
fn wall_return_map(
    c: &mut ContactList,
    k: usize,
    overlap: f64,
    n: DVec3,
    dus: DVec3,
    twist: f64,
    rm: &mut [DVec3; 2],
) -> (DVec3, f64) {
    let m = PairMotion {
        n,
        xc: DVec3::ZERO,
        du: dus,
        dun: 0.0,
        dus,
        twist,
    };
    let mut slip = 0.0;
    let (f, _) = linear_part_return_map(c, k, overlap, overlap, &m, &mut slip, rm);
    (f, slip)
}

/// Advance the intact bond `br` by the pair's motion `m` and relative rotation `dth`
/// (reusing the linear contact's rotation `lin_rot` when it was built against the
/// bond's stored normal) and test it for failure. A bond that fails is marked broken
/// and carries nothing.
#[inline]
fn bond_part(
    br: &mut BondRec,
    lin_rot: Option<(DVec3, PlaneRotation)>,
    m: &PairMotion,
    dth: DVec3,
    hold: bool,
) -> BondOutcome {
    let n = m.n;
    let r = br.radius;
    let n_old = br.normal;
    let bf = &mut br.force;
    if bf.fs.length_squared() != 0.0 || bf.mb.length_squared() != 0.0 {
        let rot = match lin_rot {
            Some((n_lin, rot)) if same_bits(n_lin, n_old) => rot,
            _ => PlaneRotation::new(n_old, n, m.twist),
        };
        bf.fs = rot.apply(bf.fs);
        bf.mb = rot.apply(bf.mb);
    }
    let dtt = dth.dot(n);
    let inc = Increment {
        dun: m.dun,
        dus: m.dus,
        dtt,
        dtb: dth - n * dtt,
    };
    let prev = *bf;
    parallel_bond::update(bf, br.kn, br.ks, r, &inc);
    br.normal = n;
    let bf = br.force;
    let failed = if hold {
        None
    } else {
        parallel_bond::failure(&bf, r, br.sigma_c, br.cohesion, br.tan_phi)
    };
    if let Some(mode) = failed {
        // The broken bond exerts nothing at the end of this step, so the kinetic
        // energy saw only the first half of its work this step (trapezoid with the
        // previous force): what it releases is its energy before the step less that
        // half.
        let work_half =
            0.5 * ((n * prev.fn_ + prev.fs).dot(m.du) + (n * prev.mt + prev.mb).dot(dth));
        let energy = parallel_bond::strain_energy(&prev, br.kn, br.ks, r) - work_half;
        br.intact = false;
        br.force = Default::default();
        BondOutcome::Broke {
            mode,
            energy,
            radius: r,
        }
    } else {
        BondOutcome::Carries(n * bf.fn_ + bf.fs, n * bf.mt + bf.mb)
    }
}
