//! Specimen-scale convergence ensemble of the creep experiment (issue 12, point 2).
//!
//! **Settings.** Test resolution, Type-I and Type-II, seeds 1-5 per setting (the
//! *main* set) and seeds 6-10 (the *noise* set, same settings). The default creep
//! scenario is compared with three changes, one at a time:
//! * `eq_limit_x0.1`: the equilibrium limits tightened ten times (average and maximum);
//! * `divisor_x2`: psc.fis's step divisor doubled (4 → 8);
//! * `ramp_half`: the load stage's strain rate halved (0.1 → 0.05 /s).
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
//! **Cost.** 2 types × (4 settings × 5 seeds + 5 noise seeds) = 50 creep runs with
//! their genesis and UCS; several hours on one core. Hence `#[ignore]`:
//!
//! ```sh
//! cargo test --release --test creep04_convergence -- --ignored --nocapture
//! CREEP_CONV_SEEDS=1 cargo test --release --test creep04_convergence -- --ignored --nocapture  # smoke
//! ```
//!
//! `CREEP_CONV_SEEDS` sets the seeds per set (default 5); `CREEP_CONV_TYPES` = `I`,
//! `II` or `I,II` (default). With one seed the noise floor is one seed's scatter; the
//! rows are printed and written to `target/validation/creep04_convergence.csv`.

use backfill_creep::io::input::creep_scenario::{CreepScenario, Progress, StageSpec};
use backfill_creep::io::input::ucs::UcsSettings;
use backfill_creep::procedure::creep::{CreepRun, Phase, run_creep_with};
use backfill_creep::procedure::ucs::run_ucs;
use backfill_creep::specimen::genesis;
use backfill_creep::specimen::spec::{Resolution, SpecimenSpec, SpecimenType};
use std::io::Write;

/// The four quantities of a run, in order.
const QUANTITIES: [&str; 4] = [
    "ln_failure_time",
    "creep_strain_at_0.9_life",
    "cracks_at_instability",
    "monitored_lateral_m",
];

/// The changes compared with the default.
const CHANGES: [&str; 4] = ["default", "eq_limit_x0.1", "divisor_x2", "ramp_half"];

fn scenario(t: SpecimenType, seed: u64, change: &str) -> CreepScenario {
    let mut sc = CreepScenario::default_scenario();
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
            if let backfill_creep::corrosion::StepControl::PscFis { divisor, .. } =
                &mut sc.creep.psc.control
            {
                *divisor *= 2;
            }
        }
        "ramp_half" => sc.creep.load_strain_rate_per_s *= 0.5,
        other => panic!("unknown change {other}"),
    }
    sc
}

/// The four quantities of a failed run (NaN where the run did not fail).
fn quantities(r: &CreepRun) -> [f64; 4] {
    let s = &r.summary;
    let Some(tf) = s.failure_time_s else {
        return [f64::NAN; 4];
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
    ]
}

fn mean(v: &[[f64; 4]], q: usize) -> f64 {
    v.iter().map(|x| x[q]).sum::<f64>() / v.len() as f64
}

#[test]
#[ignore = "heavy: 50 creep runs, hours; command and wall time in VALIDATION.md (creep section)"]
fn creep_ensemble_converges() {
    let n: u64 = std::env::var("CREEP_CONV_SEEDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    let types: Vec<SpecimenType> = std::env::var("CREEP_CONV_TYPES")
        .unwrap_or_else(|_| "I,II".into())
        .split(',')
        .map(|t| match t.trim() {
            "I" => SpecimenType::I,
            "II" => SpecimenType::II,
            o => panic!("CREEP_CONV_TYPES: unknown type {o}"),
        })
        .collect();
    let dir = std::env::temp_dir().join(format!("backfill-creep-conv-{}", std::process::id()));
    let mut csv = String::from(
        "type,change,quantity,default_mean,changed_mean,change,noise_floor,tolerance,pass\n",
    );
    let mut failures = Vec::new();
    for t in types {
        let mut runs: Vec<(String, Vec<[f64; 4]>)> = Vec::new();
        let sets: Vec<(&str, std::ops::RangeInclusive<u64>)> = CHANGES
            .iter()
            .map(|c| (*c, 1..=n))
            .chain([("noise", n + 1..=2 * n)])
            .collect();
        for (change, seeds) in sets {
            let mut qs = Vec::new();
            for seed in seeds {
                let spec = SpecimenSpec {
                    seed,
                    ..SpecimenSpec::preset(t, Resolution::Test)
                };
                let s = genesis::build(&spec).unwrap();
                let u = run_ucs(&s, &UcsSettings::default()).unwrap();
                let c = if change == "noise" { "default" } else { change };
                let name = format!("{}-{change}-{seed}", t.label());
                let r =
                    run_creep_with(&scenario(t, seed, c), &name, &dir.join(&name), s, u).unwrap();
                let q = quantities(&r);
                eprintln!(
                    "type {} {change} seed {seed}: {q:?} ({})",
                    t.label(),
                    r.summary.status
                );
                qs.push(q);
            }
            runs.push((change.to_string(), qs));
        }
        let default = &runs[0].1;
        let noise = &runs[CHANGES.len()].1;
        for (change, qs) in &runs[1..CHANGES.len()] {
            for (qi, q) in QUANTITIES.iter().enumerate() {
                let (m0, m1) = (mean(default, qi), mean(qs, qi));
                let floor = (m0 - mean(noise, qi)).abs();
                let tol = if qi == 0 { 0.1 } else { 0.1 * m0.abs() };
                let d = m1 - m0;
                let pass = d.abs() <= floor + tol;
                csv += &format!(
                    "{},{change},{q},{m0:e},{m1:e},{d:e},{floor:e},{tol:e},{pass}\n",
                    t.label()
                );
                eprintln!(
                    "type {} {change} {q}: default {m0:.4e}, changed {m1:.4e}, change {d:+.3e}, noise floor {floor:.3e} + tol {tol:.3e}: {}",
                    t.label(),
                    if pass { "converged" } else { "NOT converged" }
                );
                if !pass {
                    failures.push(format!("type {} {change} {q}", t.label()));
                }
            }
        }
    }
    let out = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/validation");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::File::create(out.join("creep04_convergence.csv"))
        .unwrap()
        .write_all(csv.as_bytes())
        .unwrap();
    assert!(failures.is_empty(), "not converged: {failures:?}");
}
