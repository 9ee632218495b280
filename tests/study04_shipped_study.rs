//! The shipped reproduction study (issue 15, point 3): `examples/study_paper.toml` run on
//! 2 cores (hours; not in `cargo test`), its case table committed as
//! `validation/study-paper/` (`study.toml` and `base_scenario.toml` as resolved, the
//! `study.csv` and `study.json` that `study` wrote) and its report as `REPRODUCTION.md`
//! with `reproduction-figures/`.
//!
//! This test runs nothing. It checks that the record is the study as shipped and what the
//! code as it stands makes of it:
//! * the record's cases are the preset's, scenario hash for scenario hash (a change of
//!   the preset, the built-in scenario or a specimen preset changes a hash and fails
//!   here until the study is rerun);
//! * every case finished;
//! * the findings re-evaluated by `study::findings` from the committed `study.csv` equal
//!   the committed `study.json`'s, every number bit for bit (a change of a measure, a
//!   statistic or a verdict rule fails here until the record is regenerated with
//!   `study collect`); a negative control moves one cell by 1e-12 of itself and must
//!   change them;
//! * REPRODUCTION.md carries those verdicts and every case's hash, and (the paper
//!   study) the section "Power and equivalence" that `study power` prints from the
//!   record (issue 29, point 1).
//!
//! It is a consistency check of a record, not an oracle of truth: the report is what the
//! model gives. The numbers VALIDATION.md quotes from the study are recorded here
//! (`study04_shipped_study.<reading>.*`, the layout of `study02_paper_findings`).

mod measured;

use backfill_creep::study;
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A committed study record (`rec`, relative to the repository) checked against its
/// preset and its report (`report`, with its figures `figures` in the folder
/// `reproduction-figures/` beside it): the checks of the module doc. Returns the rows and
/// the recomputed findings.
fn check_record(
    preset: &str,
    rec: &str,
    report: &str,
    figures: &[&str],
) -> (Vec<study::table::CaseRow>, Vec<study::findings::Finding>) {
    let rec_dir = root().join(rec);
    let shipped = study::spec::load(&root().join(preset)).unwrap();
    let recorded = study::load_folder(&rec_dir).unwrap();
    let want: Vec<(String, String)> = shipped
        .cases()
        .unwrap()
        .into_iter()
        .map(|c| (c.name, c.scenario_hash))
        .collect();
    let have: Vec<(String, String)> = recorded
        .cases()
        .unwrap()
        .into_iter()
        .map(|c| (c.name, c.scenario_hash))
        .collect();
    assert_eq!(
        have, want,
        "{rec} is not a record of {preset} as it stands: rerun the study (README, \
         \"Reproduction studies\") and commit its record"
    );

    // study.csv has one row per finished case, sorted by case name, with its hash.
    let rows = study::table::read_csv(&rec_dir.join("study.csv")).unwrap();
    let mut by_name = want.clone();
    by_name.sort();
    let have_rows: Vec<(String, String)> = rows
        .iter()
        .map(|r| (r.case.clone(), r.scenario_hash.clone()))
        .collect();
    assert_eq!(
        have_rows, by_name,
        "{rec}: one row per case, with the case's hash"
    );

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(rec_dir.join("study.json")).unwrap())
            .unwrap();
    assert_eq!(
        serde_json::to_value(&recorded.spec.findings).unwrap(),
        serde_json::to_value(&shipped.spec.findings).unwrap(),
        "{rec}: the record's [findings] settings (not in any scenario hash) are the preset's"
    );
    assert_eq!(
        serde_json::to_value(&rows).unwrap(),
        json["rows"],
        "{rec}: study.json holds the rows of study.csv"
    );
    assert_eq!(json["cases_total"], want.len());
    assert_eq!(json["missing"], serde_json::json!([]));
    let evaluate = |rows: &[study::table::CaseRow]| {
        let mut found = Vec::new();
        for r in &recorded.spec.angle_from {
            found.extend(study::findings::evaluate(
                rows,
                study::spec::reading_label(*r),
                &recorded.spec.findings,
            ));
        }
        found
    };
    let found = evaluate(&rows);
    assert_eq!(
        serde_json::to_value(&found).unwrap(),
        json["findings"],
        "{rec}: the findings recomputed from study.csv differ from study.json's: regenerate \
         the record (`backfill-creep study collect DIR` on the study folder) and the report"
    );

    // The comparison can fail: one case's onset lateral displacement (F1 reads it) and
    // early-rate ratio (F4, which a one-type study evaluates too) moved by 1e-12 of
    // themselves change the recomputed findings.
    let mut moved = rows.clone();
    moved[0].monitored_lateral_onset_m *= 1.0 + 1e-12;
    moved[0].early_over_min *= 1.0 + 1e-12;
    assert_ne!(
        serde_json::to_value(evaluate(&moved)).unwrap(),
        json["findings"]
    );

    let md = std::fs::read_to_string(root().join(report)).unwrap();
    for f in &found {
        let line = format!("| {} | {} | {} | {} |", f.id, f.reading, f.claim, f.verdict);
        assert!(md.contains(&line), "{report} lacks the verdict row {line}");
    }
    for (_, hash) in &want {
        assert!(
            md.contains(hash.as_str()),
            "{report} lacks case hash {hash}"
        );
    }
    let figs = Path::new(report)
        .parent()
        .map_or_else(|| root().to_path_buf(), |p| root().join(p))
        .join("reproduction-figures");
    for fig in figures {
        let p = figs.join(format!("{fig}.svg"));
        let svg = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        roxmltree::Document::parse(&svg).unwrap();
    }
    (rows, found)
}

