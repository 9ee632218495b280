//! Single-seed records of the creep run (issue 27 point 4), `#[ignore]`d for their cost
//! (four test-resolution Type-I creep runs to failure, about 10 min on one core) and
//! stored in `validation/ignored.json` under `creep06.` with the physics fingerprint that
//! made them (`validation/records.json`):
//!
//! ```sh
//! cargo test --release --test creep06_single_seed_records -- --ignored --nocapture
//! cargo run --release --example validation -- store
//! ```
//!
//! They are records, not oracles: one seed cannot show an effect on the seed mean, and
//! the oracle for both is the C14 convergence ensemble (`tests/creep04_convergence.rs`).
//! Each keeps a sanity bound that only a gross change of the creep path would exceed.

mod measured;

use backfill_creep::io::input::creep_scenario::{CreepScenario, Progress, StageSpec};
use backfill_creep::procedure::creep::CreepJob;
use backfill_creep::procedure::ucs::run_ucs;
use backfill_creep::results::creep::CreepRun;
use backfill_creep::results::ucs::{UcsResult, UcsSettings};
use backfill_creep::specimen::genesis::{self, Specimen};
use backfill_creep::specimen::spec::{Resolution, SpecimenSpec, SpecimenType};
use std::path::PathBuf;
use std::sync::OnceLock;

/// The Type-I seed-1 test specimen and its UCS (built once).
fn prepared() -> &'static (Specimen, UcsResult) {
    static I: OnceLock<(Specimen, UcsResult)> = OnceLock::new();
    I.get_or_init(|| {
        let s = genesis::build(&SpecimenSpec::preset(SpecimenType::I, Resolution::Test)).unwrap();
        let u = run_ucs(&s, &UcsSettings::default()).unwrap();
        (s, u)
    })
}

/// The creep01 scenario at `fraction` of the UCS, without the post-failure stage (the
/// records are times to failure).
fn scenario(fraction: f64) -> CreepScenario {
    let mut sc = CreepScenario::default_scenario();
    sc.specimen.specimen_type = SpecimenType::I;
    sc.specimen.resolution = Resolution::Test;
    sc.creep.stages = vec![StageSpec {
        stress_pa: None,
        stress_fraction_of_ucs: Some(fraction),
        duration_s: None,
    }];
    sc.creep.post_failure_strain = 0.0;
    sc.output.progress = Progress::None;
    sc.output.vtu_snapshots = 2;
    sc
}

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir()
        .join(format!("backfill-creep-creep06-{}", std::process::id()))
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn run_sc(sc: &CreepScenario, name: &str) -> CreepRun {
    let (s, u) = prepared();
    CreepJob::new(sc, name, &out_dir(name))
        .on(s.clone(), u.clone())
        .run()
        .unwrap()
}

fn run(fraction: f64, name: &str) -> CreepRun {
    run_sc(&scenario(fraction), name)
}

/// The default run at 0.8 of the UCS (shared).
fn run_i() -> &'static CreepRun {
    static R: OnceLock<CreepRun> = OnceLock::new();
    R.get_or_init(|| run(0.8, "type_i_0.8"))
}

/// A regression record, not an oracle: C14's representative row (the load ramp halved,
/// 0.1 → 0.05 /s) run on one specimen, the Type-I seed-1 one, against the default run.
/// A single seed cannot show that the ramp leaves the seed mean of ln t_f unchanged:
/// that oracle is the C14 convergence ensemble (`tests/creep04_convergence.rs`, paired
/// runs over three seeds, `#[ignore]`d for its cost; its measured values are in
/// `validation/ignored.json`). This test records Δ ln t_f of the one seed for
/// VALIDATION.md and keeps a sanity bound on it: the 0.1 tolerance of C14 plus three
/// standard deviations of the per-seed paired change the ensemble measured for this row
/// (an order of 25 % in t_f), which only a gross change of the creep path would exceed.
#[test]
#[ignore = "record: two test-resolution creep runs (~5 min)"]
fn halved_load_ramp_single_seed_record() {
    let mut sc = scenario(0.8);
    sc.creep.load_strain_rate_per_s *= 0.5;
    let slow = run_sc(&sc, "ramp_half");
    let def = run_i();
    let d = slow.summary.failure_time_s.expect("failed").ln()
        - def.summary.failure_time_s.expect("failed").ln();
    let sd = measured::stored("creep04.I.ramp_half.ln_failure_time.paired_sd");
    eprintln!(
        "ramp halved: Δ ln t_f = {d:+.4} (bound 0.1 + 3 × {sd:.4}); bonds broken in loading \
         {} (default {})",
        slow.summary.bonds_broken_in_loading, def.summary.bonds_broken_in_loading
    );
    measured::record_ignored("creep06.ramp_half_dln_tf", d);
    measured::record_ignored(
        "creep06.ramp_half_bonds_broken_in_loading",
        slow.summary.bonds_broken_in_loading as f64,
    );
    measured::record_ignored(
        "creep06.default_bonds_broken_in_loading",
        def.summary.bonds_broken_in_loading as f64,
    );
    assert!(
        d.abs() <= 0.1 + 3.0 * sd,
        "Δ ln t_f {d} beyond 0.1 + 3 × {sd}"
    );
}

/// A regression record, not an oracle: the times to failure of one specimen (Type-I,
/// seed 1) at 0.75, 0.8 and 0.85 of the UCS, recorded for VALIDATION.md. Their strict
/// order is kept as a sanity bound only: the three differ by about four decades, so the
/// order says nothing about the slope of ln t_f against the stress, and one seed says
/// nothing about the seed scatter. The ensemble oracle for the effect of a change on
/// ln t_f is the C14 convergence ensemble (`tests/creep04_convergence.rs`, `#[ignore]`d).
#[test]
#[ignore = "record: three test-resolution creep runs (~8 min)"]
fn creep_stress_order_single_seed_record() {
    let lo = run(0.75, "type_i_0.75");
    let mid = run_i();
    let hi = run(0.85, "type_i_0.85");
    let t = |r: &CreepRun| r.summary.failure_time_s.expect("failed");
    eprintln!(
        "time to failure: {:.4e} s at 0.75 UCS, {:.4e} s at 0.8, {:.4e} s at 0.85",
        t(&lo),
        t(mid),
        t(&hi)
    );
    measured::record_ignored("creep06.tf_0_75", t(&lo));
    measured::record_ignored("creep06.tf_0_8", t(mid));
    measured::record_ignored("creep06.tf_0_85", t(&hi));
    assert!(t(&hi) < t(mid) && t(mid) < t(&lo));
}
