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
//! descriptions ([`io::input`]) → [`specimen`] → [`dem::World`] → solver cycles
//! ([`dem::solver`], [`dem::corrosion`]) → procedures ([`procedure`]) → records
//! ([`results`]) → outputs ([`io::output`]) and exports ([`io::peers`]). Nothing
//! downstream reaches back upstream; the creep laws ([`creep_law`]) know nothing of DEM.
//! ARCHITECTURE.md draws the rooms and their imports.
//!
//! ## Modules
//! * [`laws`]: the contact and bond laws (geometry, linear with slip, parallel bond).
//! * [`dem`]: the solver in one room: the world state, contact lists, neighbour search,
//!   motion and damping, the servo, the energy ledger, the cycle, equilibrium, PSC.
//! * [`validate`]: the one validator of every description.
//! * [`monitor`]: strain gauges and rock displacements (the paper's Fig. 5).
//! * [`packing`]: reproducible dense packings for benchmarks and cross-checks.
//! * [`specimen`]: specimen geometry: the centre joint and polyhedral waste rocks.
//! * [`results`]: the records the procedures produce (creep runs, UCS, calibrations).
//! * [`io`]: by direction: [`io::input`] (scenarios, creep descriptions, checkpoints),
//!   [`io::output`] (CSV, JSON, VTU, SVG, the jobs' writers), [`io::peers`] (LAMMPS).
//! * [`procedure`]: commands over a world (`simulate`, `specimen`, `ucs`, `creep`,
//!   `calibrate-psc`) and the runner of independent runs.
//! * [`study`]: reproduction studies: case matrices run locally or on a cluster,
//!   findings with statistics, the report.
//! * [`creep_law`]: Nishihara eq (2) and the non-stationary eq (7), and their fitting.
//! * [`stats`]: t distribution, Welch's t, bootstrap, the least-squares line.
//! * [`fingerprint`]: the physics fingerprint of the stored records.
//! * [`rng`], [`hash`], [`nullable`], [`error`]: the pinned generator, the one hash,
//!   JSON null as NaN, the one error type.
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