#[test]
fn the_committed_study_is_the_shipped_preset_and_its_findings_recompute() {
    let (rows, found) = check_record(
        "examples/study_paper.toml",
        "validation/study-paper",
        "REPRODUCTION.md",
        &["fig5", "creep_curves", "slip_opening"],
    );

    // The numbers VALIDATION.md quotes.
    let rec = |k: &str, v: f64| measured::record(&format!("study04_shipped_study.{k}"), v);
    let code = |v: &str| match v {
        "reproduced" => 1.0,
        "contradicted" => -1.0,
        _ => 0.0,
    };
    rec("cases", rows.len() as f64);
    rec(
        "failed",
        rows.iter().filter(|r| r.failed == 1).count() as f64,
    );
    rec(
        "creep_wall_time_sum_s",
        rows.iter().map(|r| r.wall_time_s).sum(),
    );
    for (label, pick) in [
        ("tf_i40", "I-a40"),
        ("tf_i50", "I-a50"),
        ("tf_ii60", "II-a60"),
        ("tf_ii70", "II-a70"),
        ("tf_ii20", "II-a20"),
        ("tf_ii30", "II-a30"),
    ] {
        let tf: Vec<f64> = rows
            .iter()
            .filter(|r| r.case.starts_with(&format!("{pick}-")) && r.failed == 1)
            .map(|r| r.failure_time_s)
            .collect();
        let geo = (tf.iter().map(|t| t.ln()).sum::<f64>() / tf.len() as f64).exp();
        rec(&format!("{label}_geo_mean"), geo);
        rec(
            &format!("{label}_min"),
            tf.iter().copied().fold(f64::INFINITY, f64::min),
        );
        rec(
            &format!("{label}_max"),
            tf.iter().copied().fold(0.0, f64::max),
        );
    }
    for f in &found {
        let id = format!("{}.{}", f.reading, f.id.to_lowercase());
        rec(&format!("{id}_verdict"), code(&f.verdict));
        rec(&format!("{id}_n_i"), f.cases.0 as f64);
        rec(&format!("{id}_n_ii"), f.cases.1 as f64);
        for (k, m) in f.measures.iter().enumerate() {
            rec(&format!("{id}_m{k}_i"), m.type_i.mean);
            rec(&format!("{id}_m{k}_ii"), m.type_ii.mean);
            rec(&format!("{id}_m{k}_sd_i"), m.type_i.sd);
            rec(&format!("{id}_m{k}_sd_ii"), m.type_ii.sd);
            rec(&format!("{id}_m{k}_verdict"), code(&m.verdict));
            for (q, (_, t)) in m.tests.iter().enumerate() {
                if let Some(t) = t {
                    rec(&format!("{id}_m{k}_p{q}"), t.p_greater);
                }
            }
            for (q, (_, b)) in m.bootstrap.iter().enumerate() {
                if let Some((lo, hi)) = b {
                    rec(&format!("{id}_m{k}_boot{q}_lo"), *lo);
                    rec(&format!("{id}_m{k}_boot{q}_hi"), *hi);
                }
            }
        }
        for (k, (_, a, b)) in f.counts.iter().enumerate() {
            rec(&format!("{id}_c{k}_i"), *a as f64);
            rec(&format!("{id}_c{k}_ii"), *b as f64);
        }
    }

    // The power table and the equivalence bounds (issue 29, point 1), as `study power`
    // prints them from the record: REPRODUCTION.md carries that section verbatim.
    let settings = &study::load_folder(&root().join("validation/study-paper"))
        .unwrap()
        .spec
        .findings;
    let section = study::power::section_md(&found, settings, Path::new("validation/study-paper"));
    let md = std::fs::read_to_string(root().join("REPRODUCTION.md")).unwrap();
    assert!(
        md.contains(&section),
        "REPRODUCTION.md lacks the power section as `backfill-creep study power \
         validation/study-paper` prints it:\n{section}"
    );
    let mut k_of: std::collections::BTreeMap<String, usize> = Default::default();
    for r in study::power::power_table(&found) {
        let id = format!("{}.{}", r.reading, r.finding.to_lowercase());
        let k = k_of.entry(id.clone()).or_default();
        rec(&format!("power.{id}_r{k}_n_normal"), r.n_normal);
        rec(
            &format!("power.{id}_r{k}_n"),
            r.n_runs.map_or(f64::NAN, |n| n as f64),
        );
        rec(&format!("power.{id}_r{k}_d"), r.d);
        *k += 1;
    }
    let mut k_of: std::collections::BTreeMap<String, usize> = Default::default();
    for e in study::power::equivalence_table(&found, settings) {
        let id = format!("{}.{}", e.reading, e.finding.to_lowercase());
        let k = k_of.entry(id.clone()).or_default();
        rec(&format!("equivalence.{id}_e{k}_margin"), e.tost.margin);
        rec(&format!("equivalence.{id}_e{k}_p"), e.tost.p);
        rec(&format!("equivalence.{id}_e{k}_bound"), e.tost.bound);
        rec(
            &format!("equivalence.{id}_e{k}_bound_over_i"),
            e.tost.bound / e.type_i_mean.abs(),
        );
        *k += 1;
    }
}

