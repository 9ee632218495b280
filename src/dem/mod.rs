//! The DEM solver in one room: the state it advances and everything that advances it.
//!
//! * [`world`]: the state (balls, clumps, walls, materials, bonds, loads, settings,
//!   servo state, cracks); `World` and its inherent methods for building and reading it.
//! * [`contacts`]: the persistent contact lists, kept sorted by `(a, b)`.
//! * [`neighbor`]: cell list with a Verlet skin.
//! * [`motion`]: law of motion and local damping.
//! * [`servo`]: the wall servo's control law over the state in [`world::servo`].
//! * [`energy`]: the energy ledger.
//! * [`solver`]: the cycle (`World::cycle`, the force loop, the critical time step).
//! * [`equilibrium`]: unbalanced-force ratios, `World::equilibrate`, density scaling.
//! * [`implicit`]: the quasi-static equilibrium by Newton iterations on the tangent
//!   stiffness (faer's sparse Cholesky), with the explicit cycle as fallback.
//! * [`corrosion`]: parallel-bond stress corrosion (PSC) and its outer loop.
//!
//! The contact and bond laws it applies are in [`crate::laws`]; nothing here knows a
//! file format or a procedure. Arrows run procedures → `dem` → `laws`.

pub mod contacts;
pub mod corrosion;
pub mod energy;
pub mod equilibrium;
pub mod implicit;
pub mod motion;
pub mod neighbor;
pub mod servo;
pub mod solver;
pub mod world;

pub use world::World;
