//! PSC time-scale calibration (`backfill-creep calibrate-psc`): the β₂ at which a
//! specimen fails at a given stress in a target PSC time.
//!
//! Potyondy (2007), eq. (12)-(13): a bond's diameter shrinks at `β₁ exp(β₂ σ̄/σ̄_c)`, so
//! under psc.fis step control a bond that must lose `ΔD` of its diameter at a frozen
//! stress ratio `ρ = σ̄/σ̄_c` fails after `t = ΔD / (β₁ e^{β₂ ρ})`, and
//!
//! ```text
//! ln t_f = ln(ΔD/β₁) − ρ_eff β₂
//! ```
//!
//! for the specimen, with `ρ_eff` an effective stress ratio of the bonds that decide
//! failure. β₁ is Table 1's, β₂ is the paper's unstated parameter, so β₂ sets the time
//! scale. Single runs are chaotic (seeds spread t_f about tenfold), so the calibration
//! never bisects on single runs:
//!
//! 1. **Pilot** (unless a β₂ grid is given): the first seed at the scenario's β₂ and at
//!    that + 20; their slope predicts the β₂ at the target.
//! 2. **Grid**: 5 values centred on the prediction, one `1/ρ̂` apart (t_f about e-fold
//!    per step, e⁴ over the grid), every seed at every value.
//! 3. **Fit**: ordinary least squares of ln t_f on β₂ over the grid trials that failed,
//!    inverted at the target: `β₂* = (ln T − a)/b`. Its standard error follows from the
//!    fit's covariance (delta method); the seed scatter `s/|b|` (s the residual standard
//!    deviation) says how far one specimen's own β₂ spreads.
//! 4. **Verification**: every seed at `β₂*` rounded to 0.1: the geometric and arithmetic
//!    seed means of t_f against the target; optionally the other specimen type too.
//! 5. **A lab record of two fractions or more** ([`lab`]): the grid at every other lab
//!    fraction too, β₂ and β₁ by least squares on the grid lines, and the verification
//!    at every lab fraction instead of step 4.
//!
//! β₂ is set on every bond material with PSC (cement-tailings matrix and interface,
//! phyllite rock clusters), in the trial scenario's `[specimen.overrides]` (so its
//! scenario hash differs) and in the specimen's state. Trials share their seed's
//! specimen and UCS (β₂ changes neither), run without post-failure stage, plots, fits or
//! snapshots, and run in parallel over `jobs` threads; each trial is single-threaded and
//! deterministic, so the results do not depend on `jobs`.
//!
//! Outputs in the calibration folder: `trials.csv` (every trial), `calibration.json`
//! (fit, β₂*, verification), `calibration.svg` (ln t_f against β₂ with the fitted line
//! and the target), the specimens' caches under `specimens/`, and each trial's folder
//! under `trials/` with its `trial.json` once it has finished: a calibration run again
//! into the folder takes a finished trial from it (same scenario hash and build) and
//! resumes an unfinished one from its creep checkpoint, so an interrupted calibration
//! (or one given more seeds or lab fractions) costs only what is new.

use crate::error::{Error, Result};
use crate::io::input::creep_scenario::{CreepScenario, Progress, StageSpec};
use crate::io::output::calibration::write_outputs;
use crate::procedure::creep::{CreepJob, obtain_specimen, obtain_ucs};
use crate::procedure::parallel::map;
use crate::results::calibration::{
    Calibration, CurveComparison, LabCalibration, LabVerification, SeedMeans, Trial,
};
use crate::results::ucs::UcsResult;
use crate::specimen::genesis::Specimen;
use crate::specimen::spec::SpecimenType;
use crate::stats::{LineFit, fit_line};
use crate::validate::{MAX_ITEMS, Range};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

pub mod curve;
pub mod lab;
use std::time::Instant;

/// Step of the pilot pair and the default grid width in β₂ when the pilot gives no
/// usable slope.
const PILOT_STEP: f64 = 20.0;
/// Points of the grid.
const GRID_POINTS: usize = 5;

/// What to calibrate.
#[derive(Clone, Debug)]
pub struct CalibrationSettings {
    /// The base scenario: specimen type, resolution, rock model, UCS, creep settings.
    /// Its stages are replaced by one stage at `stress_fraction` until failure.
    pub base: CreepScenario,
    /// Creep stress as a fraction of each specimen's UCS.
    pub stress_fraction: f64,
    /// Target time to failure in PSC time, s.
    pub target_time_s: f64,
    /// Seeds of genesis.
    pub seeds: Vec<u64>,
    /// The β₂ grid; none: pilot pair, then a grid around its prediction.
    pub beta2_grid: Option<Vec<f64>>,
    /// Parallel trials.
    pub jobs: usize,
    /// Run every seed at the calibrated β₂ afterwards.
    pub verify: bool,
    /// Also run the other specimen type at the calibrated β₂.
    pub other_type: bool,
    /// A laboratory creep record ([`lab`]): with tests at two or more fractions, β₁ is
    /// fitted besides β₂, and the verification runs every lab fraction. The caller sets
    /// `stress_fraction` and `target_time_s` to [`lab::reference`]'s.
    pub lab: Option<Vec<lab::LabTest>>,
    /// A lab creep curve ([`curve`]) to compare with the lab verification's runs at its
    /// fraction (the reference fraction if its file names none).
    pub lab_curve: Option<curve::Curve>,
}

