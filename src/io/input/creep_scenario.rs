//! The creep scenario: every knob of a creep experiment ([`crate::procedure::creep`])
//! as one TOML file. The built-in default (`examples/creep_default.toml`, printed by
//! `backfill-creep creep --print-default-scenario`) is the main job: a Type-I specimen
//! at the default resolution under 80 % of its UCS until failure.
//!
//! Unknown keys are rejected at every nesting level (`[specimen.overrides]` included)
//! and every value is range-checked at parse time, the specimen description too, by the
//! one validator of every description ([`crate::validate`]); every error names the
//! file, the field's full path and what is accepted.

use crate::dem::corrosion::PscSettings;
use crate::error::{Error, Result};
pub use crate::results::creep::WaveFloor;
use crate::results::ucs::UcsSettings;
use crate::specimen::material_file::MaterialFile;
use crate::specimen::spec::{Resolution, RockModel, SpecimenSpec, SpecimenType};
use crate::validate::{self, MAX_ITEMS, MAX_STEPS, Range, Validator, deserialize_toml};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The built-in default scenario (TOML text).
pub const DEFAULT_SCENARIO: &str = include_str!("../../../examples/creep_default.toml");

/// The graded-creep preset (TOML text, `creep --graded`): the default scenario with
/// stages at 0.5, 0.6 and 0.7 UCS for 8 h of PSC time each, then 0.8 until failure.
pub const GRADED_SCENARIO: &str = include_str!("../../../examples/creep_graded.toml");

/// A creep scenario.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CreepScenario {
    /// Schema version (1).
    pub version: u32,
    /// The specimen.
    pub specimen: SpecimenSource,
    /// The UCS test that measures the specimen's strength.
    #[serde(default)]
    pub ucs: UcsSettings,
    /// Loading and corrosion.
    pub creep: CreepSettings,
    /// Rock monitoring.
    #[serde(default)]
    pub monitor: MonitorSettings,
    /// Outputs.
    #[serde(default)]
    pub output: OutputSettings,
}

/// Where the specimen comes from: a preset (type, resolution, seed, rock model, with
/// any [`SpecimenSpec`] field overridden) or a specimen file.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SpecimenSource {
    /// Specimen type, "I" or "II".
    #[serde(rename = "type")]
    pub specimen_type: SpecimenType,
    /// Resolution preset.
    #[serde(default = "default_resolution")]
    pub resolution: Resolution,
    /// Seed of genesis.
    #[serde(default = "one")]
    pub seed: u64,
    /// Rock model.
    #[serde(default)]
    pub rock_model: Option<RockModel>,
    /// A specimen file written by `backfill-creep specimen` (then the fields above
    /// are taken from it).
    #[serde(default)]
    pub file: Option<PathBuf>,
    /// Material files ([`crate::specimen::material_file`]), each filling its slot of
    /// the preset (paths relative to the scenario file). They are read when the
    /// scenario is parsed and their content moved to `inline_materials`, so this list
    /// is empty in a parsed scenario.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub materials: Vec<PathBuf>,
    /// Materials given in the scenario itself (`[[specimen.inline_materials]]`, each a
    /// material file's content), applied in order to the preset before `overrides`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub inline_materials: Vec<MaterialFile>,
    /// Any field of the specimen description, overriding the preset.
    #[serde(default)]
    pub overrides: Option<toml::Table>,
}

fn default_resolution() -> Resolution {
    Resolution::Default
}
fn one() -> u64 {
    1
}

/// One creep stage.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StageSpec {
    /// Axial stress, Pa (compression positive); or give `stress_fraction_of_ucs`.
    #[serde(default)]
    pub stress_pa: Option<f64>,
    /// Axial stress as a fraction of the specimen's UCS.
    #[serde(default)]
    pub stress_fraction_of_ucs: Option<f64>,
    /// Duration in PSC time, s; none (last stage only) means until failure.
    #[serde(default)]
    pub duration_s: Option<f64>,
}

