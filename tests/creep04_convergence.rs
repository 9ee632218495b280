//! Specimen-scale convergence ensemble of the creep experiment (issue 12, point 2).
//!
//! **Settings.** Test resolution, Type-I and Type-II, seeds 1-5 per setting (the
//! *main* set) and seeds 6-10 (the *noise* set, same settings). The default creep
//! scenario is compared with three changes, one at a time:
//! * `eq_limit_x0.1`: the equilibrium limits tightened ten times (average and maximum);
//! * `divisor_x2`: psc.fis's step divisor doubled (4 → 8);
//! * `ramp_half`: the load stage's strain rate halved (0.1 → 0.05 /s);
//! * `eq_wave_after_crack`: the faster equilibrium option, the stress-wave crossing run
//!   only after a bond breaks and both ratios deciding (the default runs the crossing
//!   in every equilibrium and asks the average ratio).
//!
//! `CREEP_CONV_BASE=after_crack` centres the ensemble on the faster option instead
//! (its rows are keyed `creep04_after_crack.*`, and the other-floor row is then
//! `eq_wave_every`).
//!
//! **Quantities** (per run): ln of the time to failure; the creep strain (axial strain
//! beyond the end of loading) at 90 % of the life, interpolated linearly in PSC time
//! on the creep curve; the crack count at the onset of instability (the last
//! equilibrium before failure); the mean lateral displacement of the monitored rocks
//! there.
//!
//! **Pass rule.** For each type, change and quantity, `|Δ|`, the change of the main
//! set's seed mean, must be at most the noise floor `|mean(main) − mean(noise)|` of the
//! default (what another draw of five seeds moves the mean by) plus a tolerance: 0.1 in
//! ln t_f (10 % in the time to failure, a tenth of the tenfold seed spread issue 12
//! found) and 10 % of the default's main mean for the three others (the precision a
//! finding quoted to two digits needs).
//!
//! **Sensitivity row** (not a convergence claim): `platen_friction_0.3`, the platens
//! given friction 0.3 (the specimen's default is 0); its changes, the slip and opening
//! of the joint at the instability among them, are reported, never asserted.
//!
//! **Cost.** 2 types × (6 settings × 5 seeds + 5 noise seeds) = 70 creep runs on 20
//! specimens (each seed's genesis and UCS built once and shared by its settings), in
//! parallel over the cores (`CREEP_CONV_JOBS`, default all; every run is single-threaded
//! and deterministic, so the results do not depend on it). Hence `#[ignore]`:
//!
//! ```sh
//! cargo test --release --test creep04_convergence creep_ensemble -- --ignored --nocapture
//! CREEP_CONV_SEEDS=1 cargo test --release --test creep04_convergence creep_ensemble -- --ignored --nocapture  # smoke
//! ```
//!
//! **The implicit equilibrium, seed by seed** (issue 28, point 3; the second test,
//! [`implicit_equilibrium_agrees_seed_by_seed`]): on the main seeds of each type, the
//! explicit default, the same with its limits ×0.1, and `equilibrium = "implicit"`.
//! The explicit default's own per-seed scatter is the paired sd `s₀` of Δ ln t_f
//! between its limits ×0.1 and itself, measured in the same run. The implicit setting
//! passes when its paired sd against the default is at most `s₀`, no seed takes
//! another branch (`|Δ ln t_f|` of every seed at most `0.1 + 3 s₀`, C14b's bound on one
//! seed's change), and the seeds' mean change is at most C14's tolerance 0.1 (10 % in
//! the time to failure: a shift shared by every seed is a difference of the model, not
//! of the scatter; this rule was added in session 33 after the first seeds showed such
//! a shift, and it makes the test stricter, not easier). Its Δ against the limits ×0.1 (the explicit reference nearer the
//! exact static states) is reported beside. 3 settings × 5 seeds per type:
//!
//! ```sh
//! CREEP_CONV_JOBS=1 cargo test --release --test creep04_convergence implicit -- --ignored --nocapture
//! ```
//!
//! `CREEP_CONV_SEEDS` sets the seeds per set (default 5); `CREEP_CONV_TYPES` = `I`,
//! `II` or `I,II` (default). With one seed the noise floor is one seed's scatter; the
//! rows are printed and written to `target/validation/creep04_convergence.csv`.

