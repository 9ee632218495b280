//! Two cheap checks of study plans (issue 29, points 2 and 4); no case is run.
//!
//! * The Slurm route (the shipped study's plan): `study plan` writes `#SBATCH
//!   --output=logs/%A_%a.log`, and Slurm opens that file before the script runs, so the
//!   folder must exist when the array is submitted. Oracle: the plan's own script: the folder of its `--output` path exists
//!   under the plan right after `study plan`, before any task ran.
//! * The angle-sweep preset (`examples/study_angle_sweep.toml`): its cases are the list
//!   written out by hand here (angles 10-80° from the axis in 10° steps, each under the
//!   one label the preset documents, seeds 1-10, 0.8 UCS, default resolution: 80 cases),
//!   and its cases at the shipped study's angles and seeds are the shipped study's, name
//!   for name and scenario hash for hash (oracle: the committed record
//!   `validation/study-paper/study.csv`).

mod measured;

use backfill_creep::specimen::spec::Resolution;
use backfill_creep::study;
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir()
        .join(format!("backfill-creep-study06-{}", std::process::id()))
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

const SWEEP: &str = "examples/study_angle_sweep.toml";

#[test]
fn the_plan_creates_the_folder_of_its_slurm_logs() {
    let plan = tmp("plan");
    assert!(!plan.exists());
    let o = Command::new(env!("CARGO_BIN_EXE_backfill-creep"))
        .args(["study", "plan"])
        .arg(root().join("examples/study_paper.toml"))
        .arg("--out")
        .arg(&plan)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let script = std::fs::read_to_string(plan.join("slurm.sh")).unwrap();
    let outputs: Vec<&str> = script
        .lines()
        .filter_map(|l| l.strip_prefix("#SBATCH --output="))
        .collect();
    assert_eq!(outputs, ["logs/%A_%a.log"], "{script}");
    let folder = Path::new(outputs[0]).parent().unwrap();
    assert!(
        plan.join(folder).is_dir(),
        "{}: the plan must create {} before a task runs",
        plan.display(),
        folder.display()
    );
    // Nothing else was needed for it: the shipped study's 30 cases, indices 0-29.
    let jobs = std::fs::read_to_string(plan.join("jobs.tsv")).unwrap();
    assert_eq!(jobs.lines().count(), 30);
    assert!(script.contains("#SBATCH --array=0-29"), "{script}");
    let _ = std::fs::remove_dir_all(&plan);
}

#[test]
fn the_angle_sweep_plans_every_angle_with_ten_seeds() {
    let s = study::spec::load(&root().join(SWEEP)).unwrap();
    let cases = s.cases().unwrap();
    // By hand: (label, angle from the axis) as the preset documents.
    let labelled = [
        ("II", 10),
        ("II", 20),
        ("II", 30),
        ("I", 40),
        ("I", 50),
        ("II", 60),
        ("II", 70),
        ("II", 80),
    ];
    let mut want: Vec<String> = Vec::new();
    for (ty, a) in labelled {
        for seed in 1..=10 {
            want.push(format!("{ty}-a{a}-s{seed}-f0.8-default"));
        }
    }
    want.sort();
    let have: Vec<String> = cases.iter().map(|c| c.name.clone()).collect();
    assert_eq!(have, want);
    assert_eq!(cases.len(), 80);
    measured::record("study06_plan_sweep.cases", cases.len() as f64);
    for c in &cases {
        let a = c.joint_angle_axis_deg;
        assert!(
            (10.0..=80.0).contains(&a) && a % 10.0 == 0.0,
            "{}: {a}",
            c.name
        );
        assert_eq!(c.stress_fraction, Some(0.8), "{}", c.name);
        assert_eq!(c.resolution, Resolution::Default, "{}", c.name);
        assert_eq!(c.readings.len(), 1, "{}", c.name);
    }
    // Every case its own specimen (angle × seed), one label per angle.
    let mut keys: Vec<&str> = cases.iter().map(|c| c.specimen_key.as_str()).collect();
    keys.sort();
    keys.dedup();
    assert_eq!(keys.len(), 80);

    // The shipped study's 30 cases are among them, hash for hash.
    let rec = study::table::read_csv(&root().join("validation/study-paper/study.csv")).unwrap();
    assert_eq!(rec.len(), 30);
    for r in &rec {
        let c = cases
            .iter()
            .find(|c| c.name == r.case)
            .unwrap_or_else(|| panic!("the sweep lacks the shipped case {}", r.case));
        assert_eq!(c.scenario_hash, r.scenario_hash, "{}", r.case);
    }
    measured::record("study06_plan_sweep.shipped_cases", rec.len() as f64);
}