/// The static-fatigue preset's record (`validation/static-fatigue/`, report
/// `reproduction/static-fatigue/REPRODUCTION.md`): the checks of [`check_record`], and the
/// fitted line of ln t_f against σ/UCS recomputed from study.csv by `report::static_fatigue`
/// as the report prints it.
#[test]
fn the_committed_static_fatigue_curve_recomputes() {
    let report = "reproduction/static-fatigue/REPRODUCTION.md";
    let (rows, _) = check_record(
        "examples/study_static_fatigue.toml",
        "validation/static-fatigue",
        report,
        &["creep_curves", "static_fatigue"],
    );
    let sf = study::report::static_fatigue(&rows, "I");
    let (a, b, r2) = sf.line.expect("failed cases to fit");
    let g = study::report::g;
    let line = format!(
        "| I | {} | {} | {} | {} | {} |",
        sf.failed,
        sf.censored,
        g(b),
        g(a),
        g(r2)
    );
    let md = std::fs::read_to_string(root().join(report)).unwrap();
    assert!(md.contains(&line), "{report} lacks the line {line}");
    let rec = |k: &str, v: f64| measured::record(&format!("study04_shipped_study.sf.{k}"), v);
    rec("cases", rows.len() as f64);
    rec("failed", sf.failed as f64);
    rec("censored", sf.censored as f64);
    rec("slope", b);
    rec("intercept", a);
    rec("r2", r2);
    rec("lowest_failing", sf.lowest_failing.unwrap_or(f64::NAN));
    rec(
        "creep_wall_time_sum_s",
        rows.iter().map(|r| r.wall_time_s).sum(),
    );
    let mut fractions: Vec<f64> = rows.iter().map(|r| r.stress_fraction).collect();
    fractions.sort_by(f64::total_cmp);
    fractions.dedup();
    for f in fractions {
        let tf: Vec<f64> = rows
            .iter()
            .filter(|r| r.stress_fraction == f && r.failed == 1)
            .map(|r| r.failure_time_s)
            .collect();
        let key = format!("{f}").replace('.', "_");
        rec(
            &format!("tf_{key}_geo_mean"),
            (tf.iter().map(|t| t.ln()).sum::<f64>() / tf.len() as f64).exp(),
        );
        rec(&format!("tf_{key}_failed"), tf.len() as f64);
    }
}

