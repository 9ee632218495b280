//! The paper's findings F1-F5 over seeds (issue 15, point 4): the small study
//! `examples/study_test.toml` (test resolution, Type-I and Type-II, seeds 1-3, 0.8 of each
//! specimen's UCS until failure, then the post-failure stage) run with `study`, its
//! findings evaluated by `study::findings` (Welch's t, one-sample t, seeded bootstrap; the
//! measures and common points are in that module's doc), and the report written.
//!
//! A finding the model reproduces is asserted (its verdict must stay "reproduced");
//! one it does not reproduce is recorded with its numbers, never made to pass by tuning
//! a parameter. Every statistic is recorded for VALIDATION.md (`measured::record_ignored`,
//! keys `study02_paper_findings.*`; `cargo run --profile test --example validation --
//! store` keeps them in `validation/ignored.json`).
//!
//! The study folder is `target/study-test/` (REPRODUCTION.md and figures in it); it
//! resumes, so a second run only re-evaluates.
//!
//! Replaces `creep02_paper_finding` (one default-resolution run per type, no statistic).

mod measured;

use backfill_creep::study;
use std::path::{Path, PathBuf};

/// The findings this model reproduces at the test resolution (asserted): the verdicts
/// of the run recorded in VALIDATION.md ("Paper findings").
const REPRODUCED: &[&str] = &["F4"];

fn out_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target"))
        .join("study-test")
}

#[test]
#[ignore = "six test-resolution creep runs to failure with post-failure stages (about 11
            minutes on 2 shared cores); run with --ignored"]
fn paper_findings_over_three_seeds_per_type() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/study_test.toml");
    let out = out_dir();
    let t0 = std::time::Instant::now();
    let j = study::run_study(&file, &out, None).unwrap();
    eprintln!("study: {:.1} s wall time", t0.elapsed().as_secs_f64());
    let s = study::load_folder(&out).unwrap();
    let report = study::report::write_report(&s, &j, &out, None).unwrap();
    eprintln!("report: {}", report.display());
    assert_eq!(j.rows.len(), 6, "every case finished");
    assert!(
        j.rows.iter().all(|r| r.failed == 1),
        "every run fails at 0.8 UCS"
    );

    let rec = |k: &str, v: f64| measured::record_ignored(&format!("study02_paper_findings.{k}"), v);
    let code = |v: &str| match v {
        "reproduced" => 1.0,
        "contradicted" => -1.0,
        _ => 0.0,
    };
    for ty in ["i", "ii"] {
        let tf: Vec<f64> = j
            .rows
            .iter()
            .filter(|r| r.specimen_type.to_lowercase() == ty)
            .map(|r| r.failure_time_s)
            .collect();
        rec(&format!("tf_mean_{ty}"), backfill_creep::stats::mean(&tf));
        rec(
            &format!("tf_min_{ty}"),
            tf.iter().copied().fold(f64::INFINITY, f64::min),
        );
        rec(
            &format!("tf_max_{ty}"),
            tf.iter().copied().fold(0.0, f64::max),
        );
    }
    for f in &j.findings {
        let id = f.id.to_lowercase();
        eprintln!("{} ({}): {} -> {}", f.id, f.reading, f.claim, f.verdict);
        rec(&format!("{id}_verdict"), code(&f.verdict));
        for (k, m) in f.measures.iter().enumerate() {
            // Lengths in mm, as the findings scale them.
            rec(&format!("{id}_m{k}_i"), m.type_i.mean);
            rec(&format!("{id}_m{k}_ii"), m.type_ii.mean);
            rec(&format!("{id}_m{k}_sd_i"), m.type_i.sd);
            rec(&format!("{id}_m{k}_sd_ii"), m.type_ii.sd);
            rec(&format!("{id}_m{k}_verdict"), code(&m.verdict));
            for (q, (label, t)) in m.tests.iter().enumerate() {
                if let Some(t) = t {
                    rec(&format!("{id}_m{k}_t{q}"), t.t);
                    rec(&format!("{id}_m{k}_p{q}"), t.p_greater);
                }
                eprintln!("  {} at {}: {label}: {t:?}", m.name, m.at);
            }
            for (q, (_, b)) in m.bootstrap.iter().enumerate() {
                if let Some((lo, hi)) = b {
                    rec(&format!("{id}_m{k}_boot{q}_lo"), *lo);
                    rec(&format!("{id}_m{k}_boot{q}_hi"), *hi);
                }
            }
            eprintln!(
                "  {}: Type-I {:?}, Type-II {:?}: {}",
                m.name, m.type_i, m.type_ii, m.verdict
            );
        }
        for (k, (label, a, b)) in f.counts.iter().enumerate() {
            rec(&format!("{id}_c{k}_i"), *a as f64);
            rec(&format!("{id}_c{k}_ii"), *b as f64);
            eprintln!("  {label}: Type-I {a}, Type-II {b}");
        }
    }
    for id in REPRODUCED {
        let f = j.findings.iter().find(|f| f.id == *id).unwrap();
        assert_eq!(f.verdict, "reproduced", "{id}: {f:?}");
    }
}
