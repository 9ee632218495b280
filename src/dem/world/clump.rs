//! Rigid clumps: sets of pebbles (balls of [`crate::dem::world::ball::Balls`] whose `body`
//! names the clump) that move as one rigid body.
//!
//! Loads on a clump (Itasca PFC *Clump Logic*; `shared/reference/pfc-psc.md` §4):
//!
//! ```text
//! F = Σ_p (F_p + F_p^applied) + m g
//! M = Σ_p [(x_p − x_G) × (F_p + F_p^applied) + M_p + M_p^applied]
//! ```
//!
//! with `F_p`, `M_p` the contact and bond forces and moments on pebble `p` (a pebble
//! feels no gravity of its own: the clump's mass `m`, from
//! [`crate::dem::world::mass::mass_properties`], carries it at the centroid `x_G`).
//!
//! Motion, per step `Δt` (leapfrog; local damping on the six degrees of freedom in
//! world components, as for balls, see [`crate::dem::motion`]):
//!
//! ```text
//! v^{t+½}  = v^{t−½} + (F + F_d)/m Δt,            F_d,c = −α |F_c| sign(v_c^{t−½})
//! L^{t+½}  = L^{t−½} + (M + M_d) Δt,              M_d,c = −α |M_c| sign(ω_c^{t−½})
//! ω(q, L)  = R(q) diag(1/I₁, 1/I₂, 1/I₃) R(q)ᵀ L   (I_k principal moments)
//! q^{t+½}* = exp(½ Δt/2 ω(q^t, L^{t+½})) ⊗ q^t    (predictor)
//! ω^{t+½}  = ω(q^{t+½}*, L^{t+½})
//! q^{t+1}  = exp(½ Δt ω^{t+½}) ⊗ q^t, renormalised
//! x_p      = x_G + R(q) p_p,   v_p = v + ω × (x_p − x_G),   ω_p = ω
//! ```
//!
//! The angular-momentum form integrates Euler's equations
//! `I₁ω̇₁ − (I₂ − I₃)ω₂ω₃ = M₁` (cyclic) without writing them out: in the world frame
//! `L̇ = M` is exact, and the gyroscopic terms come from the rotating inertia tensor.
//! Without torque `L` is conserved exactly and `q` follows a midpoint rule (second
//! order), so the precession of a symmetric top and the energy of an asymmetric body
//! are kept to `O(Δt²)` (oracle 2 of issue 4, `tests/clump02_rigid_body.rs`).
//! Energy bookkeeping is the balls' one: kinetic `½ m v⁻·v⁺ + ½ ω⁻·L⁺`, every work
//! channel the trapezoid over each step.
//!
//! Clumps have no fixity (the paper fixes none); under density scaling a clump has
//! one inertial mass scale for its mass and its moments.

use crate::dem::world::ball::{Balls, NO_BODY};
use glam::{DMat3, DQuat, DVec3};
use serde::{Deserialize, Serialize};

/// A rigid clump.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Clump {
    /// User id.
    pub id: u64,
    /// Ball indices of the pebbles, ascending.
    pub pebbles: Vec<u32>,
    /// Pebble centres in the body (principal) frame, m.
    pub local: Vec<DVec3>,
    /// Centroid, m.
    pub pos: DVec3,
    /// Velocity of the centroid at `t − ½Δt`, m/s.
    pub vel: DVec3,
    /// Angular momentum about the centroid at `t − ½Δt`, world frame, kg m²/s.
    pub ang_mom: DVec3,
    /// Angular velocity at `t − ½Δt`, world frame, rad/s.
    pub spin: DVec3,
    /// Orientation: rotation from the body frame to the world frame.
    pub orient: DQuat,
    /// Mass, kg.
    pub mass: f64,
    /// Principal moments of inertia about the centroid, kg m².
    pub moments: DVec3,
    /// Inertial mass scale (density scaling), 1 by default.
    pub mass_scale: f64,
    /// Displacement of the centroid since the reference state, m.
    pub disp: DVec3,
}

/// Totals of the pebbles' loads on one clump for one motion step.
#[derive(Clone, Copy, Debug, Default)]
pub struct ClumpLoad {
    /// Contact and bond force, N.
    pub force: DVec3,
    /// Contact and bond moment about the centroid, N m.
    pub moment: DVec3,
    /// Applied force, N.
    pub applied_force: DVec3,
    /// Applied moment about the centroid, N m.
    pub applied_moment: DVec3,
    /// Sum of the pebbles' contact-force magnitudes, N.
    pub force_mag: f64,
}

/// The outcome of one clump's motion step, before it is committed.
#[derive(Clone, Copy, Debug, Default)]
pub struct ClumpStep {
    /// Velocity at `t + ½Δt`.
    pub vel: DVec3,
    /// Angular momentum at `t + ½Δt`.
    pub ang_mom: DVec3,
    /// Angular velocity at `t + ½Δt`.
    pub spin: DVec3,
    /// Orientation at `t + Δt`.
    pub orient: DQuat,
    /// `½ m v⁻·v⁺`.
    pub ke_trans: f64,
    /// `½ ω⁻·L⁺`.
    pub ke_rot: f64,
    /// Kinetic energy at `t + ½Δt`, for the runaway check.
    pub ke_half: f64,
    /// Damping work, before-half and after-half.
    pub damp: (f64, f64),
    /// Applied-load work, before-half and after-half.
    pub load: (f64, f64),
}

