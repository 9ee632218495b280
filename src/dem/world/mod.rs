//! The simulation state: materials, balls, walls, applied loads, contacts and the
//! solver settings, all in SI units.

pub mod ball;
pub mod bond;
pub mod clump;
pub mod mass;
pub mod material;
pub mod order;
pub mod servo;
pub mod wall;

use crate::dem::contacts::ContactList;
use crate::dem::energy::Ledger;
use crate::dem::neighbor::Neighbor;
use crate::laws::parallel_bond::FailureMode;
use ball::Balls;
use bond::{BondList, BondMaterial};
use glam::DVec3;
use material::Material;
use serde::{Deserialize, Serialize};
use wall::Wall;

/// How the time step is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum TimeStep {
    /// `safety × min over bodies of sqrt(m/k_tran), sqrt(I/k_rot)` (PFC's rule),
    /// refreshed at every neighbour-list build.
    Auto {
        /// Safety factor (PFC default 0.8).
        safety: f64,
    },
    /// A fixed step, s.
    Fixed(f64),
}

/// Solver settings.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Settings {
    /// Time step rule.
    pub timestep: TimeStep,
    /// Local (non-viscous) damping coefficient α (PFC: 0.7 for bonded materials).
    pub damping: f64,
    /// Gravitational acceleration, m/s².
    pub gravity: DVec3,
    /// Verlet skin, m.
    pub skin: f64,
    /// A run stops as unstable when the kinetic energy exceeds this factor times the
    /// energy supplied so far (initial energy + |boundary work| + |gravity work|).
    pub runaway_factor: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            timestep: TimeStep::Auto { safety: 0.8 },
            damping: 0.0,
            gravity: DVec3::ZERO,
            skin: 0.0,
            runaway_factor: 10.0,
        }
    }
}

/// An external force and moment applied to one ball, constant or ramped:
/// factor 0 before `start`, rising linearly to 1 over `ramp` seconds.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Load {
    /// Ball index.
    pub ball: u32,
    /// Full force, N.
    pub force: DVec3,
    /// Full moment, N m.
    pub moment: DVec3,
    /// Start time, s.
    pub start: f64,
    /// Ramp duration, s (0: applied at once).
    pub ramp: f64,
}

impl Load {
    /// Load factor at time `t`.
    #[inline]
    pub fn factor(&self, t: f64) -> f64 {
        if t < self.start {
            0.0
        } else if self.ramp <= 0.0 {
            1.0
        } else {
            ((t - self.start) / self.ramp).min(1.0)
        }
    }
}

/// A broken bond: a crack.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Crack {
    /// Step at which the bond broke.
    pub step: u64,
    /// DEM time, s.
    pub time: f64,
    /// PSC time, s.
    pub psc_time: f64,
    /// User id of the lower-index ball.
    pub id_a: u64,
    /// User id of the other ball.
    pub id_b: u64,
    /// Tension or shear.
    pub mode: FailureMode,
    /// Contact point, m.
    pub position: DVec3,
    /// Contact normal.
    pub normal: DVec3,
    /// Bond radius at failure, m.
    pub bond_radius: f64,
    /// Strain energy the bond held when it broke, J.
    pub energy: f64,
}

/// The whole simulation state. Serialising it (see [`crate::io::input::checkpoint`]) and
/// reading it back resumes a run bit for bit.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct World {
    /// Material table.
    pub materials: Vec<Material>,
    /// Balls.
    pub balls: Balls,
    /// Rigid clumps (their pebbles are balls).
    #[serde(default)]
    pub clumps: Vec<clump::Clump>,
    /// Walls.
    pub walls: Vec<Wall>,
    /// Applied loads, sorted by ball index.
    pub loads: Vec<Load>,
    /// Settings.
    pub settings: Settings,
    /// Bond materials.
    pub bond_materials: Vec<BondMaterial>,
    /// Parallel bonds (intact and broken).
    pub bonds: BondList,
    /// Every crack so far, in order.
    pub cracks: Vec<Crack>,
    /// PSC time, s (stress-corrosion time, separate from DEM time).
    pub psc_time: f64,
    /// Wall servos.
    pub servos: Vec<servo::Servo>,
    /// Ball-ball candidate contacts.
    pub contacts: ContactList,
    /// Ball-wall candidate contacts.
    pub wall_contacts: ContactList,
    /// Neighbour-search state.
    pub neighbor: Neighbor,
    /// Energy accumulators.
    pub ledger: Ledger,
    /// DEM time, s.
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    /// Current time step, s.
    pub dt: f64,
    /// Step used for the previous position update (0 before the first), s.
    pub dt_prev: f64,
    /// Forces are consistent with the positions (set by [`World::prepare`]).
    pub initialized: bool,
    /// What the implicit equilibrium has done so far ([`crate::dem::implicit`]). Not
    /// part of the world's files (a count, not state): the PSC loop keeps it in its
    /// resumable state ([`crate::dem::corrosion::PscState::implicit`]).
    #[serde(skip)]
    pub implicit_counts: crate::dem::implicit::ImplicitCounts,
    #[serde(skip)]
    pub(crate) spare: ContactList,
    #[serde(skip)]
    pub(crate) bond_keys: Vec<(u32, u32)>,
    #[serde(skip)]
    pub(crate) clump_loads: Vec<clump::ClumpLoad>,
    #[serde(skip)]
    pub(crate) implicit: crate::dem::implicit::Workspace,
    /// While set, the force step tests no bond for failure (the implicit solve's
    /// iterates, [`crate::dem::implicit`]); never set between calls.
    #[serde(skip)]
    pub(crate) hold_bonds: bool,
    /// While on, the force step runs the linear contacts as a return mapping from the
    /// start of the implicit solve ([`crate::laws::linear::linear_force_return_map`]);
    /// off (and empty) between calls.
    #[serde(skip)]
    pub(crate) return_map: ReturnMap,
}