impl CalibrationSettings {
    /// Check every field, naming it as the command line does: `--stress-fraction` in
    /// (0, 1), `--target-time` > 0 (finite), 1 to [`MAX_ITEMS`] `--seeds`, `--jobs` 1 to
    /// 256, `--beta2` values in [0, 500]; the base scenario as every creep scenario.
    pub fn check(&self, origin: &str) -> Result<()> {
        self.base.validate(origin)?;
        let bad = |name: &str, v: String, range: &str| {
            Err(Error::argument(
                name,
                format!("{v} is out of range; accepted: {range}"),
            ))
        };
        if !Range::OPEN_UNIT.contains(self.stress_fraction) {
            return bad(
                "--stress-fraction",
                self.stress_fraction.to_string(),
                "(0, 1)",
            );
        }
        if !(self.target_time_s.is_finite() && self.target_time_s > 0.0) {
            return bad(
                "--target-time",
                self.target_time_s.to_string(),
                "> 0 s, finite",
            );
        }
        check_seeds_and_jobs(&self.seeds, self.jobs)?;
        if let Some(g) = &self.beta2_grid {
            if g.is_empty() || g.len() as u64 > MAX_ITEMS {
                return bad(
                    "--beta2",
                    format!("{} values", g.len()),
                    &format!("1 to {MAX_ITEMS} values"),
                );
            }
            for (k, b) in g.iter().enumerate() {
                if !(0.0..=500.0).contains(b) {
                    return bad(
                        &format!("--beta2 (value {})", k + 1),
                        b.to_string(),
                        "0 to 500",
                    );
                }
            }
        }
        Ok(())
    }
}

/// The seeds and the parallel trials of a calibration (`calibrate-psc`,
/// `calibrate-static`), named as the command line does: 1 to [`MAX_ITEMS`] `--seeds`,
/// `--jobs` 1 to 256.
pub(crate) fn check_seeds_and_jobs(seeds: &[u64], jobs: usize) -> Result<()> {
    if seeds.is_empty() || seeds.len() as u64 > MAX_ITEMS {
        return Err(Error::argument(
            "--seeds",
            format!(
                "{} is out of range; accepted: 1 to {MAX_ITEMS} seeds",
                seeds.len()
            ),
        ));
    }
    if !(1..=256).contains(&jobs) {
        return Err(Error::argument(
            "--jobs",
            format!("{jobs} is out of range; accepted: 1 to 256"),
        ));
    }
    Ok(())
}

/// Parse a duration: a number of seconds, or a number with a unit `s`, `min` (or `m`, as
/// GNU `sleep` reads it), `h`, `d`, `yr` (365.25 d), e.g. `1d`, `12h`,
/// `90min`, `3.6e3s`.
pub fn parse_duration(text: &str) -> std::result::Result<f64, String> {
    let t = text.trim();
    let units = [
        ("min", 60.0),
        ("yr", 365.25 * 86_400.0),
        ("m", 60.0),
        ("s", 1.0),
        ("h", 3600.0),
        ("d", 86_400.0),
    ];
    let (num, scale) = units
        .iter()
        .find_map(|(u, s)| t.strip_suffix(u).map(|n| (n.trim(), *s)))
        .unwrap_or((t, 1.0));
    let x: f64 = num.parse().map_err(|_| {
        format!("`{text}` is not a duration; accepted: e.g. 86400, 3600s, 90min, 12h, 1d, 2yr")
    })?;
    let s = x * scale;
    if !(s.is_finite() && s > 0.0) {
        return Err(format!(
            "`{text}` is out of range; accepted: a finite duration > 0"
        ));
    }
    Ok(s)
}

/// One seed's specimen and UCS, shared by its trials.
struct Prepared {
    specimen: Specimen,
    ucs: UcsResult,
}

fn type_dir(t: SpecimenType) -> &'static str {
    match t {
        SpecimenType::I => "type-I",
        SpecimenType::II => "type-II",
    }
}

/// The scenario of one trial: the base with one stage at the fraction, β₂ set on every
/// PSC bond material, and the cheap outputs.
fn trial_scenario(
    base: &CreepScenario,
    t: SpecimenType,
    seed: u64,
    fraction: f64,
    beta2: Option<f64>,
    beta1: Option<[f64; 2]>,
) -> CreepScenario {
    let mut sc = base.clone();
    sc.specimen.specimen_type = t;
    sc.specimen.seed = seed;
    sc.creep.stages = vec![StageSpec {
        stress_pa: None,
        stress_fraction_of_ucs: Some(fraction),
        duration_s: None,
    }];
    sc.creep.post_failure_strain = 0.0;
    sc.output.plots = false;
    sc.output.fit_creep_laws = false;
    sc.output.vtu_snapshots = 0;
    sc.output.progress = Progress::None;
    if let Some(b) = beta2 {
        set_psc_overrides(&mut sc, b, beta1);
    }
    sc
}

/// Put β₂ (and the β₁ of the cement-tailings and phyllite bonds) into the scenario's
/// `[specimen.overrides]`, merged into what it holds there.
fn set_psc_overrides(sc: &mut CreepScenario, b: f64, beta1: Option<[f64; 2]>) {
    {
        let mut over = sc.specimen.overrides.clone().unwrap_or_default();
        for key in ["cement_bond", "phyllite_bond"] {
            let mut psc = toml::Table::new();
            psc.insert("beta2".into(), toml::Value::Float(b));
            let mut bond = match over.get(key) {
                Some(toml::Value::Table(t)) => t.clone(),
                _ => toml::Table::new(),
            };
            if let Some(b1) = beta1 {
                let v = if key == "cement_bond" { b1[0] } else { b1[1] };
                psc.insert("beta1_m_s".into(), toml::Value::Float(v));
            }
            match bond.get_mut("psc") {
                Some(toml::Value::Table(p)) => {
                    for (k, v) in psc {
                        p.insert(k, v);
                    }
                }
                _ => {
                    bond.insert("psc".into(), toml::Value::Table(psc));
                }
            }
            over.insert(key.into(), toml::Value::Table(bond));
        }
        sc.specimen.overrides = Some(over);
    }
}

