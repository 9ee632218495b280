//! Wall servo: a wall driven along its normal to hold a target force
//! (Itasca FishTank servo, `shared/reference/pfc-psc.md` §5).
//!
//! With `F` the compressive force the balls exert on the wall (along −n) and `F*` the
//! target, the wall moves with normal speed `v = G (F − F*)` away from the balls
//! (towards them when negative), `|v| ≤ v_max`, and
//! `G = α / (Σ k_n Δt)` over the wall's active contacts, refreshed every `refresh`
//! steps (α = 0.5: the wall closes half the force error per step at the current
//! stiffness). With no contact on the wall it moves towards the balls at `v_max`.

use crate::world::World;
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

impl World {
    /// Compressive force on wall `w` (balls pushing against its normal), N.
    pub fn wall_compression(&self, w: usize) -> f64 {
        -self.walls[w].force.dot(self.walls[w].normal)
    }

    /// Set every servo-driven wall's velocity for the coming step.
    pub(crate) fn apply_servos(&mut self) {
        for s in 0..self.servos.len() {
            let w = self.servos[s].wall as usize;
            if self.servos[s].counter == 0 {
                let mut k = 0.0;
                let c = &self.wall_contacts;
                for i in 0..c.len() {
                    if c.active[i] && c.b[i] as usize == w {
                        k += c.params[i].kn;
                    }
                }
                let sv = &mut self.servos[s];
                sv.stiffness = k;
                sv.gain = if k > 0.0 && self.dt > 0.0 {
                    sv.alpha / (k * self.dt)
                } else {
                    0.0
                };
            }
            let f = self.wall_compression(w);
            let sv = &mut self.servos[s];
            sv.counter = (sv.counter + 1) % sv.refresh.max(1);
            let n = self.walls[w].normal;
            let v_away = if sv.stiffness > 0.0 {
                (sv.gain * (f - sv.target_force)).clamp(-sv.v_max, sv.v_max)
            } else {
                -sv.v_max
            };
            self.walls[w].velocity = -n * v_away;
        }
    }
}
