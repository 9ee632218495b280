//! Input and output: scenario files, CSV and JSON outputs, checkpoints.

pub mod checkpoint;
pub mod lammps;
pub mod output;
pub mod scenario;
