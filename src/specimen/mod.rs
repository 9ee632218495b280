//! Specimens (paper §2.2; issue 4): the φ75 × 150 mm cylinder with a centre joint and
//! irregular polyhedral waste rocks on both sides of it.
//!
//! * [`spec`]: the typed description and its presets (types, resolutions, Table 1);
//! * [`polyhedron`], [`rocks`]: pure geometry of the rocks and the joint;
//!   [`rocks::assign`] carves rocks out of a packed assembly;
//! * [`genesis`]: vessel, radius expansion, floaters, rocks, bonds, release;
//! * [`material_file`]: one material as a versioned TOML file (issue 31);
//! * [`report`]: what a built specimen is, measured from its particles.

pub mod genesis;
pub mod material_file;
pub mod polyhedron;
pub mod report;
pub mod rocks;
pub mod spec;