/// How the creep stages find their equilibria (`creep.equilibrium`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EquilibriumMethod {
    /// Cycle to the equilibrium test (PFC's way).
    #[default]
    Explicit,
    /// The implicit quasi-static solve, the cycle as fallback.
    Implicit,
}

impl EquilibriumMethod {
    /// The default, explicit?
    pub fn is_explicit(&self) -> bool {
        *self == EquilibriumMethod::Explicit
    }
}

/// Loading and corrosion.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CreepSettings {
    /// The stages, in order: one for constant-load creep, several for graded creep.
    pub stages: Vec<StageSpec>,
    /// Axial strain rate of the load stage, 1/s: the loading platen's servo speed
    /// limit is this rate times the specimen height. At most the UCS test's rate
    /// (`ucs.strain_rate_per_s`), which the UCS section found at the edge of
    /// quasi-static.
    #[serde(default = "default_load_rate")]
    pub load_strain_rate_per_s: f64,
    /// Speed limit of the loading platen's servo, m/s, instead of the one derived
    /// from `load_strain_rate_per_s` (if given).
    #[serde(default)]
    pub servo_v_max_m_s: Option<f64>,
    /// Minimum cycles of every equilibrium, in stress-wave crossing times of the
    /// specimen (`H / sqrt(E / ρ)`, E the UCS modulus, ρ the inertial density after
    /// density scaling); never fewer than `psc.min_eq_steps`.
    #[serde(default = "default_crossings")]
    pub eq_min_wave_crossings: f64,
    /// Which equilibria the wave-crossing minimum applies to ([`WaveFloor`]).
    #[serde(default)]
    pub eq_wave_floor: WaveFloor,
    /// How each creep equilibrium is found: `"explicit"` (cycling, the default) or
    /// `"implicit"` (the quasi-static solve of [`crate::dem::implicit`], cycling only
    /// after a bond breaks, with the wave-crossing settle time then, and on a fallback).
    /// Under `"implicit"` the wave floor applies only after breaks, whatever
    /// `eq_wave_floor` says.
    #[serde(default, skip_serializing_if = "EquilibriumMethod::is_explicit")]
    pub equilibrium: EquilibriumMethod,
    /// Residual limit of the implicit solve (every ratio of
    /// [`crate::dem::implicit`], step 4); default 1e-9.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub implicit_tolerance: Option<f64>,
    /// The instantaneous load stage ends when the platen force is within this
    /// fraction of its target and the equilibrium ratio is below the PSC limit.
    #[serde(default = "default_load_tolerance")]
    pub load_tolerance: f64,
    /// Cap on the cycles of the load stage.
    #[serde(default = "default_max_load_steps")]
    pub max_load_steps: u64,
    /// Failure guard: the specimen counts as failed, even if it still finds
    /// equilibria, once its axial strain exceeds this multiple of the strain at the
    /// UCS peak (accelerating creep has then run far past the peak).
    #[serde(default = "default_strain_limit")]
    pub failure_strain_factor: f64,
    /// Post-failure stage (see [`crate::procedure::creep::post_failure`]): the extra
    /// axial strain at which it stops; 0 runs none.
    #[serde(default = "default_post_strain")]
    pub post_failure_strain: f64,
    /// Cycle cap of the post-failure stage.
    #[serde(default = "default_post_cycles")]
    pub post_failure_max_cycles: u64,
    /// Friction coefficient of the platens (a sensitivity option; the specimen's is 0).
    #[serde(default)]
    pub platen_friction: Option<f64>,
    /// Local damping during loading and creep.
    #[serde(default = "default_damping")]
    pub damping: f64,
    /// PSC settings (ratio limit, step control, density scaling, guards).
    #[serde(default = "default_psc")]
    pub psc: PscSettings,
}

