//! Contact laws and their per-contact history.
//!
//! * [`geometry`]: contact normal, overlap, contact point and the rotation of stored
//!   shear quantities into the current contact plane.
//! * [`linear`]: PFC's linear model with Coulomb slip.
//! * [`parallel_bond`]: PFC parallel bond, Formula (1) failure.
//! * [`store`]: the persistent contact lists, kept sorted by `(a, b)`.

pub mod geometry;
pub mod linear;
pub mod parallel_bond;
pub mod store;
