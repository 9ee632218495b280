//! Specimen geometry: the φ75 × 150 mm cylinder with a centre joint and irregular
//! polyhedral waste rocks on both sides of it (paper §2.2; issue 4). Pure geometry: no
//! particles are created here; [`rocks::assign`] carves rocks out of a packed
//! assembly.

pub mod polyhedron;
pub mod rocks;
