//! # backfill-creep
//!
//! A deliberately plain, deterministic, single-threaded 3D discrete-element (DEM)
//! solver in PFC's conventions, built to reproduce a PFC3D study of creep in cemented
//! waste rock backfill (Open Civ. Eng. J. 2015, 9, 957-961; `shared/paper`).
//!
//! ## Units
//! SI throughout: m, kg, s, N, Pa, J, rad. Scenario keys carry their unit as a suffix
//! where it could be mistaken (`radius_m`, `emod_pa`, `dt_s`).
//!
//! ## Determinism
//! The same input gives bitwise the same result: balls keep their creation order,
//! contacts are iterated and accumulated in `(id_lo, id_hi)` order, no hash map is
//! iterated in the physics, one thread runs a simulation, transcendental functions go
//! through `libm`, and random numbers come from a named, pinned generator
//! ([`rng`]). A checkpoint restores the exact state, so a resumed run is bitwise the
//! continuous one.
//!
//! ## Data flow
//! descriptions ([`io::input`]) → [`world::World`] → solver cycles ([`solver`]) →
//! procedures ([`procedure`]) → outputs ([`io::output`]) and exports ([`io::peers`]).
//! Nothing downstream reaches back upstream; the creep laws ([`creep_law`]) know
//! nothing of DEM.
//!
//! ## Modules
//! * [`world`]: state (balls, walls, materials, loads, settings, servo state).
//! * [`contact`]: contact geometry, the linear law, the contact store.
//! * [`neighbor`]: cell list with a Verlet skin.
//! * [`motion`]: law of motion and local damping.
//! * [`energy`]: the energy ledger.
//! * [`solver`]: the cycle.
//! * [`corrosion`]: parallel-bond stress corrosion (PSC) and its outer loop.
//! * [`equilibrium`]: equilibrium ratio, equilibrate, density scaling.
//! * [`io`]: by direction: [`io::input`] (scenarios, creep and specimen descriptions,
//!   the validator, UCS settings, checkpoints), [`io::output`] (CSV, JSON, VTU, SVG, the
//!   jobs' writers), [`io::peers`] (the LAMMPS export).
//! * [`procedure`]: commands over a world (`simulate`, `specimen`, `ucs`, `creep`).
//! * [`packing`]: reproducible dense packings for benchmarks and cross-checks.
//! * [`servo`]: the wall servo's control law (its state is [`world::servo::Servo`]).
//! * [`rng`]: the pinned random number generator and sampling.
//! * [`creep_law`]: Nishihara eq (2) and the non-stationary eq (7), and their fitting.
//! * [`specimen`]: specimen geometry: the centre joint and polyhedral waste rocks.
//! * [`monitor`]: strain gauges and rock displacements (the paper's Fig. 5).
//! * [`study`]: reproduction studies: case matrices run locally or on a cluster,
//!   findings with statistics, the report.
//! * [`error`]: the one error type.
#![forbid(unsafe_code)]

pub mod creep_law;
pub mod dem;
pub mod error;
pub mod fingerprint;
pub mod hash;
pub mod io;
pub mod laws;
pub mod monitor;
pub mod nullable;
pub mod packing;
pub mod procedure;
pub mod results;
pub mod rng;
pub mod specimen;
pub mod stats;
pub mod study;
pub mod validate;

pub use dem::world::World;
pub use error::{Error, Result};