/// The fine pair's record (`validation/study-paper-fine/`, report
/// `reproduction/fine/REPRODUCTION.md`; both cases finished, over three and two
/// sittings): the checks of [`check_record`], and the numbers of each case that
/// VALIDATION.md and the README quote, its phase wall times from its summary.json,
/// committed beside the record.
#[test]
fn the_committed_fine_pair_record_recomputes() {
    let rec_dir = "validation/study-paper-fine";
    let (rows, _) = check_record(
        "examples/study_paper_fine.toml",
        rec_dir,
        "reproduction/fine/REPRODUCTION.md",
        &["fig5", "creep_curves", "slip_opening"],
    );
    let rec = |k: &str, v: f64| measured::record(&format!("study04_shipped_study.fine_{k}"), v);
    for (tag, case) in [("i", "I-a45-s1-f0.8-fine"), ("ii", "II-a65-s1-f0.8-fine")] {
        let r = rows
            .iter()
            .find(|r| r.case == case)
            .unwrap_or_else(|| panic!("{case} is in the record"));
        assert_eq!(r.failed, 1, "{case} reached creep failure");
        let p = root()
            .join(rec_dir)
            .join("cases")
            .join(case)
            .join("summary.json");
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
        assert_eq!(
            s["scenario_hash"].as_str(),
            Some(r.scenario_hash.as_str()),
            "{}: the summary of the recorded case",
            p.display()
        );
        assert_eq!(s["failure_time_s"].as_f64(), Some(r.failure_time_s));
        let rec = |k: &str, v: f64| rec(&format!("{tag}_{k}"), v);
        rec("failure_time_s", r.failure_time_s);
        rec("balls", r.balls);
        rec("bonds", r.bonds);
        rec("corrosion_steps", r.corrosion_steps);
        rec("dem_steps", r.dem_steps);
        rec("cracks", r.cracks_tension + r.cracks_shear);
        rec("post_failure_cycles", r.post_failure_cycles);
        rec("eq_cycles_median", r.eq_cycles_median);
        rec("wall_time_s", r.wall_time_s);
        rec("sittings", s["sittings"].as_f64().unwrap());
        let t = &s["phase_wall_times_s"];
        let phase = |k: &str| t[k].as_f64().unwrap_or_else(|| panic!("phase {k}"));
        for k in ["load", "creep", "post_failure", "fits"] {
            rec(&format!("{k}_s"), phase(k));
        }
        rec(
            "load_creep_post_min",
            (phase("load") + phase("creep") + phase("post_failure")) / 60.0,
        );
        rec(
            "dilatancy_end_deg",
            s["kinematics_at_end"]["dilatancy_angle_deg"]
                .as_f64()
                .unwrap(),
        );
    }
}