/// Set β₂ on every bond material of `specimen` that has PSC, and multiply its β₁ by
/// `e^{ln_beta1_scale}` (none: β₁ untouched, bit for bit). Returns the β₁ of the
/// cement-tailings and phyllite bonds of its description after the change.
fn set_psc(specimen: &mut Specimen, beta2: f64, ln_beta1_scale: Option<f64>) -> [f64; 2] {
    let scale = ln_beta1_scale.map(f64::exp);
    for m in &mut specimen.world.bond_materials {
        if let Some(p) = &mut m.psc {
            p.beta2 = beta2;
            if let Some(s) = scale {
                p.beta1_m_s *= s;
            }
        }
    }
    let mut b1 = [0.0; 2];
    for (k, m) in [
        &mut specimen.spec.cement_bond,
        &mut specimen.spec.phyllite_bond,
    ]
    .into_iter()
    .enumerate()
    {
        if let Some(p) = &mut m.psc {
            p.beta2 = beta2;
            if let Some(s) = scale {
                p.beta1_m_s *= s;
            }
            b1[k] = p.beta1_m_s;
        }
    }
    b1
}

/// One trial to run.
#[derive(Clone, Copy, Debug)]
struct Plan {
    role: &'static str,
    specimen_type: SpecimenType,
    beta2: f64,
    seed: u64,
    /// Stress over the specimen's UCS.
    fraction: f64,
    /// ln of the factor on β₁ (none: Table 1's, or the scenario's).
    ln_beta1_scale: Option<f64>,
}

impl Plan {
    fn at(role: &'static str, t: SpecimenType, beta2: f64, seed: u64, fraction: f64) -> Self {
        Plan {
            role,
            specimen_type: t,
            beta2,
            seed,
            fraction,
            ln_beta1_scale: None,
        }
    }
}

/// A finished trial's record in its folder: its scenario hash and build, and the
/// trial. A calibration run again into the same folder (after an interruption, or with
/// more seeds or lab fractions) takes a trial from it instead of running it again when
/// both match; a trial that was running when it stopped resumes from its creep
/// checkpoint.
const TRIAL_FILE: &str = "trial.json";

#[derive(serde::Serialize, serde::Deserialize)]
struct StoredTrial {
    key: String,
    trial: Trial,
}

/// The stored trial at `path` if its key is `key` and it is the trial `pl` asks for
/// (anything else, a missing or unreadable file included: none, and the trial runs),
/// in `pl`'s role.
fn read_trial(path: &Path, key: &str, pl: &Plan) -> Option<Trial> {
    let text = std::fs::read_to_string(path).ok()?;
    let s: StoredTrial = serde_json::from_str(&text).ok()?;
    let mut t = s.trial;
    // The same scenario run in another role (a verification at a grid value) is the
    // same run.
    t.role = pl.role.into();
    (s.key == key && t.beta2 == pl.beta2 && t.seed == pl.seed && t.stress_fraction == pl.fraction)
        .then_some(t)
}

fn write_trial(path: &Path, key: &str, trial: &Trial) -> Result<()> {
    let s = StoredTrial {
        key: key.into(),
        trial: trial.clone(),
    };
    std::fs::write(
        path,
        serde_json::to_string_pretty(&s).expect("a trial serialises"),
    )
    .map_err(|e| Error::io(path, e))
}

/// The calibration job: state shared by its phases.
struct Job<'a> {
    set: &'a CalibrationSettings,
    origin: &'a str,
    out: &'a Path,
    t0: Instant,
    /// (type, seed) -> prepared specimen.
    prepared: Vec<((SpecimenType, u64), Prepared)>,
}

/// The prepared specimen of `key` (prepared before any trial runs on it).
fn find_prepared(
    prepared: &[((SpecimenType, u64), Prepared)],
    key: (SpecimenType, u64),
) -> &Prepared {
    &prepared
        .iter()
        .find(|(k, _)| *k == key)
        .expect("prepared")
        .1
}

