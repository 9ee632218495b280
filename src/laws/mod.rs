//! The contact and bond laws: pure functions of a contact's geometry and history,
//! knowing no world (the DEM room [`crate::dem`] applies them).
//!
//! * [`geometry`]: contact normal, overlap, contact point and the rotation of stored
//!   shear quantities into the current contact plane.
//! * [`linear`]: PFC's linear model with Coulomb slip.
//! * [`parallel_bond`]: PFC parallel bond, Formula (1) failure.

pub mod geometry;
pub mod linear;
pub mod parallel_bond;
