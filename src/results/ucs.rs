//! The records of a UCS test ([`crate::procedure::ucs::run_ucs`]): the settings it
//! ran with (the creep TOML's `[ucs]` section and the `ucs` command's options, checked by
//! the one validator, [`crate::validate`]) and its curve, peak, modulus and Poisson's
//! ratio (written by [`crate::io::output::ucs`]).

use crate::error::Result;
use serde::{Deserialize, Serialize};

/// Settings of a UCS test.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct UcsSettings {
    /// Axial strain rate, 1/s (each platen moves at `ε̇ H / 2`).
    pub strain_rate_per_s: f64,
    /// Local damping during the test.
    pub damping: f64,
    /// Stop when the stress falls below this fraction of the peak after the peak.
    pub stop_fraction: f64,
    /// Stop at this axial strain.
    pub max_strain: f64,
    /// Record a curve point every this many steps.
    pub record_every: u64,
}

impl Default for UcsSettings {
    fn default() -> Self {
        UcsSettings {
            strain_rate_per_s: 0.1,
            damping: 0.7,
            stop_fraction: 0.7,
            max_strain: 0.03,
            record_every: 50,
        }
    }
}

impl UcsSettings {
    /// Check ranges; `origin` names the source in errors, fields are `ucs.<field>`.
    pub fn validate(&self, origin: &str) -> Result<()> {
        self.check(&crate::validate::Validator::new(origin).at("ucs"))
    }

    /// Check ranges at node `v` ([`crate::validate`]): strain rate `> 0`, damping in
    /// `[0, 1)`, stop fraction in `(0, 1)`, strain cap in `(0, 0.5)`, record interval 1
    /// to `MAX_STEPS`.
    pub fn check(&self, v: &crate::validate::Validator) -> Result<()> {
        use crate::validate::{MAX_STEPS, Range};
        v.real("strain_rate_per_s", self.strain_rate_per_s, Range::POSITIVE)?;
        v.real("damping", self.damping, Range::FRACTION)?;
        v.real("stop_fraction", self.stop_fraction, Range::OPEN_UNIT)?;
        v.real("max_strain", self.max_strain, Range::open(0.0, 0.5))?;
        v.count("record_every", self.record_every, 1, MAX_STEPS)?;
        Ok(())
    }
}

/// One point of the curve.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
pub struct UcsPoint {
    /// Step.
    pub step: u64,
    /// Axial strain, shortening positive.
    pub axial_strain: f64,
    /// Lateral strain, expansion positive.
    pub lateral_strain: f64,
    /// Axial stress, Pa, compression positive.
    pub axial_stress_pa: f64,
    /// Tension cracks so far.
    pub cracks_tension: usize,
    /// Shear cracks so far.
    pub cracks_shear: usize,
}

/// The result of a UCS test.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct UcsResult {
    /// Settings used.
    pub settings: UcsSettings,
    /// Peak axial stress, Pa.
    pub peak_stress_pa: f64,
    /// Axial strain at the peak.
    pub strain_at_peak: f64,
    /// Young's modulus, Pa.
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio.
    pub poisson_ratio: f64,
    /// Tension cracks at the end.
    pub cracks_tension: usize,
    /// Shear cracks at the end.
    pub cracks_shear: usize,
    /// Steps taken.
    pub steps: u64,
    /// The curve.
    pub curve: Vec<UcsPoint>,
}
