//! The study description (TOML) and its cases.
//!
//! ```toml
//! version = 1
//! name = "paper"                      # letters, digits, `_`, `-`, `.`
//! types = ["I", "II"]
//! seeds = [1, 2, 3, 4, 5]
//! resolutions = ["default"]           # "test", "default", "fine"
//! stress_fractions = [0.8]            # optional: one stage at this fraction of the UCS;
//!                                     # absent: the scenario's own stages
//! angle_from = ["axis", "horizontal"] # readings of joint_angles_deg (default ["axis"])
//! [joint_angles_deg]                  # per type; absent: the middle of the paper's range
//! I = [40.0, 50.0]
//! II = [60.0, 70.0]
//! [scenario]
//! base = "my_creep.toml"              # optional, relative to the study file; default:
//!                                     # the built-in creep scenario
//! overrides = { output = { vtu_snapshots = 0 } }  # any creep-scenario key, merged in
//! [findings]
//! alpha = 0.05                        # significance level of every verdict
//! bootstrap_resamples = 10000
//! bootstrap_seed = 1
//! equivalence_margin = 0.5            # TOST margin, a fraction of the Type-I mean
//! ```
//!
//! A case is one creep run: type × joint angle × seed × stress fraction × resolution.
//! **Joint-angle readings**: the paper's angles may be read from the specimen axis (the
//! crate's convention) or from the horizontal; `angle_from = "horizontal"` converts each
//! listed angle θ to the axis angle 90° − θ (65° from the horizontal is 25° from the
//! axis). Cases are made per axis angle, so a specimen both readings describe (Type-I's
//! 40° and 50° swap) is one case that belongs to both readings; the findings are
//! evaluated per reading.
//!
//! Every case's scenario is the base scenario, with the overrides merged in, then the
//! case's type, resolution, seed, joint angle (`specimen.overrides`, from the axis),
//! stress (one stage, if `stress_fractions` is given) and `output.progress = "none"`.
//! Unknown keys are rejected and every field is range-checked by the crate's one
//! validator ([`crate::validate`]); errors in the overrides are named
//! `scenario.overrides.<path>`.

use crate::error::{Error, Result};
use crate::io::input::creep_scenario::{self, CreepScenario};
use crate::procedure::creep::fnv1a;
use crate::specimen::spec::{AngleFrom, Resolution, SpecimenType};
use crate::validate::{MAX_ITEMS, Range, Validator, deserialize_toml};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Largest number of cases a study may describe.
pub const MAX_CASES: u64 = 100_000;

/// A study description.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StudySpec {
    /// Schema version (1).
    pub version: u32,
    /// Name (in the report).
    #[serde(default)]
    pub name: Option<String>,
    /// Specimen types.
    pub types: Vec<SpecimenType>,
    /// Joint angles per type, degrees, read as `angle_from` says.
    #[serde(default)]
    pub joint_angles_deg: JointAngles,
    /// Readings of the joint angles: `axis` and/or `horizontal`.
    #[serde(default = "axis_only")]
    pub angle_from: Vec<AngleFrom>,
    /// Seeds of genesis.
    #[serde(default = "seed_one")]
    pub seeds: Vec<u64>,
    /// Creep stresses as fractions of the UCS (one stage each); empty: the scenario's.
    #[serde(default)]
    pub stress_fractions: Vec<f64>,
    /// Resolutions.
    #[serde(default = "default_resolution")]
    pub resolutions: Vec<Resolution>,
    /// The creep scenario every case starts from.
    #[serde(default)]
    pub scenario: ScenarioSource,
    /// Settings of the findings' statistics.
    #[serde(default)]
    pub findings: FindingSettings,
}

fn axis_only() -> Vec<AngleFrom> {
    vec![AngleFrom::Axis]
}
fn seed_one() -> Vec<u64> {
    vec![1]
}
fn default_resolution() -> Vec<Resolution> {
    vec![Resolution::Default]
}

