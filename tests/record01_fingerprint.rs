//! The physics fingerprint and the stamps of the stored records (`src/fingerprint.rs`,
//! VALIDATION.md row V1; issue 27, point 1).
//!
//! * The fingerprint is deterministic: two canonical runs give the same value, part by
//!   part, and the run takes well under 5 s.
//! * A change of one unit in the last place of one contact-law input (the vessel's ball
//!   modulus) gives another fingerprint, and the record check then works both ways: a
//!   record stamped with the fingerprint of the physics as it stands passes, a record
//!   stamped with the nudged physics' fingerprint is rejected with a message naming the
//!   record and the command that regenerates it (and so is the current record if the
//!   physics were the nudged one).
//! * The committed manifest `validation/records.json` passes the checks against the
//!   physics as it stands: every record current, every stored key and record file owned.
//!   This is the pin: a change of physics fails here and in `validation -- check` until
//!   the records are regenerated. (The fingerprint itself is a hash, not a measured
//!   number, so it is not recorded for VALIDATION.md.)

use backfill_creep::fingerprint::{
    Fingerprints, Manifest, Nudge, Record, canonical_parts, check_coverage, check_records,
    fingerprint_with, fingerprints_with,
};
use std::path::Path;
use std::sync::OnceLock;
use std::time::Instant;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The current fingerprints, computed once for this binary.
fn both() -> &'static Fingerprints {
    static FP: OnceLock<Fingerprints> = OnceLock::new();
    FP.get_or_init(|| fingerprints_with(Nudge::None).unwrap())
}

/// The current physics fingerprint.
fn current() -> &'static str {
    &both().physics
}

/// The fingerprints with another physics value.
fn with_physics(p: &str) -> Fingerprints {
    Fingerprints {
        physics: p.into(),
        fit: both().fit.clone(),
        implicit: both().implicit.clone(),
    }
}

fn record(id: &str, fingerprint: &str) -> Manifest {
    Manifest {
        about: vec![],
        records: vec![Record {
            id: id.into(),
            keys: vec!["heavy01.".into()],
            files: vec![],
            command: "cargo test --release --test heavy01 -- --ignored".into(),
            fingerprint: fingerprint.into(),
            fit_fingerprint: None,
            implicit_fingerprint: None,
            date: "2026-12-22".into(),
            made: "regenerated".into(),
        }],
    }
}

#[test]
fn the_fingerprint_is_deterministic_and_quick() {
    let t = Instant::now();
    let a = canonical_parts(Nudge::None).unwrap();
    let secs = t.elapsed().as_secs_f64();
    let b = canonical_parts(Nudge::None).unwrap();
    eprintln!("canonical run: {secs:.3} s; parts {a:016x?}");
    assert_eq!(a, b, "two canonical runs differ");
    assert_eq!(current(), fingerprint_with(Nudge::None).unwrap());
    assert_eq!(current().len(), 16);
    // the seven parts are distinct states
    for i in 0..a.len() {
        for j in 0..i {
            assert_ne!(a[i].1, a[j].1, "{} and {} hash alike", a[i].0, a[j].0);
        }
    }
    assert!(secs < 5.0, "the canonical run took {secs} s");
}

#[test]
fn the_canonical_run_exercises_what_it_covers() {
    let e = backfill_creep::fingerprint::exercised().unwrap();
    eprintln!("{e:#?}");
    assert_eq!(e.tension, (1, 0), "tension pair: one tensile crack");
    assert_eq!(e.shear, (0, 1), "shear pair: one shear crack");
    assert_eq!(
        e.static_fatigue,
        (1, 0),
        "the corroded bond breaks in tension"
    );
    assert!(
        e.static_fatigue_psc_time > 0.0,
        "broken by corrosion, in PSC time"
    );
    // not asserted (see the module doc of src/fingerprint.rs): the vessel's corrosion
    // steps and its cylinder contacts at the end, both 0 as the run is tuned today
    assert!(
        e.vessel_slip_dissipation > 0.0,
        "some vessel contact slipped"
    );
    assert!(e.vessel_servo_travel > 0.0, "the servo moved its wall");
    assert!(e.vessel_bonds > 0);
    assert!(e.genesis_clumps > 0 && e.genesis_bonds > 0);
    let c = &e.implicit_counts;
    assert!(
        e.implicit_corrosion_steps > 0 && c.converged > 0 && c.iterations > c.converged,
        "the implicit part corrodes and its solves iterate: {c:?}"
    );
    assert!(
        e.implicit_cracks > 0 && c.fallback_crack > 0 && c.fallback_singular > 0,
        "the implicit part falls back after a crack and as singular (VALIDATION V1c): {c:?}"
    );
}