impl Job<'_> {
    fn log(&self, msg: &str) {
        eprintln!(
            "[{:7.1} s] calibrate-psc: {msg}",
            self.t0.elapsed().as_secs_f64()
        );
    }

    /// Build (or read from the cache) the specimens and UCS of `keys` not prepared yet.
    fn prepare(&mut self, keys: &[(SpecimenType, u64)]) -> Result<()> {
        let mut todo: Vec<(SpecimenType, u64)> = Vec::new();
        for k in keys {
            if !todo.contains(k) && !self.prepared.iter().any(|(p, _)| p == k) {
                todo.push(*k);
            }
        }
        if todo.is_empty() {
            return Ok(());
        }
        self.log(&format!(
            "{} specimen(s) and their UCS (or from the cache in {})",
            todo.len(),
            self.out.join("specimens").display()
        ));
        let (set, origin, out) = (self.set, self.origin, self.out);
        let results = map(&todo, set.jobs, |&(t, seed)| -> Result<Prepared> {
            let sc = trial_scenario(&set.base, t, seed, set.stress_fraction, None, None);
            let dir = out
                .join("specimens")
                .join(format!("{}-seed-{seed}", type_dir(t)));
            std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
            let specimen = obtain_specimen(&sc, origin, &dir)?;
            let ucs = obtain_ucs(&sc, &specimen, &dir)?;
            Ok(Prepared { specimen, ucs })
        });
        for (k, r) in todo.into_iter().zip(results) {
            let p = r?;
            self.log(&format!(
                "type {} seed {}: UCS {:.3} MPa",
                k.0.label(),
                k.1,
                p.ucs.peak_stress_pa / 1e6
            ));
            self.prepared.push((k, p));
        }
        Ok(())
    }

    /// Run trials.
    fn run(&mut self, plan: &[Plan]) -> Result<Vec<Trial>> {
        let keys: Vec<(SpecimenType, u64)> =
            plan.iter().map(|p| (p.specimen_type, p.seed)).collect();
        self.prepare(&keys)?;
        self.log(&format!(
            "{} trial(s) on {} thread(s)",
            plan.len(),
            self.set.jobs
        ));
        let (set, origin, out, t0) = (self.set, self.origin, self.out, self.t0);
        let prepared = &self.prepared;
        let done = AtomicUsize::new(0);
        let results = map(plan, set.jobs, |pl| -> Result<Trial> {
            let (role, t, b, seed) = (pl.role, pl.specimen_type, pl.beta2, pl.seed);
            let start = Instant::now();
            let p = find_prepared(prepared, (t, seed));
            let mut specimen = p.specimen.clone();
            let b1 = set_psc(&mut specimen, b, pl.ln_beta1_scale);
            let sc = trial_scenario(
                &set.base,
                t,
                seed,
                pl.fraction,
                Some(b),
                pl.ln_beta1_scale.map(|_| b1),
            );
            let name = if pl.fraction == set.stress_fraction && pl.ln_beta1_scale.is_none() {
                format!("{}-beta2-{b}-seed-{seed}", type_dir(t))
            } else {
                format!(
                    "{}-beta2-{b}-f{}-beta1x{:.4}-seed-{seed}",
                    type_dir(t),
                    pl.fraction,
                    pl.ln_beta1_scale.unwrap_or(0.0).exp()
                )
            };
            let dir = out.join("trials").join(&name);
            let key = format!(
                "{}:{}",
                crate::procedure::creep::cache::scenario_hash(&sc, origin),
                crate::procedure::creep::checkpoint::source_hash()
            );
            let stored = dir.join(TRIAL_FILE);
            if let Some(trial) = read_trial(&stored, &key, pl) {
                let n = done.fetch_add(1, Ordering::SeqCst) + 1;
                eprintln!(
                    "[{:7.1} s] calibrate-psc: trial {n}/{}: {role} type {} β₂ {b} seed {seed}: \
                     done in an earlier sitting ({})",
                    t0.elapsed().as_secs_f64(),
                    plan.len(),
                    t.label(),
                    stored.display()
                );
                return Ok(trial);
            }
            let run = CreepJob::new(&sc, origin, &dir)
                .on(specimen, p.ucs.clone())
                .run()?;
            let s = &run.summary;
            let trial = Trial {
                role: role.into(),
                specimen_type: t.label().into(),
                beta2: b,
                seed,
                failure_time_s: s.failure_time_s,
                status: s.status.to_string(),
                stress_fraction: pl.fraction,
                beta1_scale: pl.ln_beta1_scale.map_or(1.0, f64::exp),
                stress_pa: pl.fraction * p.ucs.peak_stress_pa,
                ucs_pa: p.ucs.peak_stress_pa,
                corrosion_steps: s.corrosion_steps,
                cracks: s.cracks,
                wall_time_s: start.elapsed().as_secs_f64(),
                folder: format!("trials/{name}"),
            };
            let n = done.fetch_add(1, Ordering::SeqCst) + 1;
            eprintln!(
                "[{:7.1} s] calibrate-psc: trial {n}/{}: {role} type {} β₂ {b} seed {seed}: {} \
                 ({:.0} s)",
                t0.elapsed().as_secs_f64(),
                plan.len(),
                t.label(),
                s.failure_time_s
                    .map_or(format!("no failure ({})", s.status), |x| format!(
                        "t_f {x:.4e} s"
                    )),
                trial.wall_time_s
            );
            write_trial(&stored, &key, &trial)?;
            Ok(trial)
        });
        results.into_iter().collect()
    }
}

/// Seed means of the trials of `(type, β₂)`.
fn seed_means(trials: &[&Trial], target: f64) -> SeedMeans {
    let times: Vec<f64> = trials.iter().filter_map(|t| t.failure_time_s).collect();
    let n = times.len();
    let (g, a, r) = if n > 0 {
        let g = (times.iter().map(|t| t.ln()).sum::<f64>() / n as f64).exp();
        let a = times.iter().sum::<f64>() / n as f64;
        let lo = times.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = times.iter().copied().fold(0.0, f64::max);
        (Some(g), Some(a), Some((lo, hi)))
    } else {
        (None, None, None)
    };
    SeedMeans {
        specimen_type: trials
            .first()
            .map_or(String::new(), |t| t.specimen_type.clone()),
        beta2: trials.first().map_or(f64::NAN, |t| t.beta2),
        failed: n,
        trials: trials.len(),
        geometric_mean_s: g,
        arithmetic_mean_s: a,
        range_s: r,
        geometric_over_target: g.map(|g| g / target),
        arithmetic_over_target: a.map(|a| a / target),
    }
}

fn means_of(trials: &[Trial], roles: &[&str], target: f64) -> Vec<SeedMeans> {
    let mut keys: Vec<(String, f64)> = Vec::new();
    for t in trials.iter().filter(|t| roles.contains(&t.role.as_str())) {
        if !keys
            .iter()
            .any(|k| k.0 == t.specimen_type && k.1 == t.beta2)
        {
            keys.push((t.specimen_type.clone(), t.beta2));
        }
    }
    keys.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
    keys.iter()
        .map(|(ty, b)| {
            let group: Vec<&Trial> = trials
                .iter()
                .filter(|t| {
                    roles.contains(&t.role.as_str()) && &t.specimen_type == ty && t.beta2 == *b
                })
                .collect();
            seed_means(&group, target)
        })
        .collect()
}

/// The grid around a predicted β₂: [`GRID_POINTS`] values `h` apart, rounded to 0.5,
/// none negative.
fn grid_around(centre: f64, h: f64) -> Vec<f64> {
    let half = (GRID_POINTS as f64 - 1.0) / 2.0;
    let lo = (centre - half * h).max(0.0);
    (0..GRID_POINTS)
        .map(|k| (2.0 * (lo + k as f64 * h)).round() / 2.0)
        .collect()
}

