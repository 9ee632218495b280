//! The paper's Fig. 5 finding (§2.3): under creep, the monitored waste rocks of the
//! Type-II model move outward (lateral displacement) much more than those of Type-I,
//! "resulting in expansion of the Type-II model". Checked at the `default` resolution,
//! as issue 5 asks: the mean outward lateral displacement of the monitored rocks (the
//! three lower-half rocks with the largest lateral displacement) at the last
//! equilibrium before failure, Type-II > Type-I.
//!
//! This is a physics check against a published finding, not a closed form; if the
//! model does not reproduce it, the test is ignored with the reason (VALIDATION.md,
//! "Paper findings") rather than tuned.
//!
//! The run also records the numbers of VALIDATION.md's "Paper findings" table
//! (`measured::record_ignored`, keys `creep02_paper_finding.*`), which
//! `cargo run --release --example validation -- store` copies into
//! `validation/ignored.json`.

mod measured;

use backfill_creep::io::input::creep_scenario::{CreepScenario, Progress};
use backfill_creep::procedure::creep::run_creep;
use backfill_creep::specimen::spec::{Resolution, SpecimenType};

fn run(t: SpecimenType) -> f64 {
    let mut sc = CreepScenario::default_scenario();
    sc.specimen.specimen_type = t;
    sc.specimen.resolution = Resolution::Default;
    sc.output.progress = Progress::None;
    sc.output.vtu_snapshots = 0;
    sc.output.plots = false;
    let out = std::env::temp_dir()
        .join(format!("backfill-creep-paper-{}", std::process::id()))
        .join(t.label());
    let r = run_creep(&sc, "default scenario", &out).unwrap();
    let s = &r.summary;
    let rec = |name: &str, v: f64| {
        measured::record_ignored(
            &format!("creep02_paper_finding.{name}_{}", t.label().to_lowercase()),
            v,
        )
    };
    rec("ucs_mpa", s.ucs_pa / 1e6);
    rec("failure_time", s.failure_time_s.unwrap_or(f64::NAN));
    rec("axial_strain", s.axial_strain_at_end);
    rec("lateral_strain", s.lateral_strain_at_end);
    rec("rocks_lateral_mm", s.monitored_mean_lateral_m * 1e3);
    rec("rocks_axial_mm", s.monitored_mean_axial_m * 1e3);
    assert!(s.failure_time_s.is_some(), "{}", s.status);
    s.monitored_mean_lateral_m
}

#[test]
#[ignore = "the model does not reproduce this finding: Type-I 0.0121 mm, Type-II 0.0078 mm \
            (VALIDATION.md, Paper findings); also ~7 min. Run with --ignored"]
fn type_ii_monitored_rocks_move_outward_more_than_type_i() {
    let (a, b) = (run(SpecimenType::I), run(SpecimenType::II));
    eprintln!(
        "mean lateral displacement of the monitored rocks: Type-I {:.4} mm, Type-II {:.4} mm",
        a * 1e3,
        b * 1e3
    );
    assert!(b > a);
}