#[test]
fn a_one_ulp_change_of_a_stiffness_makes_the_records_stale() {
    let nudged = fingerprint_with(Nudge::GrainModulusUlp).unwrap();
    eprintln!("fingerprint {} ; ball modulus + 1 ulp: {nudged}", current());
    assert_ne!(nudged, current(), "one ulp of the ball modulus is not seen");

    // a record made by the physics as it stands passes
    assert!(check_records(&record("heavy01", current()), both()).is_empty());
    // a record made by the nudged physics fails, naming itself and its command
    let bad = check_records(&record("heavy01", &nudged), both());
    assert_eq!(bad.len(), 1, "{bad:?}");
    assert!(
        bad[0].contains("heavy01") && bad[0].contains("stale"),
        "{}",
        bad[0]
    );
    assert!(
        bad[0].contains("cargo test --release --test heavy01 -- --ignored"),
        "{}",
        bad[0]
    );
    assert!(bad[0].contains(&nudged) && bad[0].contains(current()));
    // and the other way: had the physics moved, today's record would be stale
    assert_eq!(
        check_records(&record("heavy01", current()), &with_physics(&nudged)).len(),
        1
    );
}

#[test]
fn the_fit_is_fingerprinted_apart_from_the_physics() {
    // The parts are independent runs, so a change of the physics leaves the fit's
    // fingerprint as it is, and the physics fingerprint is that of every part but the
    // fit.
    let nudged = fingerprints_with(Nudge::GrainModulusUlp).unwrap();
    assert_ne!(nudged.physics, both().physics);
    assert_eq!(nudged.fit, both().fit);
    assert_ne!(both().fit, both().physics);
    // A record with fitted numbers is stale when the fit moves; one without is not.
    let other_fit = Fingerprints {
        physics: current().into(),
        fit: "0123456789abcdef".into(),
        implicit: both().implicit.clone(),
    };
    let plain = record("heavy01", current());
    assert!(check_records(&plain, &other_fit).is_empty());
    let mut fitted = record("heavy01", current());
    fitted.records[0].fit_fingerprint = Some(both().fit.clone());
    assert!(check_records(&fitted, both()).is_empty());
    let bad = check_records(&fitted, &other_fit);
    assert_eq!(bad.len(), 1, "{bad:?}");
    assert!(
        bad[0].contains("fitted numbers are stale")
            && bad[0].contains(&both().fit)
            && bad[0].contains("0123456789abcdef")
            && bad[0].contains("--test heavy01"),
        "{}",
        bad[0]
    );
    // Stamping renews the fit fingerprint only where the record has one.
    let mut m = fitted.clone();
    m.records.push(record("heavy02", "old").records[0].clone());
    m.records[1].keys = vec!["heavy02.".into()];
    let ids = m.stamp_keys(
        &["heavy01.a".into(), "heavy02.b".into()],
        &other_fit,
        "2026-12-23",
    );
    assert_eq!(ids, vec!["heavy01", "heavy02"]);
    assert_eq!(
        m.records[0].fit_fingerprint.as_deref(),
        Some("0123456789abcdef")
    );
    assert_eq!(m.records[1].fit_fingerprint, None);
    assert_eq!(m.records[1].fingerprint, current());
}