/// The implicit solve's return-mapping state ([`World::return_map`]): per contact of
/// the ball-ball and the ball-wall lists (by index), its shear force at the start of
/// the solve and its elastic trial, both in the plane of the contact's stored normal.
#[derive(Clone, Debug, Default)]
pub(crate) struct ReturnMap {
    pub on: bool,
    pub bb: Vec<[DVec3; 2]>,
    pub bw: Vec<[DVec3; 2]>,
}

impl ReturnMap {
    /// Start from the current shear forces (start = trial = stored force; zero for an
    /// inactive pair), and switch on.
    pub fn start(&mut self, bb: &ContactList, bw: &ContactList) {
        let init = |v: &mut Vec<[DVec3; 2]>, l: &ContactList| {
            v.clear();
            v.extend(l.rec.iter().map(|r| {
                let f = if r.active { r.fs } else { DVec3::ZERO };
                [f, f]
            }));
        };
        init(&mut self.bb, bb);
        init(&mut self.bw, bw);
        self.on = true;
    }

    /// Switch off.
    pub fn stop(&mut self) {
        self.on = false;
        self.bb.clear();
        self.bw.clear();
    }
}

impl World {
    /// An empty world with the given settings.
    pub fn new(settings: Settings) -> Self {
        World {
            materials: Vec::new(),
            balls: Balls::default(),
            clumps: Vec::new(),
            walls: Vec::new(),
            loads: Vec::new(),
            bond_materials: Vec::new(),
            bonds: BondList::default(),
            cracks: Vec::new(),
            psc_time: 0.0,
            servos: Vec::new(),
            settings,
            contacts: ContactList::default(),
            wall_contacts: ContactList::default(),
            neighbor: Neighbor::default(),
            ledger: Ledger::default(),
            time: 0.0,
            step: 0,
            dt: 0.0,
            dt_prev: 0.0,
            initialized: false,
            implicit_counts: Default::default(),
            spare: ContactList::default(),
            bond_keys: Vec::new(),
            clump_loads: Vec::new(),
            implicit: Default::default(),
            hold_bonds: false,
            return_map: ReturnMap::default(),
        }
    }

    /// Index of a material by name.
    pub fn material_index(&self, name: &str) -> Option<u32> {
        self.materials
            .iter()
            .position(|m| m.name == name)
            .map(|i| i as u32)
    }

    /// Cracks so far by mode: `(tension, shear)`.
    pub fn crack_counts(&self) -> (usize, usize) {
        let t = self
            .cracks
            .iter()
            .filter(|c| c.mode == FailureMode::Tension)
            .count();
        (t, self.cracks.len() - t)
    }

    /// Store the balls in another order: ball `k` becomes ball `order[k]` of before
    /// ([`Balls::permute`]; [`order::spatial_order`] gives the spatial one). Only balls
    /// may exist by index yet: it panics if bonds, clumps, loads or servos do. The
    /// contact lists and the neighbour lists refer to the old order, so they are
    /// dropped and rebuilt by the next [`World::prepare`].
    pub fn reorder_balls(&mut self, order: &[usize]) {
        assert!(
            self.bonds.is_empty()
                && self.clumps.is_empty()
                && self.loads.is_empty()
                && self.servos.is_empty(),
            "reorder the balls before bonds, clumps, loads and servos refer to them"
        );
        self.balls.permute(order);
        self.contacts = ContactList::default();
        self.wall_contacts = ContactList::default();
        self.spare = ContactList::default();
        self.neighbor.dirty = true;
        self.initialized = false;
    }

    /// Make existing balls `pebbles` (indices) the pebbles of a new rigid clump with
    /// the given mass properties (see [`clump::Clump::new`]); their velocities become
    /// the clump's (at rest). Returns the clump index.
    ///
    /// # Panics
    /// If a pebble is already part of a clump or out of range.
    pub fn add_clump(
        &mut self,
        id: u64,
        mut pebbles: Vec<u32>,
        mass: f64,
        centroid: DVec3,
        moments: DVec3,
        orient: glam::DQuat,
    ) -> usize {
        pebbles.sort_unstable();
        let idx = self.clumps.len();
        let pos: Vec<DVec3> = pebbles
            .iter()
            .map(|&p| {
                assert_eq!(
                    self.balls.body[p as usize],
                    ball::NO_BODY,
                    "ball {p} is already a pebble"
                );
                self.balls.body[p as usize] = idx as u32;
                self.balls.pos[p as usize]
            })
            .collect();
        let c = clump::Clump::new(id, pebbles, &pos, mass, centroid, moments, orient);
        clump::place_pebbles(&c, &mut self.balls);
        self.clumps.push(c);
        self.neighbor.dirty = true;
        self.initialized = false;
        idx
    }

    /// Compressive force on wall `w` (balls pushing against its normal), N.
    pub fn wall_compression(&self, w: usize) -> f64 {
        self.walls[w].compression()
    }

    /// Index of a ball by user id (linear search; for setup and tests).
    pub fn ball_index(&self, id: u64) -> Option<usize> {
        self.balls.id.iter().position(|&x| x == id)
    }
}
