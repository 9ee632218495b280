//! What the procedures produce, as plain typed records: the leaf that both the
//! procedures (which fill them) and `io::output` (which writes them) import, so that
//! neither reaches the other backwards.
//!
//! * [`creep`]: a creep run (history rows, phases, stages, summary.json).
//! * [`ucs`]: a UCS test's curve and its peak, modulus and Poisson's ratio.
//! * [`calibration`]: a `calibrate-psc` run (trials, the ln t_f line, the β₂ found).
//! * [`static_calibration`]: a `calibrate-static` run (UCS trials, iterates, the material).

pub mod calibration;
pub mod creep;
pub mod static_calibration;
pub mod ucs;