mod measured;

use backfill_creep::dem::equilibrium::Criterion;
use backfill_creep::io::input::creep_scenario::{CreepScenario, Progress, StageSpec, WaveFloor};
use backfill_creep::procedure::creep::CreepJob;
use backfill_creep::procedure::parallel::map;
use backfill_creep::procedure::ucs::run_ucs;
use backfill_creep::results::creep::{CreepRun, Phase};
use backfill_creep::results::ucs::UcsResult;
use backfill_creep::results::ucs::UcsSettings;
use backfill_creep::specimen::genesis::{self, Specimen};
use backfill_creep::specimen::spec::{Resolution, SpecimenSpec, SpecimenType};
use std::io::Write;

/// The quantities of a run, in order: the four of the pass rule, then the joint's slip
/// and opening at the instability (reported only).
const QUANTITIES: [&str; 6] = [
    "ln_failure_time",
    "creep_strain_at_0.9_life",
    "cracks_at_instability",
    "monitored_lateral_m",
    "slip_at_instability_m",
    "opening_at_instability_m",
];
/// Quantities under the pass rule.
const RULED: usize = 4;

/// The settings: the default, the three convergence changes, the sensitivity row.
/// `eq_wave_other` is the other equilibrium floor (see [`Base`]).
const CHANGES: [&str; 6] = [
    "default",
    "eq_limit_x0.1",
    "divisor_x2",
    "ramp_half",
    "eq_wave_other",
    "platen_friction_0.3",
];

/// The settings the ensemble is centred on (`CREEP_CONV_BASE`).
#[derive(Clone, Copy, PartialEq)]
enum Base {
    /// The default scenario (`every`): a wave crossing in every equilibrium, the
    /// average ratio deciding.
    Every,
    /// The faster option (`after_crack`): the crossing only after a bond breaks,
    /// both ratios deciding.
    AfterCrack,
}

impl Base {
    /// Key prefix of the recorded values.
    fn prefix(self) -> &'static str {
        match self {
            Base::Every => "creep04",
            Base::AfterCrack => "creep04_after_crack",
        }
    }
    /// The name of the `eq_wave_other` change in the report and the keys.
    fn other(self) -> &'static str {
        match self {
            Base::Every => "eq_wave_after_crack",
            Base::AfterCrack => "eq_wave_every",
        }
    }
    fn apply(self, sc: &mut CreepScenario) {
        match self {
            Base::Every => {
                sc.creep.eq_wave_floor = WaveFloor::Every;
                sc.creep.psc.criterion = Criterion::Average;
            }
            Base::AfterCrack => {
                sc.creep.eq_wave_floor = WaveFloor::AfterCrack;
                sc.creep.psc.criterion = Criterion::Both;
            }
        }
    }
}
/// Settings `1..CONVERGENCE_END` are convergence changes; the rest sensitivity rows.
const CONVERGENCE_END: usize = 5;