/// The β₂ grid: the given one, or [`GRID_POINTS`] values around the pilot pair's
/// prediction (its trials go into `trials`).
fn grid_of(job: &mut Job, t: SpecimenType, trials: &mut Vec<Trial>) -> Result<Vec<f64>> {
    let set = job.set;
    if let Some(g) = &set.beta2_grid {
        return Ok(g.clone());
    }
    let ln_target = set.target_time_s.ln();
    // The pilot starts at the first seed's specimen's own β₂: its resolution
    // preset's, or a specimen file's as built.
    let s1 = set.seeds[0];
    job.prepare(&[(t, s1)])?;
    let base_beta2 = find_prepared(&job.prepared, (t, s1))
        .specimen
        .spec
        .cement_bond
        .psc
        .map_or(crate::dem::world::bond::BETA2_DEFAULT_RESOLUTION, |p| {
            p.beta2
        });
    let f = set.stress_fraction;
    let pilot = job.run(&[
        Plan::at("pilot", t, base_beta2, s1, f),
        Plan::at("pilot", t, base_beta2 + PILOT_STEP, s1, f),
    ])?;
    let (t_lo, t_hi) = (pilot[0].failure_time_s, pilot[1].failure_time_s);
    trials.extend(pilot);
    Ok(match (t_lo, t_hi) {
        (Some(a), Some(b)) if b < a => {
            let slope = (b.ln() - a.ln()) / PILOT_STEP;
            let centre = base_beta2 + (ln_target - a.ln()) / slope;
            grid_around(centre.clamp(0.0, 500.0), (1.0 / -slope).clamp(1.0, 50.0))
        }
        _ => {
            job.log(
                "the pilot pair gives no falling t_f; using a grid around the \
                 scenario's β₂",
            );
            grid_around(base_beta2 + PILOT_STEP, PILOT_STEP / 2.0)
        }
    })
}

/// The fit over the grid trials that failed and the β₂ it gives at the target.
struct Found {
    fit: Option<LineFit>,
    /// β₂ at the target, its standard error and the seed scatter `s/|b|`.
    beta2: Option<(f64, f64, f64)>,
    /// Why no β₂ could be given, or that it is extrapolated.
    note: Option<String>,
}

/// Fit ln t_f against β₂ over the grid trials that failed (from 3 on: a line through 2
/// has no scatter) and invert it at the target.
fn fit_grid(job: &Job, trials: &[Trial], grid: &[f64]) -> Found {
    let ln_target = job.set.target_time_s.ln();
    let points: Vec<(f64, f64)> = trials
        .iter()
        .filter(|x| x.role == "grid")
        .filter_map(|x| x.failure_time_s.map(|tf| (x.beta2, tf.ln())))
        .collect();
    let censored = trials
        .iter()
        .filter(|x| x.role == "grid" && x.failure_time_s.is_none())
        .count();
    if censored > 0 {
        job.log(&format!(
            "{censored} grid trial(s) did not fail: censored, left out of the fit"
        ));
    }
    let fit = if points.len() < 3 {
        None
    } else {
        fit_line(&points)
    };
    let mut beta2 = None;
    let note = match &fit {
        Some(f) if f.slope < 0.0 => {
            let (x, se) = f.inverse(ln_target);
            beta2 = Some((x, se, f.residual_sd / f.slope.abs()));
            log_fit(job, f, x, se);
            if x < grid.iter().copied().fold(f64::INFINITY, f64::min)
                || x > grid.iter().copied().fold(0.0, f64::max)
            {
                Some(format!(
                    "β₂ at the target ({x:.2}) lies outside the grid {grid:?}: extrapolated"
                ))
            } else {
                None
            }
        }
        Some(f) => Some(format!(
            "t_f does not fall with β₂ over the grid (slope {:+.4}): no β₂ given",
            f.slope
        )),
        None => Some("fewer than 3 failed grid trials or one β₂ value: no fit, no β₂ given".into()),
    };
    if let Some(n) = &note {
        job.log(n);
    }
    Found { fit, beta2, note }
}

/// The fit's line and the β₂ `x ± se` it gives at the target.
fn log_fit(job: &Job, f: &LineFit, x: f64, se: f64) {
    job.log(&format!(
        "ln t_f = {:.3} {:+.4} β₂ (slope se {:.4}, residual sd {:.3}, R² {:.3}, n {}): \
         β₂ = {x:.2} ± {se:.2} at the target (seed scatter ± {:.2})",
        f.intercept,
        f.slope,
        f.slope_se,
        f.residual_sd,
        f.r2,
        f.n,
        f.residual_sd / f.slope.abs()
    ));
}

/// Run every seed at the verified β₂ `bv` (if asked), and of the other type (if asked).
fn verify(job: &mut Job, t: SpecimenType, bv: f64) -> Result<Vec<Trial>> {
    let set = job.set;
    let f = set.stress_fraction;
    let mut plan: Vec<Plan> = Vec::new();
    if set.verify {
        plan.extend(set.seeds.iter().map(|&s| Plan::at("verify", t, bv, s, f)));
    }
    if set.other_type {
        let o = match t {
            SpecimenType::I => SpecimenType::II,
            SpecimenType::II => SpecimenType::I,
        };
        plan.extend(
            set.seeds
                .iter()
                .map(|&s| Plan::at("other-type", o, bv, s, f)),
        );
    }
    if plan.is_empty() {
        return Ok(Vec::new());
    }
    job.run(&plan)
}

/// The mean intact-bond diameter over the prepared specimens of type `t`, m (each
/// specimen's mean, then their mean).
fn mean_bond_diameter(job: &Job, t: SpecimenType) -> f64 {
    let diam: Vec<f64> = job
        .prepared
        .iter()
        .filter(|(k, _)| k.0 == t)
        .map(|(_, p)| {
            let b = &p.specimen.world.bonds;
            let (mut s, mut n) = (0.0, 0usize);
            for k in 0..b.len() {
                if b.rec[k].intact {
                    s += 2.0 * b.rec[k].radius;
                    n += 1;
                }
            }
            s / n.max(1) as f64
        })
        .collect();
    diam.iter().sum::<f64>() / diam.len().max(1) as f64
}

