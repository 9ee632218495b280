//! The writing side: every file a run writes, from the state and the jobs' results.
//!
//! * [`simulate`]: the `simulate` job's CSV tables (balls, contacts, energy, cracks) and
//!   summary.json ([`simulate::Outputs`]);
//! * [`specimen`]: the `specimen` job's specimen.json, report.json, specimen.vtu and
//!   text summary;
//! * [`ucs`]: the `ucs` job's ucs.csv and ucs.json;
//! * [`creep`]: the creep job's history.csv, rocks.csv, crack_classes.csv, plots and
//!   summary.json;
//! * [`calibration`]: the `calibrate-psc` job's trials.csv, calibration.json and
//!   calibration.svg;
//! * [`static_calibration`]: the `calibrate-static` job's trials.csv,
//!   calibration.json, calibration.svg and material.toml;
//! * [`vtu`]: ParaView `.vtu` ball snapshots and the `.pvd` time index;
//! * [`plot`]: SVG figures (stacked panels, stage markers, engineering ticks);
//! * [`figures`]: the creep job's figures from plain series.
//!
//! The shared CSV helpers (`csv_err`, `num`) are here.

use crate::error::Error;
use std::path::Path;

pub mod calibration;
pub mod creep;
pub mod figures;
pub mod plot;
pub mod simulate;
pub mod specimen;
pub mod static_calibration;
pub mod ucs;
pub mod vtu;

pub(crate) fn csv_err(path: &Path, e: csv::Error) -> Error {
    match e.into_kind() {
        csv::ErrorKind::Io(io) => Error::io(path, io),
        other => Error::Data {
            path: path.display().to_string(),
            message: format!("{other:?}"),
        },
    }
}

/// Number formatting: shortest representation that round-trips (Rust's `{}`).
pub(crate) fn num(x: f64) -> String {
    format!("{x}")
}
