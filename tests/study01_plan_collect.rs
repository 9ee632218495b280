//! The cluster round trip of a study (issue 15, point 5): `study plan` writes one creep
//! scenario per case, a job list and a Slurm array script; the two tasks are run here
//! locally by that script (`SLURM_ARRAY_TASK_ID` set by hand, the built binary as
//! `BACKFILL_CREEP`), each a plain `backfill-creep creep --scenario`; `study collect`
//! then aggregates them. The oracle is the local `study` of the same description: its
//! study.csv must be equal, cell for cell, except `wall_time_s` (a planned task also
//! builds its specimen and UCS, a local study shares them, and wall time is never
//! repeatable).
//!
//! Cheap on purpose: two test-resolution cases of one specimen (0.8 and 0.85 of the
//! UCS), three corrosion steps each, no post-failure stage, plots and snapshots off. The
//! same local study is then resumed (both cases skipped, the same study.csv) and
//! reported (REPRODUCTION.md and its figures).

mod measured;

use backfill_creep::study;
use std::path::{Path, PathBuf};
use std::process::Command;

const STUDY: &str = r#"version = 1
name = "roundtrip"
types = ["I"]
seeds = [1]
resolutions = ["test"]
stress_fractions = [0.8, 0.85]

[scenario.overrides]
ucs = { stop_fraction = 0.9 }
creep = { post_failure_strain = 0.0, load_tolerance = 0.05, psc = { max_psc_steps = 3 } }
output = { plots = false, vtu_snapshots = 0 }
"#;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir()
        .join(format!("backfill-creep-study01-{}", std::process::id()))
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_backfill-creep")
}

/// study.csv as (header, rows), without the `wall_time_s` column.
fn table(p: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(p).unwrap();
    let head: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    let wall = head.iter().position(|h| h == "wall_time_s").unwrap();
    let rows = r
        .records()
        .map(|x| {
            x.unwrap()
                .iter()
                .enumerate()
                .filter(|(k, _)| *k != wall)
                .map(|(_, v)| v.to_string())
                .collect()
        })
        .collect();
    let head = head.into_iter().filter(|h| h != "wall_time_s").collect();
    (head, rows)
}

