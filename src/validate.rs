//! The one validator of every input description: `simulate` scenarios
//! ([`crate::io::input::scenario`]), creep scenarios ([`crate::io::input::creep_scenario`]),
//! specimen descriptions and their `[specimen.overrides]`
//! ([`crate::specimen::spec::SpecimenSpec`]), and any description added later.
//!
//! # How a description is checked
//! 1. **Keys.** Every struct of a schema derives `Deserialize` with
//!    `#[serde(deny_unknown_fields)]`, at every nesting level, and is read by
//!    [`deserialize_toml`], whose error names the field's full dotted path (via
//!    `serde_path_to_error`). No schema holds an untyped table after reading: the
//!    creep scenario's `[specimen.overrides]` table is merged into the preset and read
//!    back as a typed [`crate::specimen::spec::SpecimenSpec`].
//! 2. **Values.** The typed description is walked with a [`Validator`], which knows the
//!    file and the path of the node it stands at ([`Validator::at`],
//!    [`Validator::item`]) and checks each value against a [`Range`] (reals) or a
//!    [`Validator::count`] interval (whole numbers). NaN is never accepted; infinities
//!    only where a range says [`Range::or_infinity`].
//! 3. **Shared rules.** Fields that several schemas share are checked by one function
//!    each: [`stiffness`], [`material`], [`bond_material`] (with the schema's own field
//!    names, [`BondFieldNames`]), [`psc_params`] and [`psc_settings`].
//!
//! # One wording
//! Every error is an [`Error::Scenario`] and reads
//!
//! ```text
//! FILE: field `FULL.PATH`: VALUE is out of range; accepted: RANGE
//! ```
//!
//! for a value outside its range, with `RANGE` written as `> 0`, `>= 0`, `[0, 1)`,
//! `(0, 1]`, `1 to 1000000000000`, `finite numbers`; other faults (a missing key, an
//! unknown name, a conflict) say what is wrong and, after `accepted:`, what is.
//!
//! # Caps on counts
//! Whole numbers that size a loop or an allocation have an upper cap so that a typo
//! (an extra digit, a negative number read as huge) is rejected instead of running for
//! years or exhausting memory: [`MAX_STEPS`] for step counts, [`MAX_BALLS`] for ball
//! counts, [`MAX_ITEMS`] for lists and file counts.

use crate::dem::corrosion::{PscSettings, StepControl};
use crate::dem::world::bond::{BondMaterial, PscParams};
use crate::dem::world::material::{Material, Stiffness};
use crate::error::{Error, Result};
use glam::DVec3;
use std::fmt;

/// Largest step count accepted anywhere (10¹²: years of wall time at this code's
/// speed; also far from `u64` overflow when step counters are added).
pub const MAX_STEPS: u64 = 1_000_000_000_000;
/// Largest number of balls a description may ask for (10⁷: a few GB of state).
pub const MAX_BALLS: u64 = 10_000_000;
/// Largest length of a list or number of output files (stages, snapshots, rocks).
pub const MAX_ITEMS: u64 = 1_000_000;

/// A real as errors print it: plainly between 1e-4 and 1e16 in magnitude (and 0),
/// else in exponent form (`-4e-16`, not `-0.0000000000000004`).
pub fn num(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-4..1e16).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// One end of a [`Range`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bound {
    /// No bound on this side.
    None,
    /// The end value is excluded.
    Open(f64),
    /// The end value is included.
    Closed(f64),
}

/// The accepted values of a real field. NaN is never in a range; ±∞ only with
/// [`Range::or_infinity`] (and only if the bound on that side allows it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    lo: Bound,
    hi: Bound,
    infinite: bool,
}

impl Range {
    /// Any finite number.
    pub const FINITE: Range = Range::new(Bound::None, Bound::None);
    /// `> 0`, finite.
    pub const POSITIVE: Range = Range::new(Bound::Open(0.0), Bound::None);
    /// `>= 0`, finite.
    pub const NON_NEGATIVE: Range = Range::new(Bound::Closed(0.0), Bound::None);
    /// `[0, 1)`: a fraction that must stay below one (damping).
    pub const FRACTION: Range = Range::closed_open(0.0, 1.0);
    /// `(0, 1]`: a positive fraction up to one (safety factors, portions).
    pub const UNIT: Range = Range::open_closed(0.0, 1.0);
    /// `(0, 1)`: strictly between zero and one.
    pub const OPEN_UNIT: Range = Range::open(0.0, 1.0);

