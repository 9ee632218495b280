//! Procedures: functions over a [`crate::World`] that run the solver and write outputs.

pub mod calibrate;
pub mod calibrate_static;
pub mod creep;
pub mod parallel;
pub mod simulate;
pub mod specimen;
pub mod ucs;
