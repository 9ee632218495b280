//! Balls as struct-of-arrays: the state the law of motion advances.

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Fixity of a ball's six degrees of freedom (bit 0..2 translation x, y, z; 3..5 rotation).
/// A fixed degree of freedom keeps its velocity (which may be non-zero, as PFC's `fix`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Fixity(pub u8);

impl Fixity {
    /// Nothing fixed.
    pub const FREE: Fixity = Fixity(0);
    /// Is translational component `c` (0..3) fixed?
    #[inline]
    pub fn translation(self, c: usize) -> bool {
        self.0 & (1 << c) != 0
    }
    /// Is rotational component `c` (0..3) fixed?
    #[inline]
    pub fn rotation(self, c: usize) -> bool {
        self.0 & (1 << (c + 3)) != 0
    }
    /// Fix a degree of freedom by its scenario name (`vx vy vz wx wy wz`).
    pub fn from_names<'a>(names: impl IntoIterator<Item = &'a str>) -> Result<Self, String> {
        let mut bits = 0u8;
        for n in names {
            let b = match n {
                "vx" => 0,
                "vy" => 1,
                "vz" => 2,
                "wx" => 3,
                "wy" => 4,
                "wz" => 5,
                other => {
                    return Err(format!(
                        "unknown degree of freedom `{other}`; accepted: vx, vy, vz, wx, wy, wz"
                    ));
                }
            };
            bits |= 1 << b;
        }
        Ok(Fixity(bits))
    }
}

/// All balls, struct-of-arrays. Index `i` is the ball's internal index; `id[i]` is the
/// user's id. Internal order is the order of creation, which makes every loop over balls
/// canonical; only [`Balls::permute`] reorders it, on a fresh table.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Balls {
    /// User ids (unique).
    pub id: Vec<u64>,
    /// Centre positions, m.
    pub pos: Vec<DVec3>,
    /// Velocities, m/s (half a step behind the positions in the leapfrog scheme).
    pub vel: Vec<DVec3>,
    /// Angular velocities, rad/s.
    pub spin: Vec<DVec3>,
    /// Radii, m.
    pub radius: Vec<f64>,
    /// Masses, kg.
    pub mass: Vec<f64>,
    /// Moments of inertia (solid sphere, 2/5 m R²), kg m².
    pub inertia: Vec<f64>,
    /// Material index into the world's material table.
    pub material: Vec<u32>,
    /// Fixity of the six degrees of freedom.
    pub fixity: Vec<Fixity>,
    /// Contact force accumulated in the last force step, N.
    pub force: Vec<DVec3>,
    /// Contact moment accumulated in the last force step, N m.
    pub moment: Vec<DVec3>,
    /// Displacement since the reference state, m.
    pub disp: Vec<DVec3>,
    /// Sum of the magnitudes of the contact forces on the ball in the last force step,
    /// N (the denominator of the equilibrium ratio).
    pub force_mag: Vec<f64>,
    /// Inertial mass scale (1 except under density scaling, see
    /// [`crate::dem::corrosion`]); gravity acts on the physical mass.
    pub mass_scale: Vec<f64>,
    /// Rigid body (clump) index the ball is a pebble of, or [`NO_BODY`]. A pebble's
    /// motion is the clump's ([`crate::dem::world::clump`]); pebbles of one clump never
    /// touch each other.
    #[serde(default)]
    pub body: Vec<u32>,
    /// Waste-rock id the ball belongs to (clump pebble or bonded-cluster ball), or
    /// [`NO_ROCK`] for matrix (cement-tailings) balls. Used by monitoring only.
    #[serde(default)]
    pub rock: Vec<u32>,
}

/// `Balls::body` of a free ball.
pub const NO_BODY: u32 = u32::MAX;
/// `Balls::rock` of a ball that is not part of a waste rock.
pub const NO_ROCK: u32 = u32::MAX;

impl Balls {
    /// Number of balls.
    pub fn len(&self) -> usize {
        self.id.len()
    }
    /// No balls?
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// Append a ball of density `density`; mass and inertia are those of a solid sphere.
    #[allow(clippy::too_many_arguments)]
    pub fn push(
        &mut self,
        id: u64,
        pos: DVec3,
        vel: DVec3,
        spin: DVec3,
        radius: f64,
        density: f64,
        material: u32,
        fixity: Fixity,
    ) {
        let mass = density * 4.0 / 3.0 * std::f64::consts::PI * radius * radius * radius;
        self.id.push(id);
        self.pos.push(pos);
        self.vel.push(vel);
        self.spin.push(spin);
        self.radius.push(radius);
        self.mass.push(mass);
        self.inertia.push(0.4 * mass * radius * radius);
        self.material.push(material);
        self.fixity.push(fixity);
        self.force.push(DVec3::ZERO);
        self.moment.push(DVec3::ZERO);
        self.disp.push(DVec3::ZERO);
        self.force_mag.push(0.0);
        self.mass_scale.push(1.0);
        self.body.push(NO_BODY);
        self.rock.push(NO_ROCK);
    }

