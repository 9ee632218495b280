//! `specimen`: build a specimen and write it (specimen.json, loadable by later
//! commands), its report (report.json) and a VTU view
//! ([`crate::io::output::specimen`]).

use crate::error::{Error, Result};
use crate::io::output::specimen::write_specimen;
use crate::specimen::genesis::{self, Specimen};
use crate::specimen::spec::SpecimenSpec;
use std::path::Path;

/// Build `spec` and write its files into `out`.
pub fn make_specimen(spec: &SpecimenSpec, out: &Path) -> Result<Specimen> {
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let s = genesis::build(spec)?;
    write_specimen(&s, out)?;
    Ok(s)
}
