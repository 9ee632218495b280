//! backfill-creep: a deterministic 3D DEM solver with PFC-style parallel bonds.
#![forbid(unsafe_code)]

pub mod creep_law;
pub mod error;

pub use error::{Error, Result};