    /// A range from its two ends, finite values only.
    pub const fn new(lo: Bound, hi: Bound) -> Self {
        Range {
            lo,
            hi,
            infinite: false,
        }
    }
    /// `(lo, hi)`.
    pub const fn open(lo: f64, hi: f64) -> Self {
        Range::new(Bound::Open(lo), Bound::Open(hi))
    }
    /// `[lo, hi]`.
    pub const fn closed(lo: f64, hi: f64) -> Self {
        Range::new(Bound::Closed(lo), Bound::Closed(hi))
    }
    /// `[lo, hi)`.
    pub const fn closed_open(lo: f64, hi: f64) -> Self {
        Range::new(Bound::Closed(lo), Bound::Open(hi))
    }
    /// `(lo, hi]`.
    pub const fn open_closed(lo: f64, hi: f64) -> Self {
        Range::new(Bound::Open(lo), Bound::Closed(hi))
    }
    /// `> lo`.
    pub const fn above(lo: f64) -> Self {
        Range::new(Bound::Open(lo), Bound::None)
    }
    /// `>= lo`.
    pub const fn at_least(lo: f64) -> Self {
        Range::new(Bound::Closed(lo), Bound::None)
    }
    /// The same range, also accepting an infinity on an unbounded side (`inf` for
    /// "no limit").
    pub const fn or_infinity(self) -> Self {
        Range {
            infinite: true,
            ..self
        }
    }

    /// Whether `v` is accepted.
    pub fn contains(&self, v: f64) -> bool {
        if v.is_nan() || (v.is_infinite() && !self.infinite) {
            return false;
        }
        let lo = match self.lo {
            Bound::None => true,
            Bound::Open(a) => v > a,
            Bound::Closed(a) => v >= a,
        };
        let hi = match self.hi {
            Bound::None => true,
            Bound::Open(b) => v < b,
            Bound::Closed(b) => v <= b,
        };
        lo && hi
    }
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.lo, self.hi) {
            (Bound::None, Bound::None) => write!(f, "finite numbers")?,
            (Bound::Open(a), Bound::None) => write!(f, "> {}", num(a))?,
            (Bound::Closed(a), Bound::None) => write!(f, ">= {}", num(a))?,
            (Bound::None, Bound::Open(b)) => write!(f, "< {}", num(b))?,
            (Bound::None, Bound::Closed(b)) => write!(f, "<= {}", num(b))?,
            (lo, hi) => {
                let (l, a) = match lo {
                    Bound::Open(a) => ('(', a),
                    Bound::Closed(a) => ('[', a),
                    Bound::None => unreachable!(),
                };
                let (h, b) = match hi {
                    Bound::Open(b) => (')', b),
                    Bound::Closed(b) => (']', b),
                    Bound::None => unreachable!(),
                };
                write!(f, "{l}{}, {}{h}", num(a), num(b))?
            }
        }
        if self.infinite {
            write!(f, " (inf for no limit)")?;
        }
        Ok(())
    }
}

/// A position in a description: the file and the dotted path of a node. Checks made
/// through it name `path.field` in their errors.
#[derive(Clone, Debug)]
pub struct Validator<'a> {
    file: &'a str,
    path: String,
}

impl<'a> Validator<'a> {
    /// The root of the description read from `file` (a path, or `<default scenario>`).
    pub fn new(file: &'a str) -> Self {
        Validator {
            file,
            path: String::new(),
        }
    }

    /// A validator at `path` (dotted, without a trailing dot) of `file`.
    pub fn with_path(file: &'a str, path: &str) -> Self {
        Validator {
            file,
            path: path.trim_end_matches('.').to_string(),
        }
    }