/// One line per seed mean.
fn log_means(job: &Job, means: &[SeedMeans]) {
    for m in means.iter() {
        job.log(&format!(
            "type {} β₂ {}: {}/{} failed, t_f geometric mean {} (x{} of the target), \
             arithmetic {}",
            m.specimen_type,
            m.beta2,
            m.failed,
            m.trials,
            m.geometric_mean_s
                .map_or("-".into(), |g| format!("{g:.4e} s")),
            m.geometric_over_target
                .map_or("-".into(), |g| format!("{g:.3}")),
            m.arithmetic_mean_s
                .map_or("-".into(), |g| format!("{g:.4e} s")),
        ));
    }
}

fn tests_of(set: &CalibrationSettings) -> &[lab::LabTest] {
    set.lab.as_deref().unwrap_or(&[])
}

/// The verification per lab fraction: the lab's geometric mean there and the seed means
/// of the trials of `roles` at that fraction.
fn lab_verification(
    trials: &[Trial],
    tests: &[lab::LabTest],
    roles: &[&str],
) -> Vec<LabVerification> {
    lab::fractions(tests)
        .into_iter()
        .filter_map(|f| {
            let at: Vec<&Trial> = trials
                .iter()
                .filter(|t| roles.contains(&t.role.as_str()) && t.stress_fraction == f)
                .collect();
            if at.is_empty() {
                return None;
            }
            let ln: Vec<f64> = tests
                .iter()
                .filter(|t| t.stress_fraction == f)
                .map(|t| t.time_to_failure_s.ln())
                .collect();
            let g = (ln.iter().sum::<f64>() / ln.len() as f64).exp();
            Some(LabVerification {
                stress_fraction: f,
                lab_geometric_mean_s: g,
                simulated: seed_means(&at, g),
            })
        })
        .collect()
}

/// Rounds of the lab grids re-centred on the fitted β₂ when it falls outside them.
const LAB_RECENTRE_ROUNDS: usize = 2;

/// The line of the grid trials at fraction `f` (Table 1's β₁) over the β₂ `values`:
/// the failed trials, from 3 on, with a falling slope; or why there is none.
fn fraction_line(
    trials: &[Trial],
    f: f64,
    values: &[f64],
) -> std::result::Result<lab::FractionLine, String> {
    let at = |x: &&Trial| {
        (x.role == "grid" || x.role == "lab-grid")
            && x.stress_fraction == f
            && x.beta1_scale == 1.0
            && values.contains(&x.beta2)
    };
    let pts: Vec<(f64, f64)> = trials
        .iter()
        .filter(at)
        .filter_map(|x| {
            x.failure_time_s
                .filter(|&tf| tf > 0.0)
                .map(|tf| (x.beta2, tf.ln()))
        })
        .collect();
    let censored = trials.iter().filter(at).count() - pts.len();
    let fit = (pts.len() >= 3).then(|| fit_line(&pts)).flatten();
    match fit {
        Some(fit) if fit.slope < 0.0 => Ok(lab::FractionLine {
            stress_fraction: f,
            fit,
        }),
        Some(fit) => Err(format!(
            "at the lab fraction {f} t_f does not fall with β₂ over {values:?} (slope {:+.4})",
            fit.slope
        )),
        None => Err(format!(
            "at the lab fraction {f}: {} failed grid trial(s) over {values:?} ({censored} \
             censored), fewer than 3 or one β₂ value: no line",
            pts.len()
        )),
    }
}

/// Three β₂ values about `centre` spanning `span` (rounded to 0.5, none negative).
fn three_about(centre: f64, span: f64) -> Vec<f64> {
    let lo = (centre - span / 2.0).max(0.0);
    let mut v: Vec<f64> = (0..3)
        .map(|k| (2.0 * (lo + k as f64 * span / 2.0)).round() / 2.0)
        .collect();
    v.dedup();
    v
}

