//! Walls: infinite planes that push balls towards their normal side, and cylinders
//! that hold balls inside.
//!
//! Plane: a ball touches wall `w` when its centre is less than its radius in front of
//! the plane, gap `g = (x − p)·n − R < 0`; the contact normal (wall to ball) is `n`.
//!
//! Cylinder (a vessel's inner surface, computed analytically rather than as PFC's
//! polygon of facets): axis through `p` along unit `a`, radius `R_c`. With
//! `d = x − p`, radial part `ρ⃗ = d − (d·a) a`, `ρ = |ρ⃗|`: gap `g = R_c − ρ − R`, and
//! the contact normal (wall to ball) is `−ρ⃗/ρ`, pointing at the axis.
//!
//! Walls translate at their velocity (moving platens) and do not rotate; a cylinder's
//! radius also changes at its radial velocity.

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// The shape of a wall.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub enum WallShape {
    /// An infinite plane through `point` with unit `normal` towards the balls.
    #[default]
    Plane,
    /// The inner surface of an infinite cylinder with axis through `point` along unit
    /// `normal`.
    Cylinder {
        /// Radius, m.
        radius: f64,
        /// Rate of change of the radius, m/s (positive opens).
        radial_velocity: f64,
    },
}

/// A wall.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Wall {
    /// User id.
    pub id: u64,
    /// Shape (plane unless stated).
    #[serde(default)]
    pub shape: WallShape,
    /// A point of the plane (a point of the axis for a cylinder), m.
    pub point: DVec3,
    /// Unit normal, pointing to the side where balls are (the axis for a cylinder).
    pub normal: DVec3,
    /// Velocity, m/s.
    pub velocity: DVec3,
    /// Material index.
    pub material: u32,
    /// Force exerted on the wall by the balls in the last force step, N.
    pub force: DVec3,
    /// Displacement during the last step, m (for the energy ledger).
    pub last_step_disp: DVec3,
    /// Displacement since the reference state, m.
    pub disp: DVec3,
    /// Sum of the normal contact forces the balls exert on the wall in the last force
    /// step, N (the load a servo or a pressure measurement reads).
    #[serde(default)]
    pub normal_force: f64,
    /// Change of a cylinder's radius during the last step, m (for the ledger).
    #[serde(default)]
    pub last_step_dr: f64,
}

impl Wall {
    /// Compressive force on the wall (balls pushing against its normal), N.
    pub fn compression(&self) -> f64 {
        -self.force.dot(self.normal)
    }

    /// A wall at rest with no load.
    pub fn new(id: u64, point: DVec3, normal: DVec3, velocity: DVec3, material: u32) -> Self {
        Wall {
            id,
            point,
            normal: normal.normalize(),
            velocity,
            material,
            force: DVec3::ZERO,
            last_step_disp: DVec3::ZERO,
            disp: DVec3::ZERO,
            shape: WallShape::Plane,
            normal_force: 0.0,
            last_step_dr: 0.0,
        }
    }

    /// A cylinder wall at rest: axis through `point` along `axis`, radius `radius`.
    pub fn cylinder(id: u64, point: DVec3, axis: DVec3, radius: f64, material: u32) -> Self {
        let mut w = Wall::new(id, point, axis, DVec3::ZERO, material);
        w.shape = WallShape::Cylinder {
            radius,
            radial_velocity: 0.0,
        };
        w
    }

    /// Contact geometry for a ball centred at `x`: `(n, h)` with `n` the unit normal
    /// from the wall to the ball and `h` the distance of the centre from the surface
    /// (the gap is `h − R`).
    #[inline]
    pub fn geometry(&self, x: DVec3) -> (DVec3, f64) {
        match self.shape {
            WallShape::Plane => (self.normal, (x - self.point).dot(self.normal)),
            WallShape::Cylinder { radius, .. } => {
                let d = x - self.point;
                let radial = d - self.normal * d.dot(self.normal);
                let rho = radial.length();
                let n = if rho > 0.0 {
                    -radial / rho
                } else {
                    self.normal.any_orthonormal_vector()
                };
                (n, radius - rho)
            }
        }
    }

    /// Velocity of the wall's surface at a contact with normal `n` (wall to ball).
    #[inline]
    pub fn surface_velocity(&self, n: DVec3) -> DVec3 {
        match self.shape {
            WallShape::Plane => self.velocity,
            WallShape::Cylinder {
                radial_velocity, ..
            } => self.velocity - n * radial_velocity,
        }
    }

    /// The scalar the neighbour search tracks to bound how far the surface has moved
    /// towards the balls: `p·n` for a plane, `R_c` for a cylinder (whose translation is
    /// tracked through `point`).
    #[inline]
    pub fn reference_measure(&self) -> f64 {
        match self.shape {
            WallShape::Plane => self.point.dot(self.normal),
            WallShape::Cylinder { radius, .. } => radius,
        }
    }

    /// Radius of a cylinder wall, `None` for a plane.
    pub fn radius(&self) -> Option<f64> {
        match self.shape {
            WallShape::Plane => None,
            WallShape::Cylinder { radius, .. } => Some(radius),
        }
    }
}