    /// The file this validator reports.
    pub fn file(&self) -> &'a str {
        self.file
    }

    /// The child node `name` (a table).
    pub fn at(&self, name: &str) -> Validator<'a> {
        Validator {
            file: self.file,
            path: self.path(name),
        }
    }

    /// Item `k` of this node (an array): `path[k]`.
    pub fn item(&self, k: usize) -> Validator<'a> {
        Validator {
            file: self.file,
            path: format!("{}[{k}]", self.path),
        }
    }

    /// The full path of field `name` of this node (`name` itself at the root; the node
    /// itself for an empty `name`).
    pub fn path(&self, name: &str) -> String {
        match (self.path.is_empty(), name.is_empty()) {
            (true, _) => name.to_string(),
            (false, true) => self.path.clone(),
            (false, false) => format!("{}.{name}", self.path),
        }
    }

    /// An error about field `name` of this node (`""`: the node itself).
    pub fn error(&self, name: &str, message: impl Into<String>) -> Error {
        let field = self.path(name);
        let field = if field.is_empty() {
            "<document>".to_string()
        } else {
            field
        };
        Error::scenario(self.file, field, message)
    }

    /// The wording of every range error (reals as [`num`] writes them).
    pub fn out_of_range(
        &self,
        name: &str,
        value: impl fmt::Display,
        accepted: impl fmt::Display,
    ) -> Error {
        self.error(
            name,
            format!("{value} is out of range; accepted: {accepted}"),
        )
    }

    /// Check a real field against `range`; returns the value.
    pub fn real(&self, name: &str, v: f64, range: Range) -> Result<f64> {
        if range.contains(v) {
            Ok(v)
        } else {
            Err(self.out_of_range(name, num(v), range))
        }
    }

    /// Check an optional real field (absent is accepted).
    pub fn opt_real(&self, name: &str, v: Option<f64>, range: Range) -> Result<Option<f64>> {
        v.map(|x| self.real(name, x, range)).transpose()
    }

    /// Check a whole-number field: `lo <= v <= hi`.
    pub fn count(&self, name: &str, v: u64, lo: u64, hi: u64) -> Result<u64> {
        if (lo..=hi).contains(&v) {
            Ok(v)
        } else {
            Err(self.out_of_range(name, v, format!("{lo} to {hi}")))
        }
    }

    /// Check a vector of finite components.
    pub fn vec3(&self, name: &str, v: [f64; 3]) -> Result<DVec3> {
        if v.iter().all(|x| x.is_finite()) {
            Ok(DVec3::from_array(v))
        } else {
            Err(self.out_of_range(
                name,
                format!("[{}, {}, {}]", v[0], v[1], v[2]),
                "three finite components",
            ))
        }
    }

    /// Check a list's length: `lo <= len <= hi`.
    pub fn len(&self, name: &str, len: usize, lo: u64, hi: u64) -> Result<()> {
        if (lo..=hi).contains(&(len as u64)) {
            Ok(())
        } else {
            Err(self.error(
                name,
                format!("{len} entries are out of range; accepted: {lo} to {hi} entries"),
            ))
        }
    }
}

/// Deserialise TOML text into `T`; an error names `file` and the field's full path
/// (after `prefix`, e.g. `specimen.overrides.`), on one line. Syntax errors are
/// reported at `<document>` (or at `prefix`).
pub fn deserialize_toml<T: serde::de::DeserializeOwned>(
    text: &str,
    file: &str,
    prefix: &str,
) -> Result<T> {
    let at = if prefix.is_empty() {
        "<document>".to_string()
    } else {
        prefix.trim_end_matches('.').to_string()
    };
    let de = toml::Deserializer::parse(text)
        .map_err(|e| Error::scenario(file, at.clone(), one_line(&e.to_string())))?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let field = if path.is_empty() || path == "." {
            at.clone()
        } else {
            format!("{prefix}{path}")
        };
        let inner = e.into_inner();
        // Under a prefix the text is a merged table, not the user's file: its line
        // numbers would mislead, so only the message is kept.
        let message = if prefix.is_empty() {
            inner.to_string()
        } else {
            inner.message().to_string()
        };
        Error::scenario(file, field, one_line(&message))
    })
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Linear stiffness at node `v` (the `stiffness` table): moduli `> 0`, stiffness ratios
/// and shear stiffnesses `>= 0` (0: no shear stiffness; `world::material`).
pub fn stiffness(v: &Validator, s: &Stiffness) -> Result<()> {
    match *s {
        Stiffness::EffectiveModulus { emod_pa, kratio }
        | Stiffness::BallModulus { emod_pa, kratio } => {
            v.real("emod_pa", emod_pa, Range::POSITIVE)?;
            v.real("kratio", kratio, Range::NON_NEGATIVE)?;
        }
        Stiffness::Direct { kn_n_m, ks_n_m } => {
            v.real("kn_n_m", kn_n_m, Range::POSITIVE)?;
            v.real("ks_n_m", ks_n_m, Range::NON_NEGATIVE)?;
        }
    }
    Ok(())
}