impl Clump {
    /// A clump at rest from its pebbles' world positions and its mass properties:
    /// `mass`, `centroid`, principal `moments` about it and `orient`, the rotation whose
    /// columns are the principal axes (the body frame is the principal frame).
    pub fn new(
        id: u64,
        pebbles: Vec<u32>,
        positions: &[DVec3],
        mass: f64,
        centroid: DVec3,
        moments: DVec3,
        orient: DQuat,
    ) -> Self {
        let inv = orient.inverse();
        let local = positions.iter().map(|x| inv * (*x - centroid)).collect();
        Clump {
            id,
            pebbles,
            local,
            pos: centroid,
            vel: DVec3::ZERO,
            ang_mom: DVec3::ZERO,
            spin: DVec3::ZERO,
            orient,
            mass,
            moments,
            mass_scale: 1.0,
            disp: DVec3::ZERO,
        }
    }

    /// Angular velocity for angular momentum `l` at orientation `q` (inertial moments).
    #[inline]
    pub fn omega(&self, q: DQuat, l: DVec3) -> DVec3 {
        let body = q.inverse() * l;
        q * (body / (self.moments * self.mass_scale))
    }

    /// Set the angular velocity (world frame) at `t − ½Δt`, and the momentum to match.
    pub fn set_spin(&mut self, w: DVec3) {
        let body = self.orient.inverse() * w;
        self.ang_mom = self.orient * (body * self.moments * self.mass_scale);
        self.spin = w;
    }

    /// Rotational kinetic energy `½ ω·L` of the stored half-step state.
    pub fn rotational_energy(&self) -> f64 {
        0.5 * self.spin.dot(self.ang_mom)
    }

    /// World-frame inertia tensor about the centroid (physical moments).
    pub fn inertia_world(&self) -> DMat3 {
        let r = DMat3::from_quat(self.orient);
        r * DMat3::from_diagonal(self.moments) * r.transpose()
    }

    /// Compute this clump's motion step under `load`, gravity `g`, damping `alpha`.
    pub fn step(&self, load: &ClumpLoad, g: DVec3, alpha: f64, dt: f64, dt_prev: f64) -> ClumpStep {
        let m = self.mass * self.mass_scale;
        let f = load.force + load.applied_force + g * self.mass;
        let mo = load.moment + load.applied_moment;
        let (v0, w0, l0) = (self.vel, self.spin, self.ang_mom);
        let mut out = ClumpStep::default();
        let mut v1 = v0;
        let mut l1 = l0;
        let mut md_all = DVec3::ZERO;
        for c in 0..3 {
            let (v, fd) = crate::dem::motion::advance(v0[c], f[c], 1.0 / m, alpha, dt);
            v1[c] = v;
            out.damp.0 += 0.5 * fd * v0[c] * dt_prev;
            out.damp.1 += 0.5 * fd * v * dt;
            let md = if alpha > 0.0 && w0[c] != 0.0 {
                -alpha * mo[c].abs() * w0[c].signum()
            } else {
                0.0
            };
            l1[c] = l0[c] + (mo[c] + md) * dt;
            out.damp.0 += 0.5 * md * w0[c] * dt_prev;
            md_all[c] = md;
        }
        let q0 = self.orient;
        let w_pred = self.omega(q0, l1);
        let q_mid = (rotation(w_pred, 0.5 * dt) * q0).normalize();
        let w1 = self.omega(q_mid, l1);
        let q1 = (rotation(w1, dt) * q0).normalize();
        out.damp.1 += 0.5 * md_all.dot(w1) * dt;
        out.load.0 = 0.5 * (load.applied_force.dot(v0) + load.applied_moment.dot(w0)) * dt_prev;
        out.load.1 = 0.5 * (load.applied_force.dot(v1) + load.applied_moment.dot(w1)) * dt;
        out.ke_trans = 0.5 * m * v0.dot(v1);
        out.ke_rot = 0.5 * w0.dot(l1);
        out.ke_half = 0.5 * m * v1.length_squared() + 0.5 * w1.dot(l1);
        out.vel = v1;
        out.ang_mom = l1;
        out.spin = w1;
        out.orient = q1;
        out
    }
}

/// The rotation by angle `|w| dt` about `w`.
#[inline]
pub(crate) fn rotation(w: DVec3, dt: f64) -> DQuat {
    let a = w * dt;
    let angle = a.length();
    if angle > 0.0 {
        DQuat::from_axis_angle(a / angle, angle)
    } else {
        DQuat::IDENTITY
    }
}

/// Sum the pebbles' loads of every clump. `applied(i)` gives ball `i`'s applied
/// `(force, moment)`; `out` is resized to the clump count.
pub fn gather_loads(
    clumps: &[Clump],
    balls: &Balls,
    out: &mut Vec<ClumpLoad>,
    mut applied: impl FnMut(usize) -> (DVec3, DVec3),
) {
    out.clear();
    out.resize(clumps.len(), ClumpLoad::default());
    for i in 0..balls.len() {
        let c = balls.body[i];
        if c == NO_BODY {
            continue;
        }
        let (lf, lm) = applied(i);
        let cl = &clumps[c as usize];
        let r = balls.pos[i] - cl.pos;
        let o = &mut out[c as usize];
        o.force += balls.force[i];
        o.moment += r.cross(balls.force[i]) + balls.moment[i];
        o.applied_force += lf;
        o.applied_moment += r.cross(lf) + lm;
        o.force_mag += balls.force_mag[i];
    }
}

/// Move the pebbles of `clump` to its current pose and velocity, accumulating their
/// displacement.
pub fn place_pebbles(clump: &Clump, balls: &mut Balls) {
    for (k, &p) in clump.pebbles.iter().enumerate() {
        let p = p as usize;
        let r = clump.orient * clump.local[k];
        let x = clump.pos + r;
        balls.disp[p] += x - balls.pos[p];
        balls.pos[p] = x;
        balls.vel[p] = clump.vel + clump.spin.cross(r);
        balls.spin[p] = clump.spin;
    }
}
