//! Cheap checks of study plans (issue 29, point 4); no case is run.
//!
//! * The Slurm route (the shipped study's plan): `study plan` writes `#SBATCH
//!   --output=logs/%A_%a.log`, and Slurm opens that file before the script runs, so the
//!   folder must exist when the array is submitted. Oracle: the plan's own script: the folder of its `--output` path exists
//!   under the plan right after `study plan`, before any task ran.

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