/// A ball material at node `v`: density (`density_name`) `> 0` if `need_density`, else
/// `>= 0` (walls ignore it); friction `>= 0`; its stiffness.
pub fn material(v: &Validator, m: &Material, density_name: &str, need_density: bool) -> Result<()> {
    let density = if need_density {
        Range::POSITIVE
    } else {
        Range::NON_NEGATIVE
    };
    v.real(density_name, m.density, density)?;
    v.real("friction", m.friction, Range::NON_NEGATIVE)?;
    stiffness(&v.at("stiffness"), &m.stiffness)
}

/// The key names of a bond material's fields in one schema.
#[derive(Clone, Copy, Debug)]
pub struct BondFieldNames {
    /// Ē.
    pub emod: &'static str,
    /// κ̄.
    pub kratio: &'static str,
    /// λ̄.
    pub radius_multiplier: &'static str,
    /// σ̄_c.
    pub tensile_strength: &'static str,
    /// Its standard deviation.
    pub tensile_strength_sd: &'static str,
    /// c̄.
    pub cohesion: &'static str,
    /// Its standard deviation.
    pub cohesion_sd: &'static str,
    /// φ̄.
    pub friction_angle_deg: &'static str,
}

impl BondFieldNames {
    /// `[[bond_materials]]` of a `simulate` scenario (unit suffixes).
    pub const SCENARIO: BondFieldNames = BondFieldNames {
        emod: "emod_pa",
        kratio: "kratio",
        radius_multiplier: "radius_multiplier",
        tensile_strength: "tensile_strength_pa",
        tensile_strength_sd: "tensile_strength_sd_pa",
        cohesion: "cohesion_pa",
        cohesion_sd: "cohesion_sd_pa",
        friction_angle_deg: "friction_angle_deg",
    };
    /// A specimen description's bond materials ([`BondMaterial`]'s own names).
    pub const SPECIMEN: BondFieldNames = BondFieldNames {
        emod: "emod",
        kratio: "kratio",
        radius_multiplier: "radius_multiplier",
        tensile_strength: "tensile_strength",
        tensile_strength_sd: "tensile_strength_sd",
        cohesion: "cohesion",
        cohesion_sd: "cohesion_sd",
        friction_angle_deg: "friction_angle_deg",
    };
}

/// A parallel-bond material at node `v` (`contact::parallel_bond`): modulus, radius
/// multiplier, strengths `> 0`; stiffness ratio and standard deviations `>= 0`;
/// friction angle in `[0, 90)` degrees (tan φ̄ finite); its PSC parameters.
pub fn bond_material(v: &Validator, m: &BondMaterial, n: &BondFieldNames) -> Result<()> {
    v.real(n.emod, m.emod, Range::POSITIVE)?;
    v.real(n.kratio, m.kratio, Range::NON_NEGATIVE)?;
    v.real(n.radius_multiplier, m.radius_multiplier, Range::POSITIVE)?;
    v.real(n.tensile_strength, m.tensile_strength, Range::POSITIVE)?;
    v.real(
        n.tensile_strength_sd,
        m.tensile_strength_sd,
        Range::NON_NEGATIVE,
    )?;
    v.real(n.cohesion, m.cohesion, Range::POSITIVE)?;
    v.real(n.cohesion_sd, m.cohesion_sd, Range::NON_NEGATIVE)?;
    v.real(
        n.friction_angle_deg,
        m.friction_angle_deg,
        Range::closed_open(0.0, 90.0),
    )?;
    if let Some(p) = &m.psc {
        psc_params(&v.at("psc"), p)?;
    }
    Ok(())
}

