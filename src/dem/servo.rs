//! Wall servo: a wall driven along its normal to hold a target force
//! (Itasca FishTank servo, `shared/reference/pfc-psc.md` §5).
//!
//! With `F` the compressive force the balls exert on the wall (along −n) and `F*` the
//! target, the wall moves with normal speed `v = G (F − F*)` away from the balls
//! (towards them when negative), `|v| ≤ v_max`, and
//! `G = α / (Σ k_n Δt)` over the wall's active contacts, refreshed every `refresh`
//! steps (α = 0.5: the wall closes half the force error per step at the current
//! stiffness). With no contact on the wall it moves towards the balls at `v_max`.

use crate::dem::contacts::ContactList;
use crate::dem::world::servo::Servo;
use crate::dem::world::wall::Wall;

/// Set every servo-driven wall's velocity for the coming step, from the walls' forces
/// and their contacts' normal stiffness (`wall_contacts`) at step `dt`.
pub(crate) fn apply_servos(
    servos: &mut [Servo],
    walls: &mut [Wall],
    wall_contacts: &ContactList,
    dt: f64,
) {
    for sv in servos.iter_mut() {
        let w = sv.wall as usize;
        if sv.counter == 0 {
            let mut k = 0.0;
            let c = wall_contacts;
            for i in 0..c.len() {
                if c.rec[i].active && c.b[i] as usize == w {
                    k += c.rec[i].params.kn;
                }
            }
            sv.stiffness = k;
            sv.gain = if k > 0.0 && dt > 0.0 {
                sv.alpha / (k * dt)
            } else {
                0.0
            };
        }
        let f = walls[w].compression();
        sv.counter = (sv.counter + 1) % sv.refresh.max(1);
        let n = walls[w].normal;
        let v_away = if sv.stiffness > 0.0 {
            (sv.gain * (f - sv.target_force)).clamp(-sv.v_max, sv.v_max)
        } else {
            -sv.v_max
        };
        walls[w].velocity = -n * v_away;
    }
}
