//! The angle sweep's record (issue 29, `validation/angle-sweep/`): the finished cases of
//! `examples/study_angle_sweep.toml`, copied slimmed by `validation/angle-sweep/slim.py`
//! (summary.json, done.json, scenario.toml unchanged; history.csv and rocks.csv thinned
//! to the rows `study::table` reads), and the `study.csv`, `mechanism.csv` and
//! `study.json` that `study collect` made of them. The sweep runs over sittings
//! (`validation/angle-sweep/run.sh`, hours per seed block on one core), so the record
//! may hold only part of the 80 cases.
//!
//! This test runs nothing. It checks that the record is the preset's and what the code
//! as it stands makes of it:
//! * the record's study is the preset (case names and scenario hashes equal), and every
//!   committed case folder is one of its cases, finished with that hash;
//! * the rows and mechanism rows recomputed from the committed case folders equal the
//!   committed `study.csv` and `mechanism.csv`, every cell (a change of a measure fails
//!   here until `study collect validation/angle-sweep` is rerun);
//! * the sweep analysis (transition, trends) runs on them.
//!
//! A consistency check of a record, not an oracle of truth.

mod measured;

use backfill_creep::study;
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn the_committed_sweep_cases_recompute() {
    let rec = root().join("validation/angle-sweep");
    let shipped = study::spec::load(&root().join("examples/study_angle_sweep.toml")).unwrap();
    let recorded = study::load_folder(&rec).unwrap();
    let names = |s: &study::spec::Study| -> Vec<(String, String)> {
        s.cases()
            .unwrap()
            .into_iter()
            .map(|c| (c.name, c.scenario_hash))
            .collect()
    };
    assert_eq!(
        names(&shipped),
        names(&recorded),
        "the record is not the preset's sweep"
    );
    let cases = recorded.cases().unwrap();
    // Every committed case folder is a finished case of the sweep.
    let mut committed = 0;
    for e in std::fs::read_dir(rec.join("cases")).unwrap() {
        let name = e.unwrap().file_name().into_string().unwrap();
        let c = cases
            .iter()
            .find(|c| c.name == name)
            .unwrap_or_else(|| panic!("{name} is not a case of the sweep"));
        assert!(
            study::table::is_done(&rec.join("cases").join(&name), &c.scenario_hash),
            "{name} is not finished with its scenario's hash"
        );
        committed += 1;
    }
    let (rows, missing) = study::table::collect_rows(&rec, &cases).unwrap();
    assert_eq!(rows.len(), committed);
    assert_eq!(rows.len() + missing.len(), 80);
    measured::record("study09_angle_sweep_record.cases", rows.len() as f64);
    let stored = study::table::read_csv(&rec.join("study.csv")).unwrap();
    let text = |r: &[study::table::CaseRow]| serde_json::to_string(r).unwrap();
    assert_eq!(
        text(&rows),
        text(&stored),
        "study.csv is not what the cases give"
    );
    let mech =
        study::mechanism::collect(&rec, &cases, |c| rows.iter().any(|r| r.case == c.name)).unwrap();
    let stored_mech = study::mechanism::read_csv(&rec.join("mechanism.csv")).unwrap();
    assert_eq!(
        serde_json::to_string(&mech).unwrap(),
        serde_json::to_string(&stored_mech).unwrap(),
        "mechanism.csv is not what the cases give"
    );
    let a = study::sweep::analyse(&rows, &mech);
    assert_eq!(a.angles.iter().map(|s| s.n).sum::<usize>(), rows.len());
    eprintln!("{}", study::sweep::section_md(&a));
}