/// The lab record's step ([`lab`]): its line; with two fractions or more, the β₂ grid at
/// every lab fraction (the reference's grid, and its first, middle and last values at
/// the others), β₂ and the β₁ factor by least squares on the grid lines, the grids
/// re-centred on β₂ when it falls outside them (a computed grid only, at most
/// [`LAB_RECENTRE_ROUNDS`] times), then every seed at every lab fraction at that pair
/// (β₂ rounded to 0.1), and the line through those runs.
fn lab_step(
    job: &mut Job,
    t: SpecimenType,
    tests: &[lab::LabTest],
    grid: &[f64],
    trials: &mut Vec<Trial>,
) -> Result<LabCalibration> {
    let set = job.set;
    let line = lab::lab_line(tests);
    let mut out = LabCalibration {
        tests: tests.to_vec(),
        line: line.clone(),
        reference_fraction: set.stress_fraction,
        reference_time_s: set.target_time_s,
        fitted: None,
        grid_rounds: 0,
        curve: None,
        beta2_verified: None,
        beta1_scale_verified: None,
        beta1_m_s: None,
        verification: Vec::new(),
        simulated_line: None,
        note: None,
    };
    if line.is_none() {
        out.note =
            Some("one lab fraction: β₂ only (β₁ stays), from the grid at that fraction".into());
        return Ok(out);
    }
    let fr = lab::fractions(tests);
    let span = grid.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - grid.iter().copied().fold(f64::INFINITY, f64::min);
    let mut sorted = grid.to_vec();
    sorted.sort_by(f64::total_cmp);
    let mut values: Vec<f64> = if sorted.len() > 3 {
        vec![
            sorted[0],
            sorted[sorted.len() / 2],
            sorted[sorted.len() - 1],
        ]
    } else {
        sorted
    };
    let mut round = 0;
    let (fitted, lines) = loop {
        // The reference fraction's grid is the calibration's own (round 0).
        let at = |f: f64| {
            if round == 0 && f == set.stress_fraction {
                grid.to_vec()
            } else {
                values.clone()
            }
        };
        let plan: Vec<Plan> = fr
            .iter()
            .flat_map(|&f| {
                let v = at(f);
                v.into_iter().flat_map(move |b| {
                    set.seeds
                        .iter()
                        .map(move |&s| Plan::at("lab-grid", t, b, s, f))
                })
            })
            .filter(|p| {
                !trials.iter().any(|x| {
                    (x.role == "grid" || x.role == "lab-grid")
                        && x.stress_fraction == p.fraction
                        && x.beta1_scale == 1.0
                        && x.beta2 == p.beta2
                        && x.seed == p.seed
                })
            })
            .collect();
        if !plan.is_empty() {
            job.log(&format!(
                "lab grids, round {round}: β₂ {values:?} at the fractions {fr:?}"
            ));
            trials.extend(job.run(&plan)?);
        }
        let lines: std::result::Result<Vec<lab::FractionLine>, String> = fr
            .iter()
            .map(|&f| fraction_line(trials, f, &at(f)))
            .collect();
        let fitted = lines.and_then(|l| lab::psc_from_grids(tests, &l).map(|p| (p, l)));
        let (fitted, lines) = match fitted {
            Ok(x) => x,
            Err(why) => {
                job.log(&why);
                out.note = Some(format!("{why}: β₁ and β₂ not fitted"));
                out.grid_rounds = round + 1;
                return Ok(out);
            }
        };
        for (l, p) in lines.iter().zip(&fitted.per_fraction) {
            job.log(&format!(
                "fraction {}: grid ln t_f = {:.3} {:+.4} β₂ (n {}, residual sd {:.3}); lab \
                 ln t_f {:.3}, model {:.3}",
                l.stress_fraction,
                l.fit.intercept,
                l.fit.slope,
                l.fit.n,
                l.fit.residual_sd,
                p.lab_ln_mean,
                p.model_ln
            ));
        }
        job.log(&format!(
            "β₂ = {:.2} ± {:.2}, β₁ × {:.4} (ln {:+.3} ± {:.3}, correlation {:+.3}) by least \
             squares on the grid lines",
            fitted.beta2,
            fitted.beta2_se,
            fitted.ln_beta1_scale.exp(),
            fitted.ln_beta1_scale,
            fitted.ln_beta1_scale_se,
            fitted.correlation
        ));
        let (lo, hi) = (
            values.iter().copied().fold(f64::INFINITY, f64::min),
            values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        );
        let inside = (lo..=hi).contains(&fitted.beta2);
        if inside || set.beta2_grid.is_some() || round == LAB_RECENTRE_ROUNDS || fitted.beta2 < 0.0
        {
            if !inside {
                out.note = Some(format!(
                    "β₂ ({:.2}) lies outside the lab grids {values:?}: extrapolated",
                    fitted.beta2
                ));
            }
            out.grid_rounds = round + 1;
            break (fitted, lines);
        }
        values = three_about(fitted.beta2, span.max(1.0));
        round += 1;
    };
    out.fitted = Some(fitted.clone());
    if !(0.0..=500.0).contains(&fitted.beta2) {
        out.note = Some(format!(
            "β₂ from the lab fit ({:.2}) is outside 0 to 500: the model cannot follow the \
             lab's line with these materials; not verified",
            fitted.beta2
        ));
        return Ok(out);
    }
    let bv = (fitted.beta2 * 10.0).round() / 10.0;
    // β₁'s factor at the rounded β₂: the least-squares one at that β₂.
    let ln_s = lab::ln_beta1_scale_at(tests, &lines, bv).expect("every fraction has a line");
    out.beta2_verified = Some(bv);
    out.beta1_scale_verified = Some(ln_s.exp());
    // The calibrated β₁ values, from the first seed's specimen description.
    job.prepare(&[(t, set.seeds[0])])?;
    let mut sp = find_prepared(&job.prepared, (t, set.seeds[0]))
        .specimen
        .clone();
    out.beta1_m_s = Some(set_psc(&mut sp, bv, Some(ln_s)));
    if set.verify {
        let plan: Vec<Plan> = fr
            .iter()
            .flat_map(|&f| {
                set.seeds.iter().map(move |&s| Plan {
                    ln_beta1_scale: Some(ln_s),
                    ..Plan::at("lab-verify", t, bv, s, f)
                })
            })
            .collect();
        let runs = job.run(&plan)?;
        trials.extend(runs);
        out.verification = lab_verification(trials, tests, &["lab-verify"]);
        let pts: Vec<(f64, f64)> = trials
            .iter()
            .filter(|x| x.role == "lab-verify")
            .filter_map(|x| x.failure_time_s.map(|tf| (x.stress_fraction, tf.ln())))
            .collect();
        out.simulated_line = fit_line(&pts);
        out.curve = compare_curve(job, trials, &["lab-verify"]);
    }
    Ok(out)
}

/// The lab creep curve (if given) against the runs of `roles` at its fraction (the
/// reference fraction if it names none).
fn compare_curve(job: &Job, trials: &[Trial], roles: &[&str]) -> Option<CurveComparison> {
    let c = job.set.lab_curve.as_ref()?;
    let f = c.stress_fraction.unwrap_or(job.set.stress_fraction);
    let dirs: Vec<(String, std::path::PathBuf)> = trials
        .iter()
        .filter(|t| roles.contains(&t.role.as_str()) && t.stress_fraction == f)
        .map(|t| (t.folder.clone(), job.out.join(&t.folder)))
        .collect();
    let runs: Vec<(String, &Path)> = dirs.iter().map(|(n, d)| (n.clone(), d.as_path())).collect();
    let cmp = curve::compare(c, &runs);
    for s in &cmp.simulated {
        job.log(&format!(
            "lab curve at {f}: {} ε/ε₀ at τ 0.5 {:.3} (lab {:.3}), RMS difference over τ {:.3}",
            s.run, s.shape[5], cmp.lab_shape[5], s.rms_difference
        ));
    }
    Some(cmp)
}

