//! Input and output, split by direction:
//!
//! * [`input`]: what comes in: scenario files, creep scenarios (with their specimen
//!   descriptions), the one validator of every description, the UCS settings, and
//!   checkpoints (the state file, read to resume; its writer sits beside its reader so
//!   the format lives in one file);
//! * [`output`]: what goes out: CSV tables, summary JSON, ParaView snapshots
//!   (`.vtu`/`.pvd`), SVG plots, and the writers of the `simulate`, `specimen`, `ucs`
//!   and `creep` jobs;
//! * [`peers`]: exports for other codes (LAMMPS).

pub mod input;
pub mod output;
pub mod peers;