fn default_load_rate() -> f64 {
    0.1
}
fn default_post_strain() -> f64 {
    0.002
}
fn default_post_cycles() -> u64 {
    200_000
}
fn default_record_every() -> u64 {
    1000
}
fn default_crossings() -> f64 {
    1.0
}
fn default_load_tolerance() -> f64 {
    0.01
}
fn default_max_load_steps() -> u64 {
    200_000
}
fn default_strain_limit() -> f64 {
    2.0
}
fn default_damping() -> f64 {
    0.7
}
/// The PSC settings of a creep run unless the scenario says otherwise: psc.fis's step
/// control (divisor 4, growth 2: the PFC procedure the paper used), equilibrium ratio
/// 1e-4, density scaling on (PFC practice for PSC), at most 20 000 cycles per equilibrium
/// and 10⁵ corrosion steps: the values of the built-in default scenario's `[creep.psc]`
/// (a test checks that a scenario without the section equals it). A partial
/// `[creep.psc]` section takes its missing fields from [`PscSettings::default`] instead.
pub fn default_psc() -> PscSettings {
    PscSettings {
        density_scaling: true,
        ratio_limit: 1e-4,
        max_eq_steps: 20_000,
        max_psc_steps: 100_000,
        control: crate::dem::corrosion::StepControl::PscFis {
            divisor: 4,
            growth: 2.0,
        },
        ..PscSettings::default()
    }
}

/// Rock monitoring (paper §2.3, Fig. 5).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct MonitorSettings {
    /// Number of rocks to monitor, chosen after the run: the rocks of the lower
    /// portion with the largest outward lateral displacement.
    pub monitored_rocks: usize,
    /// The lower portion: rocks whose reference centroid is below this fraction of the
    /// height.
    pub lower_portion: f64,
    /// Rock ids to monitor instead (if not empty).
    pub rocks: Vec<u32>,
}

impl Default for MonitorSettings {
    fn default() -> Self {
        MonitorSettings {
            monitored_rocks: 3,
            lower_portion: 0.5,
            rocks: Vec::new(),
        }
    }
}

/// Progress reporting.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Progress {
    /// A progress bar on a terminal, log lines otherwise.
    Auto,
    /// Log lines.
    Log,
    /// Nothing.
    None,
}

/// Outputs.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct OutputSettings {
    /// VTU snapshots during creep (besides end of loading and failure).
    pub vtu_snapshots: usize,
    /// SVG plots.
    pub plots: bool,
    /// Progress reporting.
    pub progress: Progress,
    /// Fit eq (2) and eq (7) to the creep curve.
    pub fit_creep_laws: bool,
    /// Cycles between rows of the post-failure stage.
    #[serde(default = "default_record_every")]
    pub post_failure_record_every: u64,
}

impl Default for OutputSettings {
    fn default() -> Self {
        OutputSettings {
            vtu_snapshots: 4,
            plots: true,
            progress: Progress::Auto,
            fit_creep_laws: true,
            post_failure_record_every: default_record_every(),
        }
    }
}

impl CreepScenario {
    /// The built-in default scenario.
    pub fn default_scenario() -> Self {
        parse(DEFAULT_SCENARIO, "<default scenario>").expect("the default scenario is valid")
    }

    /// The graded-creep preset ([`GRADED_SCENARIO`]).
    pub fn graded_scenario() -> Self {
        parse(GRADED_SCENARIO, "<graded scenario>").expect("the graded scenario is valid")
    }