fn scenario(base: Base, t: SpecimenType, seed: u64, change: &str) -> CreepScenario {
    let mut sc = CreepScenario::default_scenario();
    base.apply(&mut sc);
    sc.specimen.specimen_type = t;
    sc.specimen.resolution = Resolution::Test;
    sc.specimen.seed = seed;
    sc.creep.stages = vec![StageSpec {
        stress_pa: None,
        stress_fraction_of_ucs: Some(0.8),
        duration_s: None,
    }];
    sc.creep.post_failure_strain = 0.0;
    sc.output.progress = Progress::None;
    sc.output.vtu_snapshots = 0;
    sc.output.plots = false;
    sc.output.fit_creep_laws = false;
    match change {
        "default" => {}
        "eq_limit_x0.1" => {
            sc.creep.psc.ratio_limit *= 0.1;
            sc.creep.psc.max_ratio_limit *= 0.1;
        }
        "divisor_x2" => {
            if let backfill_creep::dem::corrosion::StepControl::PscFis { divisor, .. } =
                &mut sc.creep.psc.control
            {
                *divisor *= 2;
            }
        }
        "ramp_half" => sc.creep.load_strain_rate_per_s *= 0.5,
        "eq_wave_other" => match base {
            Base::Every => Base::AfterCrack.apply(&mut sc),
            Base::AfterCrack => Base::Every.apply(&mut sc),
        },
        "platen_friction_0.3" => sc.creep.platen_friction = Some(0.3),
        "implicit" => {
            sc.creep.equilibrium =
                backfill_creep::io::input::creep_scenario::EquilibriumMethod::Implicit
        }
        other => panic!("unknown change {other}"),
    }
    sc
}

/// The quantities of a failed run (NaN where the run did not fail).
fn quantities(r: &CreepRun) -> [f64; 6] {
    let s = &r.summary;
    let Some(tf) = s.failure_time_s else {
        return [f64::NAN; 6];
    };
    let creep: Vec<_> = r
        .history
        .iter()
        .filter(|h| h.phase == Phase::Creep)
        .collect();
    // The last equilibrium before failure is the second-to-last creep row.
    let last_eq = creep[creep.len().saturating_sub(2)];
    let t = 0.9 * tf;
    let k = creep
        .partition_point(|h| h.psc_time_s <= t)
        .clamp(1, creep.len() - 1);
    let (a, b) = (creep[k - 1], creep[k]);
    let e = if b.psc_time_s > a.psc_time_s {
        a.axial_strain
            + (b.axial_strain - a.axial_strain) * (t - a.psc_time_s) / (b.psc_time_s - a.psc_time_s)
    } else {
        a.axial_strain
    };
    [
        tf.ln(),
        e - s.axial_strain_after_load,
        (last_eq.cracks_tension + last_eq.cracks_shear) as f64,
        s.monitored_mean_lateral_m,
        s.kinematics_at_last_equilibrium.slip_m,
        s.kinematics_at_last_equilibrium.opening_m,
    ]
}

fn mean(v: &[[f64; 6]], q: usize) -> f64 {
    v.iter().map(|x| x[q]).sum::<f64>() / v.len() as f64
}

fn specimen(t: SpecimenType, seed: u64) -> (Specimen, UcsResult) {
    let spec = SpecimenSpec {
        seed,
        ..SpecimenSpec::preset(t, Resolution::Test)
    };
    let s = genesis::build(&spec).unwrap();
    let u = run_ucs(&s, &UcsSettings::default()).unwrap();
    (s, u)
}

