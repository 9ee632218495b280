//! `mechanism.csv`: per case, the mechanism the paper names for its two instability
//! types (issue 29, point 5), at the end of loading, at the onset of instability (the
//! last equilibrium) and at the end of the run, from the case's summary.json:
//! * the normal and up-dip shear stress on the joint plane from the bond and contact
//!   forces that cross it ([`crate::monitor::joint_crossing`]), and the normal stress
//!   over its uniaxial value `σ sin²θ` (θ from the axis, σ the creep stress
//!   `f × UCS`): above 1 where the rocks draw load onto the joint, below where they
//!   shield it;
//! * the joint band's cracks so far by mode (tension, shear);
//! * the active contacts between rocks on opposite sides of the joint.
//!
//! Counts are numbers here, NaN where a summary of an older build lacks the measure.
//!
//! A separate file, not more columns of `study.csv`, so that the committed study tables
//! of earlier builds keep reading (`study.csv`'s header is checked column for column).

use super::spec::Case;
use super::table::read_summary;
use crate::error::{Error, Result};
use crate::results::creep::Kinematics;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One case's mechanism numbers.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct MechanismRow {
    /// Case name.
    pub case: String,
    /// Specimen type label.
    pub specimen_type: String,
    /// Joint angle from the axis, degrees.
    pub joint_angle_axis_deg: f64,
    /// Seed.
    pub seed: u64,
    /// Creep stress `f × UCS`, Pa (NaN for staged scenarios).
    pub creep_stress_pa: f64,
    /// Mode at the onset (slip, opening, closing).
    pub mode_onset: String,
    /// Joint normal stress at the end of loading, Pa (compression positive).
    pub sigma_n_load_pa: f64,
    /// At the onset, Pa.
    pub sigma_n_onset_pa: f64,
    /// At the end of the run, Pa.
    pub sigma_n_end_pa: f64,
    /// `σ_n / (σ sin²θ)` at the end of loading.
    pub sigma_n_load_over_uniaxial: f64,
    /// `σ_n / (σ sin²θ)` at the onset.
    pub sigma_n_onset_over_uniaxial: f64,
    /// Up-dip shear stress on the joint at the end of loading, Pa.
    pub tau_load_pa: f64,
    /// At the onset, Pa.
    pub tau_onset_pa: f64,
    /// At the end, Pa.
    pub tau_end_pa: f64,
    /// Joint-band tension cracks at the end of loading.
    pub joint_band_tension_load: f64,
    /// Joint-band shear cracks at the end of loading.
    pub joint_band_shear_load: f64,
    /// Joint-band tension cracks up to the onset.
    pub joint_band_tension_onset: f64,
    /// Joint-band shear cracks up to the onset.
    pub joint_band_shear_onset: f64,
    /// Joint-band tension cracks at the end.
    pub joint_band_tension_end: f64,
    /// Joint-band shear cracks at the end.
    pub joint_band_shear_end: f64,
    /// Rock-rock contacts across the joint at the end of loading.
    pub rock_contacts_load: f64,
    /// At the onset.
    pub rock_contacts_onset: f64,
    /// At the end.
    pub rock_contacts_end: f64,
}

/// The mechanism row of a finished case (its folder `dir`).
pub fn mechanism_row(case: &Case, dir: &Path) -> Result<MechanismRow> {
    let sm = read_summary(&dir.join("summary.json"))?;
    let sigma = case.stress_fraction.map_or(f64::NAN, |f| f * sm.ucs_pa);
    let uniaxial = sigma * libm::sin(case.joint_angle_axis_deg.to_radians()).powi(2);
    let none = Kinematics::default();
    let l = sm.kinematics_after_load.as_ref().unwrap_or(&none);
    let (o, e) = (&sm.kinematics_at_last_equilibrium, &sm.kinematics_at_end);
    let f = |v: Option<f64>| v.unwrap_or(f64::NAN);
    let c = |v: Option<usize>| v.map_or(f64::NAN, |n| n as f64);
    Ok(MechanismRow {
        case: case.name.clone(),
        specimen_type: case.specimen_type.label().into(),
        joint_angle_axis_deg: case.joint_angle_axis_deg,
        seed: case.seed,
        creep_stress_pa: sigma,
        mode_onset: o.mode.clone(),
        sigma_n_load_pa: f(l.joint_normal_stress_pa),
        sigma_n_onset_pa: f(o.joint_normal_stress_pa),
        sigma_n_end_pa: f(e.joint_normal_stress_pa),
        sigma_n_load_over_uniaxial: f(l.joint_normal_stress_pa) / uniaxial,
        sigma_n_onset_over_uniaxial: f(o.joint_normal_stress_pa) / uniaxial,
        tau_load_pa: f(l.joint_shear_stress_pa),
        tau_onset_pa: f(o.joint_shear_stress_pa),
        tau_end_pa: f(e.joint_shear_stress_pa),
        joint_band_tension_load: c(l.joint_band_cracks_tension),
        joint_band_shear_load: c(l.joint_band_cracks_shear),
        joint_band_tension_onset: c(o.joint_band_cracks_tension),
        joint_band_shear_onset: c(o.joint_band_cracks_shear),
        joint_band_tension_end: c(e.joint_band_cracks_tension),
        joint_band_shear_end: c(e.joint_band_cracks_shear),
        rock_contacts_load: c(l.rock_contacts_across_joint),
        rock_contacts_onset: c(o.rock_contacts_across_joint),
        rock_contacts_end: c(e.rock_contacts_across_joint),
    })
}

/// The mechanism rows of the finished cases of `cases` under `dir/cases/`, sorted by
/// name (`done` says which are finished).
pub fn collect(
    dir: &Path,
    cases: &[Case],
    done: impl Fn(&Case) -> bool,
) -> Result<Vec<MechanismRow>> {
    let mut rows = Vec::new();
    for c in cases.iter().filter(|c| done(c)) {
        rows.push(mechanism_row(c, &dir.join("cases").join(&c.name))?);
    }
    rows.sort_by(|a, b| a.case.cmp(&b.case));
    Ok(rows)
}

/// Write `rows` as CSV to `path` (NaN as `NaN`).
pub fn write_csv(path: &Path, rows: &[MechanismRow]) -> Result<()> {
    let err = |e: csv::Error| Error::Data {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let mut w = csv::Writer::from_path(path).map_err(err)?;
    for r in rows {
        w.serialize(r).map_err(err)?;
    }
    w.flush().map_err(|e| Error::io(path, e))
}

/// Read a `mechanism.csv` back.
pub fn read_csv(path: &Path) -> Result<Vec<MechanismRow>> {
    let err = |e: csv::Error| Error::Data {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let mut r = csv::Reader::from_path(path).map_err(err)?;
    r.deserialize().map(|x| x.map_err(err)).collect()
}