    /// The specimen description this scenario asks for (preset + overrides), checked,
    /// or `None` when it names a specimen file. Overridden fields are named
    /// `specimen.overrides.<path>` in errors.
    pub fn specimen_spec(&self, origin: &str) -> Result<Option<SpecimenSpec>> {
        let s = &self.specimen;
        let v = Validator::new(origin).at("specimen");
        if s.file.is_some() {
            if !s.inline_materials.is_empty() || !s.materials.is_empty() {
                return Err(v.error(
                    "materials",
                    "not allowed with specimen.file (a specimen file is used as built); \
                     accepted: materials for a preset only",
                ));
            }
            if s.overrides.is_some() {
                return Err(v.error(
                    "overrides",
                    "not allowed with specimen.file (a specimen file is used as built); \
                     accepted: overrides of a preset only",
                ));
            }
            return Ok(None);
        }
        let mut spec = SpecimenSpec::preset(s.specimen_type, s.resolution);
        spec.seed = s.seed;
        if let Some(m) = s.rock_model {
            spec.rock_model = m;
        }
        for (k, m) in s.inline_materials.iter().enumerate() {
            m.validate(&format!("{origin}: specimen.inline_materials[{k}]"))?;
            m.apply(&mut spec);
        }
        match &s.overrides {
            Some(over) => {
                let mut base = toml::Table::try_from(&spec).expect("a spec serialises to TOML");
                merge(&mut base, over);
                let text = toml::to_string(&base).expect("a table serialises");
                spec = deserialize_toml(&text, origin, "specimen.overrides.")?;
                spec.check(&v.at("overrides"))?;
            }
            None => spec.check(&v)?,
        }
        Ok(Some(spec))
    }

    /// Check every field, the specimen description (preset and overrides) included;
    /// `origin` names the file. Uses the one validator of every description
    /// ([`crate::validate`]).
    pub fn validate(&self, origin: &str) -> Result<()> {
        let root = Validator::new(origin);
        if self.version != 1 {
            return Err(root.error(
                "version",
                format!("{} is not supported; accepted: 1", self.version),
            ));
        }
        self.specimen_spec(origin)?;
        self.ucs.check(&root.at("ucs"))?;
        self.creep.check(&root.at("creep"))?;
        if self.creep.load_strain_rate_per_s > self.ucs.strain_rate_per_s {
            return Err(root.at("creep").out_of_range(
                "load_strain_rate_per_s",
                self.creep.load_strain_rate_per_s,
                format!(
                    "> 0 and at most the UCS test's rate (ucs.strain_rate_per_s = {})",
                    self.ucs.strain_rate_per_s
                ),
            ));
        }
        self.monitor.check(&root.at("monitor"))?;
        self.output.check(&root.at("output"))?;
        Ok(())
    }
}

impl CreepSettings {
    /// Check every field at node `v`: 1 to [`MAX_ITEMS`] stages (each with exactly one
    /// stress, `stress_pa > 0` or a fraction of the UCS in `(0, 1)`, and a duration `> 0`
    /// that only the last may omit); load strain rate `> 0` (at most the UCS rate, checked
    /// by the scenario), servo speed `> 0` if given, wave crossings 0 to 100, post-failure
    /// strain 0 to 0.1, platen friction 0 to 10; load tolerance in `(0, 1)`; load
    /// steps 1 to [`MAX_STEPS`]; failure strain factor `> 1`; damping in `[0, 1)`; the PSC
    /// settings ([`validate::psc_settings`]).
    pub fn check(&self, v: &Validator) -> Result<()> {
        self.check_stages(v)?;
        v.real(
            "load_strain_rate_per_s",
            self.load_strain_rate_per_s,
            Range::POSITIVE,
        )?;
        v.opt_real("servo_v_max_m_s", self.servo_v_max_m_s, Range::POSITIVE)?;
        v.real(
            "eq_min_wave_crossings",
            self.eq_min_wave_crossings,
            Range::closed(0.0, 100.0),
        )?;
        v.real(
            "post_failure_strain",
            self.post_failure_strain,
            Range::closed(0.0, 0.1),
        )?;
        v.count(
            "post_failure_max_cycles",
            self.post_failure_max_cycles,
            1,
            MAX_STEPS,
        )?;
        v.opt_real(
            "platen_friction",
            self.platen_friction,
            Range::closed(0.0, 10.0),
        )?;
        v.real("load_tolerance", self.load_tolerance, Range::OPEN_UNIT)?;
        if let Some(t) = self.implicit_tolerance {
            v.real("implicit_tolerance", t, Range::closed(1e-14, 1e-3))?;
        }
        v.count("max_load_steps", self.max_load_steps, 1, MAX_STEPS)?;
        v.real(
            "failure_strain_factor",
            self.failure_strain_factor,
            Range::above(1.0),
        )?;
        v.real("damping", self.damping, Range::FRACTION)?;
        validate::psc_settings(&v.at("psc"), &self.psc)?;
        let vp = v.at("psc");
        vp.real(
            "max_ratio_limit",
            self.psc.max_ratio_limit,
            Range::OPEN_UNIT,
        )?;
        vp.count("min_eq_steps", self.psc.min_eq_steps, 1, MAX_STEPS)?;
        Ok(())
    }

