//! Exports for peer codes: [`lammps`] (a LAMMPS data file and input script).

pub mod lammps;
