//! Creep laws of the paper's section 3: Nishihara eq (2) and the non-stationary eq (7).
//!
//! (Placeholder: the creep-law issue fills this module.)

pub mod cli;