    /// The stages at `v.stages`: 1 to [`MAX_ITEMS`], each with exactly one stress
    /// (`stress_pa > 0` or a fraction of the UCS in `(0, 1)`) and a duration `> 0` that
    /// only the last may omit.
    fn check_stages(&self, v: &Validator) -> Result<()> {
        let vs = v.at("stages");
        if self.stages.is_empty() {
            return Err(v.error("stages", "no stage given; accepted: one or more stages"));
        }
        v.len("stages", self.stages.len(), 1, MAX_ITEMS)?;
        let n = self.stages.len();
        for (k, st) in self.stages.iter().enumerate() {
            let vk = vs.item(k);
            match (st.stress_pa, st.stress_fraction_of_ucs) {
                (Some(_), Some(_)) | (None, None) => {
                    return Err(vk.error(
                        "stress_pa",
                        "give exactly one of stress_pa and stress_fraction_of_ucs",
                    ));
                }
                (Some(s), None) => {
                    vk.real("stress_pa", s, Range::POSITIVE)?;
                }
                (None, Some(x)) => {
                    if !Range::OPEN_UNIT.contains(x) {
                        return Err(vk.out_of_range(
                            "stress_fraction_of_ucs",
                            x,
                            "(0, 1), below the UCS",
                        ));
                    }
                }
            }
            match st.duration_s {
                Some(d) => {
                    vk.real("duration_s", d, Range::POSITIVE)?;
                }
                None if k + 1 < n => {
                    return Err(vk.error(
                        "duration_s",
                        "missing: every stage but the last needs a duration; accepted: > 0 s",
                    ));
                }
                None => {}
            }
        }
        Ok(())
    }
}

impl MonitorSettings {
    /// Check every field at node `v`: monitored rocks 0 to [`MAX_ITEMS`], lower portion
    /// in `(0, 1]`, at most [`MAX_ITEMS`] listed rocks.
    pub fn check(&self, v: &Validator) -> Result<()> {
        v.count("monitored_rocks", self.monitored_rocks as u64, 0, MAX_ITEMS)?;
        v.real("lower_portion", self.lower_portion, Range::UNIT)?;
        v.len("rocks", self.rocks.len(), 0, MAX_ITEMS)?;
        Ok(())
    }
}

impl OutputSettings {
    /// Check every field at node `v`: VTU snapshots 0 to 10⁴ (each is a file).
    pub fn check(&self, v: &Validator) -> Result<()> {
        v.count("vtu_snapshots", self.vtu_snapshots as u64, 0, 10_000)?;
        v.count(
            "post_failure_record_every",
            self.post_failure_record_every,
            1,
            MAX_STEPS,
        )?;
        Ok(())
    }
}