/// PSC parameters at node `v` (`corrosion`, rate law `β₁ exp(β₂ σ̄/σ̄_c)`): β₁ `> 0`
/// (a negative rate would grow bonds and give negative PSC steps), β₂ and σ_a `>= 0`.
pub fn psc_params(v: &Validator, p: &PscParams) -> Result<()> {
    v.real("beta1_m_s", p.beta1_m_s, Range::POSITIVE)?;
    v.real("beta2", p.beta2, Range::NON_NEGATIVE)?;
    v.real("sigma_a_pa", p.sigma_a_pa, Range::NON_NEGATIVE)?;
    Ok(())
}

/// PSC run settings at node `v` ([`PscSettings`]): equilibrium ratio in `(0, 1)`;
/// check interval, equilibrium cap and corrosion-step cap 1 to [`MAX_STEPS`]; time
/// limit `> 0` (`inf`: none); psc.fis divisor 1 to 1000 and growth `>= 1` (a growth
/// below one would shrink the step forever); accuracy bound in `(0, 1)`.
pub fn psc_settings(v: &Validator, p: &PscSettings) -> Result<()> {
    v.real("ratio_limit", p.ratio_limit, Range::OPEN_UNIT)?;
    v.count("check_interval", p.check_interval, 1, MAX_STEPS)?;
    v.count("max_eq_steps", p.max_eq_steps, 1, MAX_STEPS)?;
    let c = v.at("control");
    match p.control {
        StepControl::PscFis { divisor, growth } => {
            c.count("divisor", divisor.into(), 1, 1000)?;
            c.real("growth", growth, Range::at_least(1.0))?;
        }
        StepControl::Accuracy { bound } => {
            c.real("bound", bound, Range::OPEN_UNIT)?;
        }
    }
    v.real("time_limit", p.time_limit, Range::POSITIVE.or_infinity())?;
    v.count("max_psc_steps", p.max_psc_steps, 1, MAX_STEPS)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_print_as_documented() {
        assert_eq!(Range::POSITIVE.to_string(), "> 0");
        assert_eq!(Range::NON_NEGATIVE.to_string(), ">= 0");
        assert_eq!(Range::FRACTION.to_string(), "[0, 1)");
        assert_eq!(Range::UNIT.to_string(), "(0, 1]");
        assert_eq!(Range::closed(1.0, 10.0).to_string(), "[1, 10]");
        assert_eq!(Range::FINITE.to_string(), "finite numbers");
        assert_eq!(
            Range::POSITIVE.or_infinity().to_string(),
            "> 0 (inf for no limit)"
        );
    }

    #[test]
    fn ranges_reject_nan_and_infinities_unless_asked() {
        for r in [Range::FINITE, Range::POSITIVE, Range::UNIT] {
            assert!(!r.contains(f64::NAN));
            assert!(!r.contains(f64::INFINITY));
            assert!(!r.contains(f64::NEG_INFINITY));
        }
        let r = Range::POSITIVE.or_infinity();
        assert!(r.contains(f64::INFINITY));
        assert!(!r.contains(f64::NEG_INFINITY));
        assert!(!r.contains(f64::NAN));
        assert!(Range::FRACTION.contains(0.0) && !Range::FRACTION.contains(1.0));
        assert!(!Range::UNIT.contains(0.0) && Range::UNIT.contains(1.0));
    }

    #[test]
    fn paths_and_wording() {
        let v = Validator::new("f.toml").at("creep").at("stages").item(2);
        let e = v.real("duration_s", -1.0, Range::POSITIVE).unwrap_err();
        assert_eq!(
            e.to_string(),
            "f.toml: field `creep.stages[2].duration_s`: -1 is out of range; accepted: > 0"
        );
        let e = v.real("beta1_m_s", -4e-16, Range::POSITIVE).unwrap_err();
        assert!(
            e.to_string()
                .contains("`creep.stages[2].beta1_m_s`: -4e-16 is out"),
            "{e}"
        );
        let e = Validator::new("f.toml").count("n", 0, 1, 5).unwrap_err();
        assert_eq!(
            e.to_string(),
            "f.toml: field `n`: 0 is out of range; accepted: 1 to 5"
        );
    }
}
