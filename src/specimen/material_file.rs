//! A material file: one material of the specimen (the cement-tailings matrix or the
//! rock) as versioned TOML, written by `calibrate-static` (issue 31) or by hand, and
//! read by `specimen`, `ucs` (`--materials`), and by a creep or study scenario
//! (`[specimen] materials = ["matrix.toml", ...]`).
//!
//! ```toml
//! version = 1
//! role = "cement"            # the slot it fills: "cement" (matrix) or "phyllite" (rock)
//! note = "calibrate-static: UCS 3.5 MPa, E 1.2 GPa, 3 seeds"   # optional provenance
//! [particles]                # crate::dem::world::material::Material
//! name = "cement-tailings"
//! density = 2000.0
//! friction = 0.4
//! stiffness = { convention = "ball_modulus", emod_pa = 7e9, kratio = 0.8 }
//! [bond]                     # crate::dem::world::bond::BondMaterial
//! name = "cement-tailings"
//! emod = 7e9
//! ...
//! ```
//!
//! A file replaces the whole slot of the preset: the role `cement` sets the
//! description's `cement` and `cement_bond` (matrix particles, matrix bonds and the
//! rock-matrix interface bonds, as Table 1's mapping does), `phyllite` sets `phyllite`
//! and `phyllite_bond`. A scenario's `[specimen.overrides]` apply after its material
//! files, so a single field can still be changed on top of a file. Files are read when
//! the scenario is loaded and their content enters the scenario
//! ([`crate::io::input::creep_scenario`]), so a study's cases and the cache keys carry
//! the material itself, not its path.

use crate::dem::world::bond::BondMaterial;
use crate::dem::world::material::Material;
use crate::error::{Error, Result};
use crate::specimen::spec::{HomogeneousMaterial, SpecimenSpec};
use crate::validate::{self, BondFieldNames, Validator, deserialize_toml};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The schema version this build reads and writes.
pub const VERSION: u32 = 1;

/// One material of a specimen.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialFile {
    /// Schema version ([`VERSION`]).
    pub version: u32,
    /// The slot the material fills.
    pub role: HomogeneousMaterial,
    /// Where the material came from (free text).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
    /// The particles' contact material.
    pub particles: Material,
    /// The parallel bonds.
    pub bond: BondMaterial,
}

impl MaterialFile {
    /// The material of `role` in `spec`.
    pub fn from_spec(spec: &SpecimenSpec, role: HomogeneousMaterial) -> Self {
        let (particles, bond) = match role {
            HomogeneousMaterial::Cement => (spec.cement.clone(), spec.cement_bond.clone()),
            HomogeneousMaterial::Phyllite => (spec.phyllite.clone(), spec.phyllite_bond.clone()),
        };
        MaterialFile {
            version: VERSION,
            role,
            note: None,
            particles,
            bond,
        }
    }

    /// Put the material into its slot of `spec`.
    pub fn apply(&self, spec: &mut SpecimenSpec) {
        let (p, b) = match self.role {
            HomogeneousMaterial::Cement => (&mut spec.cement, &mut spec.cement_bond),
            HomogeneousMaterial::Phyllite => (&mut spec.phyllite, &mut spec.phyllite_bond),
        };
        *p = self.particles.clone();
        *b = self.bond.clone();
    }

    /// The fields of the description that the material sets, as TOML (the keys of
    /// [`SpecimenSpec`]): how a scenario takes the file in.
    pub fn as_spec_fields(&self) -> toml::Table {
        let (p, b) = match self.role {
            HomogeneousMaterial::Cement => ("cement", "cement_bond"),
            HomogeneousMaterial::Phyllite => ("phyllite", "phyllite_bond"),
        };
        let mut t = toml::Table::new();
        t.insert(
            p.into(),
            toml::Value::try_from(&self.particles).expect("a material serialises"),
        );
        t.insert(
            b.into(),
            toml::Value::try_from(&self.bond).expect("a bond material serialises"),
        );
        t
    }

    /// Check the version and every value; `origin` names the file in errors.
    pub fn validate(&self, origin: &str) -> Result<()> {
        let v = Validator::new(origin);
        if self.version != VERSION {
            return Err(v.error(
                "version",
                format!("{} is not supported; accepted: {VERSION}", self.version),
            ));
        }
        validate::material(&v.at("particles"), &self.particles, "density", true)?;
        validate::bond_material(&v.at("bond"), &self.bond, &BondFieldNames::SPECIMEN)
    }

    /// The file's text.
    pub fn to_toml(&self) -> String {
        format!(
            "# backfill-creep material file (schema {VERSION}): the {} slot of a specimen.\n\
             # Used by `specimen --materials`, `ucs --materials` and a scenario's\n\
             # [specimen] materials = [\"this-file.toml\"].\n{}",
            self.role,
            toml::to_string(self).expect("a material file serialises")
        )
    }

    /// Write the file.
    pub fn save(&self, path: &Path) -> Result<()> {
        std::fs::write(path, self.to_toml()).map_err(|e| Error::io(path, e))
    }
}

/// Read and check a material file.
pub fn load(path: &Path) -> Result<MaterialFile> {
    let origin = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let m: MaterialFile = deserialize_toml(&text, &origin, "")?;
    m.validate(&origin)?;
    Ok(m)
}

/// Read `paths` in order and apply each to `spec` (a later file of the same role wins).
pub fn apply_files(spec: &mut SpecimenSpec, paths: &[std::path::PathBuf]) -> Result<()> {
    for p in paths {
        load(p)?.apply(spec);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::specimen::spec::{Resolution, SpecimenType};

    /// A file written from a preset reads back to the same material, and applying it to
    /// the preset leaves the preset unchanged.
    #[test]
    fn round_trip_through_toml() {
        let spec = SpecimenSpec::preset(SpecimenType::I, Resolution::Test);
        for role in [HomogeneousMaterial::Cement, HomogeneousMaterial::Phyllite] {
            let m = MaterialFile::from_spec(&spec, role);
            let back: MaterialFile = toml::from_str(&m.to_toml()).unwrap();
            assert_eq!(back, m);
            let mut s2 = spec.clone();
            back.apply(&mut s2);
            assert_eq!(s2, spec);
        }
    }

    #[test]
    fn a_wrong_version_is_named() {
        let spec = SpecimenSpec::preset(SpecimenType::I, Resolution::Test);
        let mut m = MaterialFile::from_spec(&spec, HomogeneousMaterial::Cement);
        m.version = 7;
        let e = m.validate("m.toml").unwrap_err().to_string();
        assert!(e.contains("version") && e.contains("accepted: 1"), "{e}");
        m.version = 1;
        m.bond.tensile_strength = -1.0;
        let e = m.validate("m.toml").unwrap_err().to_string();
        assert!(e.contains("bond.tensile_strength"), "{e}");
    }
}
