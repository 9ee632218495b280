//! Procedures: functions over a [`crate::World`] that run the solver and write outputs.

pub mod simulate;