/// The ensemble's size from the environment (module doc): seeds per set
/// (`CREEP_CONV_SEEDS`, 5), parallel runs (`CREEP_CONV_JOBS`, the cores) and types
/// (`CREEP_CONV_TYPES`, `I,II`).
fn ensemble_env() -> (u64, usize, Vec<SpecimenType>) {
    let n: u64 = std::env::var("CREEP_CONV_SEEDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    let jobs: usize = std::env::var("CREEP_CONV_JOBS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let types: Vec<SpecimenType> = std::env::var("CREEP_CONV_TYPES")
        .unwrap_or_else(|_| "I,II".into())
        .split(',')
        .map(|t| match t.trim() {
            "I" => SpecimenType::I,
            "II" => SpecimenType::II,
            o => panic!("CREEP_CONV_TYPES: unknown type {o}"),
        })
        .collect();
    (n, jobs, types)
}

/// A key's name: `<prefix>.<type>.<change>.<quantity>.<what>`, dots in names as `_`.
fn key(prefix: &str, t: &str, change: &str, q: &str, what: &str) -> String {
    format!(
        "{prefix}.{t}.{}.{}.{what}",
        change.replace('.', "_"),
        q.replace('.', "_")
    )
}

#[test]
#[ignore = "heavy: 70 creep runs, about an hour on 2 cores; command and wall time in VALIDATION.md (C14)"]
fn creep_ensemble_converges() {
    let t0 = std::time::Instant::now();
    let (n, jobs, types) = ensemble_env();
    let base = match std::env::var("CREEP_CONV_BASE").as_deref() {
        Err(_) | Ok("every") => Base::Every,
        Ok("after_crack") => Base::AfterCrack,
        Ok(o) => panic!("CREEP_CONV_BASE: {o} is not every or after_crack"),
    };
    let prefix = base.prefix();
    let dir = std::env::temp_dir().join(format!("backfill-creep-conv-{}", std::process::id()));
    // Specimens: seeds 1..=n (main) and n+1..=2n (noise) of each type, built once.
    let keys: Vec<(SpecimenType, u64)> = types
        .iter()
        .flat_map(|&t| (1..=2 * n).map(move |s| (t, s)))
        .collect();
    let specimens = map(&keys, jobs, |&(t, s)| specimen(t, s));
    eprintln!(
        "{} specimens in {:.0} s",
        keys.len(),
        t0.elapsed().as_secs_f64()
    );
    // Runs: every change on the main seeds, the default on the noise seeds.
    let mut plan: Vec<(SpecimenType, &str, u64, usize)> = Vec::new();
    for (ki, &(t, seed)) in keys.iter().enumerate() {
        if seed <= n {
            for c in CHANGES {
                plan.push((t, c, seed, ki));
            }
        } else {
            plan.push((t, "noise", seed, ki));
        }
    }
    let results = map(&plan, jobs, |&(t, change, seed, ki)| {
        let (s, u) = &specimens[ki];
        let c = if change == "noise" { "default" } else { change };
        let name = format!("{}-{change}-{seed}", t.label());
        let r = CreepJob::new(&scenario(base, t, seed, c), &name, &dir.join(&name))
            .on(s.clone(), u.clone())
            .run()
            .unwrap();
        let q = quantities(&r);
        eprintln!(
            "[{:6.0} s] type {} {change} seed {seed}: {q:?} ({}, {:.0} s)",
            t0.elapsed().as_secs_f64(),
            t.label(),
            r.summary.status,
            r.summary.wall_time_s
        );
        q
    });
    let mut csv = String::from(
        "type,change,quantity,default_mean,changed_mean,change,noise_floor,tolerance,pass,paired_sd\n",
    );
    let mut failures = Vec::new();
    for &t in &types {
        let set = |change: &str| -> Vec<[f64; 6]> {
            plan.iter()
                .zip(&results)
                .filter(|(p, _)| p.0 == t && p.1 == change)
                .map(|(_, q)| *q)
                .collect()
        };
        let default = set("default");
        let noise = set("noise");
        for (ci, &change) in CHANGES.iter().enumerate().skip(1) {
            let qs = set(change);
            let change = if change == "eq_wave_other" {
                base.other()
            } else {
                change
            };
            for (qi, q) in QUANTITIES.iter().enumerate() {
                let (m0, m1) = (mean(&default, qi), mean(&qs, qi));
                let floor = (m0 - mean(&noise, qi)).abs();
                let tol = if qi == 0 { 0.1 } else { 0.1 * m0.abs() };
                let d = m1 - m0;
                // Per-seed paired differences: their spread says how far one seed's
                // change scatters (the fast representative row's bound).
                let diffs: Vec<f64> = qs
                    .iter()
                    .zip(&default)
                    .map(|(a, b)| a[qi] - b[qi])
                    .collect();
                let paired_sd = mean_sd(&diffs).1;
                let ruled = ci < CONVERGENCE_END && qi < RULED;
                let pass = d.abs() <= floor + tol;
                csv += &format!(
                    "{},{change},{q},{m0:e},{m1:e},{d:e},{floor:e},{tol:e},{},{paired_sd:e}\n",
                    t.label(),
                    if ruled {
                        pass.to_string()
                    } else {
                        "reported".into()
                    }
                );
                eprintln!(
                    "type {} {change} {q}: default {m0:.4e}, changed {m1:.4e}, change {d:+.3e}, \
                     noise floor {floor:.3e} + tol {tol:.3e}, paired sd {paired_sd:.3e}: {}",
                    t.label(),
                    match (ruled, pass) {
                        (false, _) => "reported",
                        (true, true) => "converged",
                        (true, false) => "NOT converged",
                    }
                );
                let l = t.label();
                measured::record_ignored(&key(prefix, l, change, q, "default"), m0);
                measured::record_ignored(&key(prefix, l, change, q, "change"), d);
                measured::record_ignored(&key(prefix, l, change, q, "floor"), floor);
                measured::record_ignored(&key(prefix, l, change, q, "paired_sd"), paired_sd);
                if ruled && !pass {
                    failures.push(format!("type {} {change} {q}", t.label()));
                }
            }
        }
    }
    // Run count and wall time: for both types under `<prefix>.`, for one under
    // `<prefix>.<type>.` (the types may be run in separate sittings).
    let scope = match types.as_slice() {
        [t] => format!("{prefix}.{}", t.label()),
        _ => prefix.to_string(),
    };
    measured::record_ignored(&format!("{scope}.wall_time_s"), t0.elapsed().as_secs_f64());
    measured::record_ignored(&format!("{scope}.runs"), plan.len() as f64);
    let out = measured::dir();
    std::fs::create_dir_all(&out).unwrap();
    std::fs::File::create(out.join(format!("{prefix}_convergence.csv")))
        .unwrap()
        .write_all(csv.as_bytes())
        .unwrap();
    eprintln!("wall time {:.0} s", t0.elapsed().as_secs_f64());
    assert!(failures.is_empty(), "not converged: {failures:?}");
}

/// The implicit row's settings, in order (module doc).
const IMPLICIT_ROW: [&str; 3] = ["default", "eq_limit_x0.1", "implicit"];

/// Mean and sample sd.
fn mean_sd(v: &[f64]) -> (f64, f64) {
    let m = v.iter().sum::<f64>() / v.len() as f64;
    let sd = if v.len() > 1 {
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
    } else {
        f64::NAN
    };
    (m, sd)
}

#[test]
#[ignore = "heavy: 30 creep runs, about an hour on one core; command and wall time in VALIDATION.md (I11)"]
fn implicit_equilibrium_agrees_seed_by_seed() {
    let t0 = std::time::Instant::now();
    let (n, jobs, types) = ensemble_env();
    let dir = std::env::temp_dir().join(format!("backfill-creep-imp-{}", std::process::id()));
    let keys: Vec<(SpecimenType, u64)> = types
        .iter()
        .flat_map(|&t| (1..=n).map(move |s| (t, s)))
        .collect();
    let specimens = map(&keys, jobs, |&(t, s)| specimen(t, s));
    let mut plan: Vec<(SpecimenType, &str, u64, usize)> = Vec::new();
    for (ki, &(t, seed)) in keys.iter().enumerate() {
        for c in IMPLICIT_ROW {
            plan.push((t, c, seed, ki));
        }
    }
    let results = map(&plan, jobs, |&(t, change, seed, ki)| {
        let (s, u) = &specimens[ki];
        let name = format!("{}-{change}-{seed}", t.label());
        let r = CreepJob::new(
            &scenario(Base::Every, t, seed, change),
            &name,
            &dir.join(&name),
        )
        .on(s.clone(), u.clone())
        .run()
        .unwrap();
        let q = quantities(&r);
        eprintln!(
            "[{:6.0} s] type {} {change} seed {seed}: ln t_f {:.4} ({}, creep {:.0} s, {:.0} s)",
            t0.elapsed().as_secs_f64(),
            t.label(),
            q[0],
            r.summary.status,
            r.summary.phase_wall_times_s.creep,
            r.summary.wall_time_s
        );
        (q, r.summary.phase_wall_times_s.creep)
    });
    let mut failures = Vec::new();
    for &t in &types {
        let l = t.label();
        let set = |change: &str| -> Vec<([f64; 6], f64)> {
            plan.iter()
                .zip(&results)
                .filter(|(p, _)| p.0 == t && p.1 == change)
                .map(|(_, q)| *q)
                .collect()
        };
        let (d, x, im) = (set("default"), set("eq_limit_x0.1"), set("implicit"));
        let diff = |a: &[([f64; 6], f64)], b: &[([f64; 6], f64)]| -> Vec<f64> {
            a.iter().zip(b).map(|(a, b)| a.0[0] - b.0[0]).collect()
        };
        let (ref_d, imp_d, imp_x) = (diff(&x, &d), diff(&im, &d), diff(&im, &x));
        let (ref_mean, s0) = mean_sd(&ref_d);
        let (imp_mean, imp_sd) = mean_sd(&imp_d);
        let (impx_mean, impx_sd) = mean_sd(&imp_x);
        let branch = 0.1 + 3.0 * s0;
        let worst = imp_d.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let creep = |v: &[([f64; 6], f64)]| v.iter().map(|q| q.1).sum::<f64>();
        eprintln!(
            "type {l}: explicit limits x0.1 - default: mean {ref_mean:+.3}, paired sd {s0:.3}; \
             implicit - default: mean {imp_mean:+.3}, paired sd {imp_sd:.3}, largest |d| {worst:.3} \
             (branch bound {branch:.3}); implicit - limits x0.1: mean {impx_mean:+.3}, sd {impx_sd:.3}; \
             per seed {imp_d:.3?}; creep wall time {:.0} s default, {:.0} s x0.1, {:.0} s implicit",
            creep(&d),
            creep(&x),
            creep(&im)
        );
        let k = |what: &str| format!("creep04_implicit.{l}.{what}");
        measured::record_ignored(&k("reference_mean"), ref_mean);
        measured::record_ignored(&k("reference_paired_sd"), s0);
        measured::record_ignored(&k("implicit_mean"), imp_mean);
        measured::record_ignored(&k("implicit_paired_sd"), imp_sd);
        measured::record_ignored(&k("implicit_largest_change"), worst);
        measured::record_ignored(&k("branch_bound"), branch);
        measured::record_ignored(&k("implicit_vs_tight_mean"), impx_mean);
        measured::record_ignored(&k("implicit_vs_tight_paired_sd"), impx_sd);
        measured::record_ignored(&k("creep_wall_default_s"), creep(&d));
        measured::record_ignored(&k("creep_wall_implicit_s"), creep(&im));
        for (i, v) in imp_d.iter().enumerate() {
            measured::record_ignored(&k(&format!("seed{}_change", i + 1)), *v);
        }
        if imp_mean.abs() > 0.1 {
            failures.push(format!(
                "type {l}: the seeds' mean moves {imp_mean:+.3} in ln t_f, beyond C14's 0.1"
            ));
        }
        if imp_sd > s0 {
            failures.push(format!(
                "type {l}: paired sd {imp_sd:.3} above the default's own {s0:.3}"
            ));
        }
        if worst > branch {
            failures.push(format!(
                "type {l}: a seed moves {worst:.3} in ln t_f, above {branch:.3}"
            ));
        }
    }
    let scope = match types.as_slice() {
        [t] => format!("creep04_implicit.{}", t.label()),
        _ => "creep04_implicit".to_string(),
    };
    measured::record_ignored(&format!("{scope}.wall_time_s"), t0.elapsed().as_secs_f64());
    measured::record_ignored(&format!("{scope}.runs"), plan.len() as f64);
    eprintln!("wall time {:.0} s", t0.elapsed().as_secs_f64());
    assert!(
        failures.is_empty(),
        "implicit not converged seed by seed: {failures:?}"
    );
}
