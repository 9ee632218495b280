//! summary.json reads back typed (issue 26): the summaries that older builds wrote (the
//! fine pair's, committed under `validation/study-paper-fine/cases/`) read as a
//! `CreepSummary` and write back to the same JSON value; a missing or renamed field is
//! refused with its path, never read as NaN.

use backfill_creep::results::creep::CreepSummary;
use backfill_creep::study::table::read_summary;
use std::path::{Path, PathBuf};

fn fine_summaries() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/study-paper-fine/cases");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&root)
        .unwrap()
        .map(|e| e.unwrap().path().join("summary.json"))
        .collect();
    v.sort();
    assert_eq!(v.len(), 2, "the fine pair's two summaries");
    v
}

/// Every committed summary (written by builds of 2026-12-20/21) reads typed, and its
/// typed form serialises to the JSON it was read from (numbers equal as f64; null stays
/// null: the undetermined standard errors).
#[test]
fn summaries_of_older_builds_read_typed_and_round_trip() {
    for p in fine_summaries() {
        let s: CreepSummary = read_summary(&p).unwrap_or_else(|e| panic!("{e}"));
        let back = serde_json::to_value(&s).unwrap();
        let text = std::fs::read_to_string(&p).unwrap();
        let orig: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(back, orig, "{} does not round-trip", p.display());
    }
}

/// A renamed field, a missing one and a mistyped one are refused by their paths.
#[test]
fn a_renamed_or_missing_field_is_refused_by_name() {
    let p = &fine_summaries()[0];
    let text = std::fs::read_to_string(p).unwrap();
    let dir = std::env::temp_dir().join(format!("bc-summary-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("summary.json");
    let cases = [
        (
            text.replacen("\"ucs_pa\"", "\"ucs_Pa\"", 1),
            "missing field `ucs_pa`",
        ),
        (
            text.replacen("\"slip_m\"", "\"slip\"", 1),
            "kinematics_at_last_equilibrium",
        ),
        (
            text.replacen("\"status\": \"failed\"", "\"status\": \"done\"", 1),
            "unknown run status",
        ),
    ];
    for (t, says) in cases {
        assert_ne!(t, text, "the edit applies");
        std::fs::write(&bad, t).unwrap();
        let e = read_summary(&bad).unwrap_err().to_string();
        assert!(e.contains(says), "{e}");
        assert!(e.contains("summary.json"), "{e}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
