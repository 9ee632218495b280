//! The reading side: every description that comes in, checked by the one validator
//! ([`crate::validate`]).
//!
//! * [`scenario`]: `simulate` scenario files (serde schema, world building, `[psc]`);
//! * [`creep_scenario`]: the creep TOML (with its specimen description) and its
//!   embedded default;
//! * [`checkpoint`]: the exact JSON state a run resumes from. It is written too (by
//!   `simulate --checkpoint`), but it is the state file read back to resume, so its
//!   writer and reader sit together here, on the input side.

pub mod checkpoint;
pub mod creep_scenario;
pub mod scenario;
