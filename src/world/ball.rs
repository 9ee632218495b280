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
/// user's id. Internal order is the order of creation and never changes, which makes
/// every loop over balls canonical.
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
    /// [`crate::corrosion`]); gravity acts on the physical mass.
    pub mass_scale: Vec<f64>,
    /// Rigid body (clump) index the ball is a pebble of, or [`NO_BODY`]. A pebble's
    /// motion is the clump's ([`crate::world::clump`]); pebbles of one clump never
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
}