#[test]
fn the_implicit_solve_is_fingerprinted_apart_from_the_physics() {
    // The implicit part is its own run: the physics nudge leaves it, and it differs
    // from the other two.
    let nudged = fingerprints_with(Nudge::GrainModulusUlp).unwrap();
    assert_eq!(nudged.implicit, both().implicit);
    assert_ne!(both().implicit, both().physics);
    assert_ne!(both().implicit, both().fit);
    // A record made with the implicit equilibrium is stale when it moves; one without
    // is not; stamping renews it only where the record has one.
    let other = Fingerprints {
        implicit: "fedcba9876543210".into(),
        ..both().clone()
    };
    let plain = record("heavy01", current());
    assert!(check_records(&plain, &other).is_empty());
    let mut made = record("heavy01", current());
    made.records[0].implicit_fingerprint = Some(both().implicit.clone());
    assert!(check_records(&made, both()).is_empty());
    let bad = check_records(&made, &other);
    assert_eq!(bad.len(), 1, "{bad:?}");
    assert!(
        bad[0].contains("implicit equilibrium")
            && bad[0].contains(&both().implicit)
            && bad[0].contains("fedcba9876543210")
            && bad[0].contains("--test heavy01"),
        "{}",
        bad[0]
    );
    let mut m = made.clone();
    m.records
        .push(record("heavy02", current()).records[0].clone());
    m.records[1].keys = vec!["heavy02.".into()];
    m.stamp_keys(
        &["heavy01.a".into(), "heavy02.b".into()],
        &other,
        "2026-12-25",
    );
    assert_eq!(
        m.records[0].implicit_fingerprint.as_deref(),
        Some("fedcba9876543210")
    );
    assert_eq!(m.records[1].implicit_fingerprint, None);
}

#[test]
fn the_manifest_checks_its_own_form_and_coverage() {
    let mut m = record("heavy01", current());
    m.records.push(Record {
        id: "heavy01".into(),
        keys: vec![],
        files: vec!["validation/x/a.csv".into()],
        command: " ".into(),
        fingerprint: current().into(),
        fit_fingerprint: None,
        implicit_fingerprint: None,
        date: "22.12.2026".into(),
        made: "guessed".into(),
    });
    let bad = check_records(&m, both());
    assert_eq!(
        bad.len(),
        4,
        "twice, no command, bad date, bad made: {bad:?}"
    );
    let keys = vec!["heavy01.a".to_string(), "orphan.b".to_string()];
    let files = vec!["validation/y/b.csv".to_string()];
    let cov = check_coverage(&m, &keys, &files);
    assert_eq!(
        cov.len(),
        3,
        "orphan key, missing a.csv, unowned b.csv: {cov:?}"
    );
    assert!(cov[0].contains("orphan.b"));
}

#[test]
fn the_committed_records_are_current_and_cover_every_stored_value() {
    let text = std::fs::read_to_string(root().join("validation/records.json")).unwrap();
    let m = Manifest::parse(&text).unwrap();
    let problems = check_records(&m, both());
    assert!(
        problems.is_empty(),
        "stale records (regenerate each with its command):\n{}",
        problems.join("\n")
    );
    let store: serde_json::Map<String, serde_json::Value> = serde_json::from_str(
        &std::fs::read_to_string(root().join("validation/ignored.json")).unwrap(),
    )
    .unwrap();
    let keys: Vec<String> = store.keys().cloned().collect();
    // the files are those the example's walk finds; here every listed file must exist
    let listed: Vec<String> = m.records.iter().flat_map(|r| r.files.clone()).collect();
    for f in &listed {
        assert!(root().join(f).is_file(), "{f} is listed but not there");
    }
    let cov = check_coverage(&m, &keys, &listed);
    assert!(cov.is_empty(), "{}", cov.join("\n"));
    // the manifest is written as `store` writes it
    assert_eq!(
        m.to_json(),
        text,
        "validation/records.json is not in its written form"
    );
}
