//! Wall servo state: which wall, the target force, the gain and its refresh counter,
//! as plain data the world holds (and a checkpoint keeps). The control law that drives
//! the wall is [`crate::dem::servo`] (Itasca FishTank servo,
//! `shared/reference/pfc-psc.md` §5):
//!
//! With `F` the compressive force the balls exert on the wall (along −n) and `F*` the
//! target, the wall moves with normal speed `v = G (F − F*)` away from the balls
//! (towards them when negative), `|v| ≤ v_max`, and
//! `G = α / (Σ k_n Δt)` over the wall's active contacts, refreshed every `refresh`
//! steps (α = 0.5: the wall closes half the force error per step at the current
//! stiffness). With no contact on the wall it moves towards the balls at `v_max`.

use serde::{Deserialize, Serialize};

/// A force servo on one wall.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Servo {
    /// Wall index.
    pub wall: u32,
    /// Target compressive force on the wall, N.
    pub target_force: f64,
    /// Gain factor α.
    pub alpha: f64,
    /// Speed limit, m/s.
    pub v_max: f64,
    /// Steps between gain refreshes.
    pub refresh: u32,
    /// Current gain, m/(N s).
    pub gain: f64,
    /// Steps since the last refresh.
    pub counter: u32,
    /// Σ k_n of the wall's contacts at the last refresh, N/m.
    pub stiffness: f64,
}

impl Servo {
    /// A servo on wall index `wall` holding `target_force` N.
    pub fn new(wall: u32, target_force: f64, v_max: f64) -> Self {
        Servo {
            wall,
            target_force,
            alpha: 0.5,
            v_max,
            refresh: 25,
            gain: 0.0,
            counter: 0,
            stiffness: 0.0,
        }
    }
}