    /// Is ball `i` a clump pebble?
    #[inline]
    pub fn is_pebble(&self, i: usize) -> bool {
        self.body[i] != NO_BODY
    }

    /// Make the current state the reference for displacements.
    pub fn reset_displacements(&mut self) {
        self.disp.iter_mut().for_each(|d| *d = DVec3::ZERO);
    }

    /// Reorder the ball table: ball `k` of the result is ball `order[k]` before (for a
    /// spatial ordering of a packing's storage, [`crate::dem::world::order`]). Every per-ball
    /// column moves together; the destructuring below stops compiling when a column is
    /// added and not moved here. Only this table moves: whatever refers to balls by index
    /// (bonds, contacts, clump pebbles, loads, servos) must be built afterwards; in a
    /// world, call [`crate::dem::world::World::reorder_balls`], which checks that and drops
    /// the contact lists. A reordered packing is the same problem in another floating-point order (bond
    /// strengths are drawn by ball id, so each pair gets the same ones; the per-ball force
    /// sums, and a clump's mass properties summed over its pebbles, run in another
    /// order): a run on it is deterministic, agrees with the run on the original order to
    /// rounding at first, and is not bitwise that run.
    ///
    /// Panics unless `order` is a permutation of `0..len()`.
    pub fn permute(&mut self, order: &[usize]) {
        let n = self.len();
        let mut seen = vec![false; n];
        assert_eq!(order.len(), n, "an order of every ball");
        for &i in order {
            assert!(i < n && !seen[i], "a permutation of 0..{n}");
            seen[i] = true;
        }
        fn take<T: Clone>(v: &mut Vec<T>, order: &[usize]) {
            // `body` and `rock` may be absent in old files (serde default): left empty.
            if !v.is_empty() {
                *v = order.iter().map(|&i| v[i].clone()).collect();
            }
        }
        let Balls {
            id,
            pos,
            vel,
            spin,
            radius,
            mass,
            inertia,
            material,
            fixity,
            force,
            moment,
            disp,
            force_mag,
            mass_scale,
            body,
            rock,
        } = self;
        take(id, order);
        take(pos, order);
        take(vel, order);
        take(spin, order);
        take(radius, order);
        take(mass, order);
        take(inertia, order);
        take(material, order);
        take(fixity, order);
        take(force, order);
        take(moment, order);
        take(disp, order);
        take(force_mag, order);
        take(mass_scale, order);
        take(body, order);
        take(rock, order);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A permutation moves every column together: the permuted table equals, column for
    /// column (compared as serialised JSON), the table built by pushing the same balls in
    /// the permuted order; and the inverse permutation restores the original bit for bit.
    #[test]
    fn permute_moves_every_column_and_its_inverse_restores_them() {
        // Ball k, with a distinct value in every column.
        let ball = |b: &mut Balls, k: usize| {
            let x = k as f64;
            b.push(
                10 + k as u64,
                DVec3::new(x, 2.0 * x, -x),
                DVec3::splat(x + 0.5),
                DVec3::new(0.0, x, 0.0),
                1.0 + x,
                2000.0 + x,
                k as u32,
                Fixity(k as u8),
            );
            let i = b.len() - 1;
            b.force[i] = DVec3::splat(3.0 * x);
            b.moment[i] = DVec3::splat(-x);
            b.disp[i] = DVec3::splat(0.1 * x);
            b.force_mag[i] = 7.0 * x;
            b.mass_scale[i] = 1.0 + 0.01 * x;
            b.body[i] = k as u32;
            b.rock[i] = 40 - k as u32;
        };
        let mut b = Balls::default();
        for k in 0..5 {
            ball(&mut b, k);
        }
        let before = serde_json::to_string(&b).unwrap();
        let order = [3usize, 0, 4, 1, 2];
        let mut expected = Balls::default();
        for &k in &order {
            ball(&mut expected, k);
        }
        b.permute(&order);
        assert_eq!(
            serde_json::to_value(&b).unwrap(),
            serde_json::to_value(&expected).unwrap()
        );
        let mut inverse = [0usize; 5];
        for (k, &i) in order.iter().enumerate() {
            inverse[i] = k;
        }
        b.permute(&inverse);
        assert_eq!(serde_json::to_string(&b).unwrap(), before);
    }

    #[test]
    #[should_panic(expected = "a permutation")]
    fn permute_refuses_a_repeated_index() {
        let mut b = Balls::default();
        for k in 0..3 {
            b.push(
                k,
                DVec3::ZERO,
                DVec3::ZERO,
                DVec3::ZERO,
                1.0,
                1.0,
                0,
                Fixity::default(),
            );
        }
        b.permute(&[0, 0, 1]);
    }
}
