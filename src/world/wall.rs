//! Planar walls: infinite planes that push balls towards their normal side.
//!
//! A ball touches wall `w` when its centre is less than its radius in front of the
//! plane: gap `g = (x − p)·n − R < 0`. Walls translate at their velocity (so they can act
//! as moving platens) and do not rotate.

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// A planar wall.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Wall {
    /// User id.
    pub id: u64,
    /// A point of the plane, m.
    pub point: DVec3,
    /// Unit normal, pointing to the side where balls are.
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
}

impl Wall {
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
        }
    }
}