fn merge(base: &mut toml::Table, over: &toml::Table) {
    for (k, v) in over {
        match (base.get_mut(k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            _ => {
                base.insert(k.clone(), v.clone());
            }
        }
    }
}

/// Parse a scenario; `file` names it in errors.
pub fn parse(text: &str, file: &str) -> Result<CreepScenario> {
    let mut sc: CreepScenario = deserialize_toml(text, file, "")?;
    psc_defaults_from_creep(&mut sc, text, file)?;
    take_in_materials(&mut sc, file)?;
    sc.validate(file)?;
    Ok(sc)
}

/// The scenario's material files read (relative to the directory of `file`) and
/// appended to its inline materials.
fn take_in_materials(sc: &mut CreepScenario, file: &str) -> Result<()> {
    if sc.specimen.materials.is_empty() {
        return Ok(());
    }
    let v = Validator::new(file).at("specimen").at("materials");
    let dir = Path::new(file).parent().unwrap_or(Path::new(""));
    for (k, p) in std::mem::take(&mut sc.specimen.materials)
        .iter()
        .enumerate()
    {
        let path = dir.join(p);
        if !path.is_file() {
            return Err(v.item(k).error(
                "",
                format!(
                    "{} is not a readable file; accepted: a material file (TOML)",
                    path.display()
                ),
            ));
        }
        sc.specimen
            .inline_materials
            .push(crate::specimen::material_file::load(&path)?);
    }
    Ok(())
}

/// A `[creep.psc]` table that names only some fields: the others take the creep
/// experiment's defaults ([`default_psc`], as for an absent table), not the generic
/// [`PscSettings::default`] that serde fills them from (whose ratio limit, guards and
/// density scaling belong to the single-bond PSC runs).
fn psc_defaults_from_creep(sc: &mut CreepScenario, text: &str, file: &str) -> Result<()> {
    let given: toml::Table = deserialize_toml(text, file, "")?;
    let Some(keys) = given
        .get("creep")
        .and_then(|c| c.get("psc"))
        .and_then(|p| p.as_table())
    else {
        return Ok(());
    };
    let bad = |e: String| Error::Scenario {
        file: file.into(),
        field: "creep.psc".into(),
        message: e,
    };
    let mut merged = toml::Table::try_from(default_psc()).map_err(|e| bad(e.to_string()))?;
    let mine = toml::Table::try_from(&sc.creep.psc).map_err(|e| bad(e.to_string()))?;
    for k in keys.keys() {
        if let Some(v) = mine.get(k) {
            merged.insert(k.clone(), v.clone());
        }
    }
    sc.creep.psc = merged
        .try_into()
        .map_err(|e: toml::de::Error| bad(e.to_string()))?;
    Ok(())
}

/// Read a scenario file.
pub fn load(path: &Path) -> Result<CreepScenario> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    parse(&text, &path.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Oracle: the built-in default scenario's `[creep.psc]`. A table that names one
    /// field changes that field only.
    #[test]
    fn a_partial_psc_table_keeps_the_creep_defaults() {
        let d = CreepScenario::default_scenario();
        let (head, rest) = DEFAULT_SCENARIO.split_once("[creep.psc]").unwrap();
        let tail = &rest[rest.find("\n[").unwrap()..];
        let text =
            format!("{head}[creep.psc]\ncontrol = {{ mode = \"accuracy\", bound = 0.02 }}\n{tail}");
        let sc = parse(&text, "t.toml").unwrap();
        let mut want = d.creep.psc.clone();
        want.control = crate::dem::corrosion::StepControl::Accuracy { bound: 0.02 };
        assert_eq!(sc.creep.psc, want);
        // An absent table is the default one.
        let sc = parse(&format!("{head}{tail}"), "t.toml").unwrap();
        assert_eq!(sc.creep.psc, d.creep.psc);
    }

    #[test]
    fn graded_preset_is_the_default_but_for_its_rising_stages() {
        // Oracle: the built-in default scenario. The preset may differ only in its stages,
        // which rise, and the last of which runs until failure.
        let g = CreepScenario::graded_scenario();
        let mut d = CreepScenario::default_scenario();
        let f: Vec<f64> = g
            .creep
            .stages
            .iter()
            .map(|s| s.stress_fraction_of_ucs.unwrap())
            .collect();
        assert!(f.len() >= 3 && f.windows(2).all(|w| w[1] > w[0]), "{f:?}");
        let (last, rest) = g.creep.stages.split_last().unwrap();
        assert!(last.duration_s.is_none() && rest.iter().all(|s| s.duration_s.is_some()));
        d.creep.stages = g.creep.stages.clone();
        assert_eq!(g, d);
    }
}