#[test]
fn planned_cases_collected_equal_the_local_study() {
    let base = tmp("base");
    let file = base.join("rt.toml");
    std::fs::write(&file, STUDY).unwrap();

    // The plan (through the command line) ...
    let plan = tmp("plan");
    let o = Command::new(bin())
        .args(["study", "plan"])
        .arg(&file)
        .arg("--out")
        .arg(&plan)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let jobs = std::fs::read_to_string(plan.join("jobs.tsv")).unwrap();
    assert_eq!(jobs.lines().count(), 2, "{jobs}");
    let script = std::fs::read_to_string(plan.join("slurm.sh")).unwrap();
    assert!(script.contains("#SBATCH --array=0-1"), "{script}");
    assert!(script.contains("creep --scenario"), "{script}");

    // ... its two tasks run by the Slurm script, side by side, while the local study
    // of the same description runs here.
    let tasks: Vec<_> = (0..2)
        .map(|k| {
            Command::new("bash")
                .arg(plan.join("slurm.sh"))
                .env("SLURM_ARRAY_TASK_ID", k.to_string())
                .env("SLURM_SUBMIT_DIR", &plan)
                .env("BACKFILL_CREEP", bin())
                .stdout(std::process::Stdio::piped())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    let local = tmp("local");
    let t0 = std::time::Instant::now();
    let j = study::run_study(&file, &local, Some(2)).unwrap();
    let local_s = t0.elapsed().as_secs_f64();
    assert_eq!(j.rows.len(), 2);
    for (k, t) in tasks.into_iter().enumerate() {
        let t = t.wait_with_output().unwrap();
        assert!(
            t.status.success(),
            "task {k}: {}",
            String::from_utf8_lossy(&t.stderr)
        );
    }

    let o = Command::new(bin())
        .args(["study", "collect"])
        .arg(&plan)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let (ha, ra) = table(&plan.join("study.csv"));
    let (hb, rb) = table(&local.join("study.csv"));
    assert_eq!(ha, hb);
    assert_eq!(ra.len(), 2);
    let mut differing = 0;
    for (a, b) in ra.iter().zip(&rb) {
        for (k, (x, y)) in a.iter().zip(b).enumerate() {
            if x != y {
                differing += 1;
                eprintln!("column {}: collected {x} vs local {y}", ha[k]);
            }
        }
    }
    // The hash of each row is the case's scenario hash as the plan wrote it.
    let hash = ha.iter().position(|h| h == "scenario_hash").unwrap();
    for (line, row) in jobs.lines().zip(&ra) {
        assert_eq!(line.split('\t').nth(4).unwrap(), row[hash]);
    }
    measured::record("study01_plan_collect.cases", ra.len() as f64);
    measured::record("study01_plan_collect.columns", ha.len() as f64);
    measured::record("study01_plan_collect.differing_cells", differing as f64);
    assert_eq!(differing, 0, "collected and local study.csv differ");

    // Resume: both cases are done, nothing runs, the table is the same.
    let t1 = std::time::Instant::now();
    study::run_study(&file, &local, Some(2)).unwrap();
    let resume_s = t1.elapsed().as_secs_f64();
    assert_eq!(table(&local.join("study.csv")), (hb, rb));
    assert!(resume_s < 0.2 * local_s, "resume took {resume_s} s");

    // The report and its figures.
    let o = Command::new(bin())
        .args(["study", "report"])
        .arg(&local)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(local.join("REPRODUCTION.md")).unwrap();
    for want in [
        "## Verdicts",
        "F1",
        "F5",
        "scenario hash",
        env!("CARGO_PKG_VERSION"),
    ] {
        assert!(md.contains(want), "report lacks {want}");
    }
    for fig in ["fig5", "creep_curves", "slip_opening", "static_fatigue"] {
        let p = local
            .join("reproduction-figures")
            .join(format!("{fig}.svg"));
        let svg = std::fs::read_to_string(&p).unwrap();
        roxmltree::Document::parse(&svg).unwrap();
    }
}

/// The shipped study presets are valid descriptions, and their matrices are what their
/// headers say (counted by hand from the axes: the paper study's 10 Type-I cases, 10
/// Type-II from the axis and 10 from the horizontal; the fine pair; the test study's
/// 2 types × 3 seeds; the static-fatigue curve's 3 seeds × 6 stress fractions). Every
/// case carries its resolution's calibrated β₂ (the values of the records that
/// `calibrate02_shipped_beta2` checks), and the default- and fine-resolution presets run the
/// faster equilibrium option their headers name. Nothing is run.
#[test]
fn shipped_study_presets_are_valid() {
    use backfill_creep::dem::equilibrium::Criterion;
    use backfill_creep::io::input::creep_scenario::WaveFloor;
    use backfill_creep::specimen::spec::Resolution;
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    for (file, cases) in [
        ("study_paper.toml", 30),
        ("study_paper_fine.toml", 2),
        ("study_test.toml", 6),
        ("study_static_fatigue.toml", 18),
    ] {
        let s = study::spec::load(&root.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        let cs = s.cases().unwrap();
        assert_eq!(cs.len(), cases, "{file}");
        for c in &cs {
            let spec = c
                .scenario
                .specimen_spec(file)
                .unwrap()
                .expect("a preset case builds its specimen");
            // The calibrated constants of VALIDATION.md's "PSC time scale".
            let beta2 = match c.resolution {
                Resolution::Test => 54.8,
                Resolution::Default | Resolution::Fine => 61.4,
            };
            assert_eq!(spec.cement_bond.psc.unwrap().beta2, beta2, "{}", c.name);
            assert_eq!(spec.phyllite_bond.psc.unwrap().beta2, beta2, "{}", c.name);
            if file != "study_test.toml" {
                assert_eq!(c.scenario.creep.eq_wave_floor, WaveFloor::AfterCrack);
                assert_eq!(c.scenario.creep.psc.criterion, Criterion::Both);
            }
        }
    }
}