/// Joint angles per type.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct JointAngles {
    /// Type-I angles.
    #[serde(rename = "I", default)]
    pub type_i: Vec<f64>,
    /// Type-II angles.
    #[serde(rename = "II", default)]
    pub type_ii: Vec<f64>,
}

/// The base creep scenario and the overrides merged into it.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSource {
    /// A creep scenario file (relative to the study file); none: the built-in default.
    #[serde(default)]
    pub base: Option<PathBuf>,
    /// Any creep-scenario keys, merged into the base.
    #[serde(default)]
    pub overrides: Option<toml::Table>,
}

/// Settings of the findings' statistics.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct FindingSettings {
    /// Significance level of the verdicts (one-sided tests), in (0, 0.5).
    pub alpha: f64,
    /// Bootstrap resamples, 100 to 10⁷.
    pub bootstrap_resamples: u64,
    /// Seed of the bootstrap.
    pub bootstrap_seed: u64,
    /// Margin of the equivalence test of a between-type measure that is not resolved,
    /// as a fraction of the Type-I mean, in (0, 10] ([`super::power`]).
    pub equivalence_margin: f64,
}

impl Default for FindingSettings {
    fn default() -> Self {
        FindingSettings {
            alpha: 0.05,
            bootstrap_resamples: 10_000,
            bootstrap_seed: 1,
            equivalence_margin: 0.5,
        }
    }
}

/// One case of a study: one creep run.
#[derive(Clone, Debug, Serialize)]
pub struct Case {
    /// Folder name under `cases/` (sorts the rows).
    pub name: String,
    /// Specimen type.
    pub specimen_type: SpecimenType,
    /// Joint angle from the specimen axis, degrees.
    pub joint_angle_axis_deg: f64,
    /// The readings whose angle lists give this case.
    pub readings: Vec<AngleFrom>,
    /// Seed of genesis.
    pub seed: u64,
    /// Creep stress as a fraction of the UCS (none: the scenario's stages).
    pub stress_fraction: Option<f64>,
    /// Resolution.
    pub resolution: Resolution,
    /// Specimen height, m.
    pub height_m: f64,
    /// FNV-1a hash of the scenario's TOML (as the creep summary's `scenario_hash`).
    pub scenario_hash: String,
    /// Cases with the same key share one genesis and UCS.
    pub specimen_key: String,
    /// The case's creep scenario.
    #[serde(skip)]
    pub scenario: CreepScenario,
}

/// The label of a reading.
pub fn reading_label(r: AngleFrom) -> &'static str {
    match r {
        AngleFrom::Axis => "axis",
        AngleFrom::Horizontal => "horizontal",
    }
}

/// The label of a resolution.
pub fn resolution_label(r: Resolution) -> &'static str {
    match r {
        Resolution::Test => "test",
        Resolution::Default => "default",
        Resolution::Fine => "fine",
    }
}

/// A study read from a file: the description, where it came from, and the merged base
/// scenario (base file and overrides) as a TOML table.
#[derive(Clone, Debug)]
pub struct Study {
    /// The description.
    pub spec: StudySpec,
    /// The file (for errors).
    pub origin: String,
    /// The base scenario with the overrides merged in.
    pub base: toml::Table,
}

/// Parse a study description; `file` names it in errors, `dir` resolves `scenario.base`.
pub fn parse(text: &str, file: &str, dir: &Path) -> Result<Study> {
    let spec: StudySpec = deserialize_toml(text, file, "")?;
    spec.check(&Validator::new(file))?;
    let v = Validator::new(file).at("scenario");
    let base_sc = match &spec.scenario.base {
        Some(p) => {
            let p = if p.is_absolute() {
                p.clone()
            } else {
                dir.join(p)
            };
            if !p.exists() {
                return Err(v.error(
                    "base",
                    format!(
                        "{} does not exist; accepted: a creep scenario file",
                        p.display()
                    ),
                ));
            }
            creep_scenario::load(&p)?
        }
        None => CreepScenario::default_scenario(),
    };
    let mut base = toml::Table::try_from(&base_sc).expect("a scenario serialises");
    if let Some(o) = &spec.scenario.overrides {
        merge(&mut base, o);
        let text = toml::to_string(&base).expect("a table serialises");
        let sc: CreepScenario = deserialize_toml(&text, file, "scenario.overrides.")?;
        sc.validate(file).map_err(prefix_overrides)?;
    }
    let specimen = base.get("specimen").and_then(|s| s.as_table());
    if specimen.is_some_and(|s| s.contains_key("file")) {
        return Err(v.error(
            "overrides.specimen.file",
            "not allowed in a study (a study builds its specimens); accepted: a preset",
        ));
    }
    let study = Study {
        spec,
        origin: file.to_string(),
        base,
    };
    study.cases()?;
    Ok(study)
}