/// calibrated_scenario.toml: the base scenario (its stages kept) with the calibrated β₂
/// (and, from a lab record of two fractions or more, β₁) in its specimen overrides, for
/// `creep --scenario` or a study's `[scenario] base`. Not written when no β₂ was found.
fn write_calibrated_scenario(job: &Job, cal: &Calibration, out: &Path) -> Result<()> {
    let lab_pair = cal
        .lab
        .as_ref()
        .and_then(|l| Some((l.beta2_verified?, l.beta1_m_s?)));
    let (b2, b1) = match (lab_pair, cal.beta2_at_target) {
        (Some((b2, b1)), _) => (b2, Some(b1)),
        (None, Some(b)) => ((b * 10.0).round() / 10.0, None),
        (None, None) => return Ok(()),
    };
    let mut sc = job.set.base.clone();
    set_psc_overrides(&mut sc, b2, b1);
    let p = out.join("calibrated_scenario.toml");
    let text = format!(
        "# backfill-creep calibrate-psc: the base scenario with the calibrated PSC\n\
         # parameters (beta2 = {b2}{}) in [specimen.overrides].\n{}",
        b1.map_or(String::new(), |b| format!(
            ", beta1 = {:e} m/s cement-tailings, {:e} m/s phyllite",
            b[0], b[1]
        )),
        toml::to_string(&sc).expect("a scenario serialises")
    );
    std::fs::write(&p, text).map_err(|e| Error::io(&p, e))
}

/// Run the calibration into `out`; `origin` names the base scenario in errors.
pub fn calibrate(set: &CalibrationSettings, origin: &str, out: &Path) -> Result<Calibration> {
    set.check(origin)?;
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let t = set.base.specimen.specimen_type;
    let mut job = Job {
        set,
        origin,
        out,
        t0: Instant::now(),
        prepared: Vec::new(),
    };
    let mut trials = Vec::new();

    // 1. The grid: given, or from the pilot pair's slope.
    let grid = grid_of(&mut job, t, &mut trials)?;
    job.log(&format!("grid β₂ = {grid:?}"));
    let f = set.stress_fraction;
    let plan: Vec<Plan> = grid
        .iter()
        .flat_map(|&b| set.seeds.iter().map(move |&s| Plan::at("grid", t, b, s, f)))
        .collect();
    trials.extend(job.run(&plan)?);

    // 2. The fit over the grid trials that failed.
    let found = fit_grid(&job, &trials, &grid);

    // 3. Verification at β₂* rounded to 0.1, and the other type; with a lab record of
    //    two fractions or more, β₂ and β₁ from the grids at every lab fraction, verified
    //    at every lab fraction instead.
    let b_verified = found.beta2.map(|(x, _, _)| (x * 10.0).round() / 10.0);
    let lab = match &set.lab {
        Some(tests) => Some(lab_step(&mut job, t, tests, &grid, &mut trials)?),
        None => None,
    };
    let lab_pair = lab.as_ref().is_some_and(|l| l.fitted.is_some());
    if let Some(bv) = b_verified
        && !lab_pair
    {
        trials.extend(verify(&mut job, t, bv)?);
    }
    let lab = lab.map(|mut l| {
        if !lab_pair {
            // One fraction: the ordinary verification at β₂* is the lab's.
            l.beta2_verified = b_verified;
            l.verification = lab_verification(&trials, tests_of(set), &["verify"]);
            l.curve = compare_curve(&job, &trials, &["verify"]);
        }
        l
    });

    let cal = Calibration {
        version: env!("CARGO_PKG_VERSION").into(),
        specimen_type: t.label().into(),
        resolution: format!("{:?}", set.base.specimen.resolution).to_lowercase(),
        stress_fraction: set.stress_fraction,
        target_time_s: set.target_time_s,
        seeds: set.seeds.clone(),
        mean_bond_diameter_m: mean_bond_diameter(&job, t),
        means: means_of(
            &trials,
            &["grid", "verify", "other-type"],
            set.target_time_s,
        ),
        fit: found.fit,
        beta2_at_target: found.beta2.map(|b| b.0),
        beta2_se: found.beta2.map(|b| b.1),
        beta2_seed_scatter: found.beta2.map(|b| b.2),
        beta2_verified: b_verified,
        note: found.note,
        lab,
        trials,
        wall_time_s: job.t0.elapsed().as_secs_f64(),
    };
    log_means(&job, &cal.means);
    write_outputs(&cal, out)?;
    write_calibrated_scenario(&job, &cal, out)?;
    Ok(cal)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_parse_with_units() {
        assert_eq!(parse_duration("1d").unwrap(), 86_400.0);
        assert_eq!(parse_duration("12h").unwrap(), 43_200.0);
        assert_eq!(parse_duration("90 min").unwrap(), 5_400.0);
        assert_eq!(parse_duration("140m").unwrap(), 8_400.0);
        assert_eq!(parse_duration("3.6e3s").unwrap(), 3_600.0);
        assert_eq!(parse_duration("86400").unwrap(), 86_400.0);
        assert!(parse_duration("-1d").is_err());
        assert!(parse_duration("soon").is_err());
        assert!(parse_duration("infd").is_err());
    }

    #[test]
    fn grid_is_centred_and_non_negative() {
        assert_eq!(grid_around(50.0, 3.0), vec![44.0, 47.0, 50.0, 53.0, 56.0]);
        assert_eq!(grid_around(2.0, 3.0)[0], 0.0);
    }
}