/// Read a study file.
pub fn load(path: &Path) -> Result<Study> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    parse(&text, &path.display().to_string(), dir)
}

/// Name a scenario error's field under `scenario.overrides.`.
fn prefix_overrides(e: Error) -> Error {
    match e {
        Error::Scenario {
            file,
            field,
            message,
        } => {
            let field = if field == "<document>" {
                "scenario.overrides".to_string()
            } else if field.starts_with("scenario.") {
                field
            } else {
                format!("scenario.overrides.{field}")
            };
            Error::Scenario {
                file,
                field,
                message,
            }
        }
        other => other,
    }
}

/// Merge `over` into `base` key by key (tables recursively, other values replaced).
pub fn merge(base: &mut toml::Table, over: &toml::Table) {
    for (k, v) in over {
        match (base.get_mut(k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            _ => {
                base.insert(k.clone(), v.clone());
            }
        }
    }
}

impl StudySpec {
    /// The name, if given: 1 to 100 letters, digits, `_`, `-`, `.`.
    fn check_name(&self, v: &Validator) -> Result<()> {
        if let Some(n) = &self.name
            && (n.is_empty()
                || n.len() > 100
                || !n
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.')))
        {
            Err(v.error(
                "name",
                format!("{n:?} is not accepted; accepted: 1 to 100 letters, digits, `_`, `-`, `.`"),
            ))
        } else {
            Ok(())
        }
    }

    /// The number of cases (saturating): per type its joint angles (at least one) times
    /// the readings, times the seeds, stress fractions (at least one) and resolutions.
    fn case_count(&self) -> u64 {
        let n_angles = |t: SpecimenType| {
            let l = match t {
                SpecimenType::I => self.joint_angles_deg.type_i.len(),
                SpecimenType::II => self.joint_angles_deg.type_ii.len(),
            };
            l.max(1) as u64
        };
        self.types
            .iter()
            .map(|&t| n_angles(t) * self.angle_from.len() as u64)
            .sum::<u64>()
            .saturating_mul(self.seeds.len() as u64)
            .saturating_mul(self.stress_fractions.len().max(1) as u64)
            .saturating_mul(self.resolutions.len() as u64)
    }

    /// Check every field at node `v`: version 1; 1 or 2 distinct types, angle readings
    /// and resolutions (1 to 3); 1 to [`MAX_ITEMS`] seeds, distinct; each joint angle in
    /// `[0, 90]` degrees; each stress fraction in `(0, 1)`; at most [`MAX_CASES`] cases;
    /// the name of letters, digits, `_`, `-`, `.` (1 to 100); the findings' level in
    /// `(0, 0.5)`, resamples 100 to 10⁷ and the equivalence margin in `(0, 10]`.
    pub fn check(&self, v: &Validator) -> Result<()> {
        if self.version != 1 {
            return Err(v.error(
                "version",
                format!("{} is not supported; accepted: 1", self.version),
            ));
        }
        self.check_name(v)?;
        v.len("types", self.types.len(), 1, 2)?;
        distinct(v, "types", &self.types)?;
        v.len("angle_from", self.angle_from.len(), 1, 2)?;
        distinct(v, "angle_from", &self.angle_from)?;
        v.len("resolutions", self.resolutions.len(), 1, 3)?;
        distinct(v, "resolutions", &self.resolutions)?;
        v.len("seeds", self.seeds.len(), 1, MAX_ITEMS)?;
        distinct(v, "seeds", &self.seeds)?;
        let va = v.at("joint_angles_deg");
        for (name, list) in [
            ("I", &self.joint_angles_deg.type_i),
            ("II", &self.joint_angles_deg.type_ii),
        ] {
            va.len(name, list.len(), 0, MAX_ITEMS)?;
            let vl = va.at(name);
            for (k, a) in list.iter().enumerate() {
                vl.item(k).real("", *a, Range::closed(0.0, 90.0))?;
            }
        }
        v.len(
            "stress_fractions",
            self.stress_fractions.len(),
            0,
            MAX_ITEMS,
        )?;
        let vs = v.at("stress_fractions");
        for (k, f) in self.stress_fractions.iter().enumerate() {
            if !Range::OPEN_UNIT.contains(*f) {
                return Err(vs.item(k).out_of_range(
                    "",
                    crate::validate::num(*f),
                    "(0, 1), below the UCS",
                ));
            }
        }
        let cases = self.case_count();
        if cases > MAX_CASES {
            return Err(v.error(
                "seeds",
                format!(
                    "the study has {cases} cases, out of range; accepted: at most {MAX_CASES} cases"
                ),
            ));
        }
        let vf = v.at("findings");
        vf.real("alpha", self.findings.alpha, Range::open(0.0, 0.5))?;
        vf.count(
            "bootstrap_resamples",
            self.findings.bootstrap_resamples,
            100,
            10_000_000,
        )?;
        vf.real(
            "equivalence_margin",
            self.findings.equivalence_margin,
            Range::open_closed(0.0, 10.0),
        )?;
        Ok(())
    }
}

fn distinct<T: PartialEq + std::fmt::Debug>(v: &Validator, name: &str, list: &[T]) -> Result<()> {
    for (k, x) in list.iter().enumerate() {
        if list[..k].contains(x) {
            return Err(v.at(name).item(k).error(
                "",
                format!("{x:?} is listed twice; accepted: distinct entries"),
            ));
        }
    }
    Ok(())
}

/// An angle rounded to 1e-6 degrees (so 90 − 62.3 prints as 27.7).
fn tidy(a: f64) -> f64 {
    (a * 1e6).round() / 1e6
}

impl Study {
    /// Every case, sorted by name.
    pub fn cases(&self) -> Result<Vec<Case>> {
        let s = &self.spec;
        let mut cases: Vec<Case> = Vec::new();
        for &t in &s.types {
            let (lo, hi) = t.angle_range_deg();
            let listed = match t {
                SpecimenType::I => &s.joint_angles_deg.type_i,
                SpecimenType::II => &s.joint_angles_deg.type_ii,
            };
            let listed = if listed.is_empty() {
                vec![0.5 * (lo + hi)]
            } else {
                listed.clone()
            };
            // Axis angles with the readings that give them, in first-seen order.
            let mut angles: Vec<(f64, Vec<AngleFrom>)> = Vec::new();
            for &r in &s.angle_from {
                for &a in &listed {
                    let axis = tidy(match r {
                        AngleFrom::Axis => a,
                        AngleFrom::Horizontal => 90.0 - a,
                    });
                    match angles.iter_mut().find(|x| x.0 == axis) {
                        Some(x) => {
                            if !x.1.contains(&r) {
                                x.1.push(r)
                            }
                        }
                        None => angles.push((axis, vec![r])),
                    }
                }
            }
            for &res in &s.resolutions {
                for (angle, readings) in &angles {
                    for &seed in &s.seeds {
                        let fractions: Vec<Option<f64>> = if s.stress_fractions.is_empty() {
                            vec![None]
                        } else {
                            s.stress_fractions.iter().map(|f| Some(*f)).collect()
                        };
                        for f in fractions {
                            cases.push(self.case(t, res, *angle, readings.clone(), seed, f)?);
                        }
                    }
                }
            }
        }
        cases.sort_by(|a, b| a.name.cmp(&b.name));
        for w in cases.windows(2) {
            if w[0].name == w[1].name {
                return Err(Error::scenario(
                    &self.origin,
                    "stress_fractions",
                    format!(
                        "two cases are both named {}; accepted: distinct stress fractions",
                        w[0].name
                    ),
                ));
            }
        }
        Ok(cases)
    }

    fn case(
        &self,
        t: SpecimenType,
        res: Resolution,
        angle: f64,
        readings: Vec<AngleFrom>,
        seed: u64,
        fraction: Option<f64>,
    ) -> Result<Case> {
        let mut tab = self.base.clone();
        let sp = table(&mut tab, "specimen");
        sp.insert("type".into(), t.label().into());
        sp.insert("resolution".into(), resolution_label(res).into());
        sp.insert("seed".into(), toml::Value::Integer(seed as i64));
        let ov = table(sp, "overrides");
        ov.insert("joint_angle_deg".into(), toml::Value::Float(angle));
        ov.insert("angle_from".into(), "axis".into());
        if let Some(f) = fraction {
            let mut st = toml::Table::new();
            st.insert("stress_fraction_of_ucs".into(), toml::Value::Float(f));
            table(&mut tab, "creep").insert(
                "stages".into(),
                toml::Value::Array(vec![toml::Value::Table(st)]),
            );
        }
        table(&mut tab, "output").insert("progress".into(), "none".into());
        let text = toml::to_string(&tab).expect("a table serialises");
        let name = format!(
            "{}-a{}-s{}{}-{}",
            t.label(),
            angle,
            seed,
            fraction.map_or(String::new(), |f| format!("-f{f}")),
            resolution_label(res)
        );
        let origin = format!("{} (case {name})", self.origin);
        let scenario: CreepScenario = deserialize_toml(&text, &origin, "")?;
        scenario.validate(&origin)?;
        let spec = scenario
            .specimen_spec(&origin)?
            .expect("a study case has a preset specimen");
        let hash = crate::procedure::creep::cache::scenario_hash(&scenario, &origin);
        let key = fnv1a(&format!(
            "{}{}",
            toml::to_string(&scenario.specimen).expect("serialises"),
            serde_json::to_string(&scenario.ucs).expect("serialises")
        ));
        Ok(Case {
            name,
            specimen_type: t,
            joint_angle_axis_deg: angle,
            readings,
            seed,
            stress_fraction: fraction,
            resolution: res,
            height_m: spec.height_m,
            scenario_hash: hash,
            specimen_key: key,
            scenario,
        })
    }

    /// The description as written into a study folder: the same cases, with the merged
    /// base scenario in `base_scenario.toml` beside it.
    pub fn resolved(&self) -> (String, String) {
        let mut spec = self.spec.clone();
        spec.scenario = ScenarioSource {
            base: Some(PathBuf::from("base_scenario.toml")),
            overrides: None,
        };
        (
            toml::to_string(&spec).expect("a study serialises"),
            toml::to_string(&self.base).expect("a table serialises"),
        )
    }

    /// Write `study.toml` and `base_scenario.toml` into `dir`.
    pub fn write_resolved(&self, dir: &Path) -> Result<()> {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let (s, b) = self.resolved();
        for (name, text) in [("study.toml", s), ("base_scenario.toml", b)] {
            let p = dir.join(name);
            std::fs::write(&p, text).map_err(|e| Error::io(&p, e))?;
        }
        Ok(())
    }
}

/// The sub-table `name` of `t`, created if missing.
fn table<'a>(t: &'a mut toml::Table, name: &str) -> &'a mut toml::Table {
    if !t.get(name).is_some_and(|v| v.is_table()) {
        t.insert(name.into(), toml::Value::Table(toml::Table::new()));
    }
    t.get_mut(name)
        .and_then(|v| v.as_table_mut())
        .expect("just made a table")
}
