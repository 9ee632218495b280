//! Beyond one machine: `study plan` writes one creep scenario per case, a job list and
//! a Slurm array script whose tasks each run `backfill-creep creep --scenario`; `study
//! collect` aggregates the finished cases into the same study.csv and study.json.
//!
//! Layout of a planned folder `DIR`:
//! * `study.toml`, `base_scenario.toml`: the study, resolved (as a local study writes
//!   them), from which `collect` and `report` rebuild the case list;
//! * `scenarios/<case>.toml`: each case's creep scenario (exactly the local study's, so
//!   the scenario hash is the same);
//! * `jobs.tsv`: one line per case, `index<TAB>case<TAB>scenario<TAB>out<TAB>hash`
//!   (paths relative to `DIR`), index 0 to N − 1;
//! * `logs/`: the tasks' Slurm logs (`#SBATCH --output=logs/%A_%a.log`), created by the
//!   plan (Slurm opens the output file before the script runs, so the folder must exist
//!   at submission);
//! * `slurm.sh`: `sbatch --array=0-(N-1) slurm.sh` (from `DIR`); task k runs line k + 1
//!   of the job list and writes the case's `done.json`; a task whose case is done exits
//!   at once, so resubmitting resumes. `BACKFILL_CREEP` names the binary (default
//!   `backfill-creep` on the PATH).
//!
//! Each task builds its own specimen and UCS (tasks are independent); the local study
//! shares them between cases of the same specimen. Both give the same numbers (genesis
//! and UCS are deterministic); only the wall time differs.

use super::spec::Study;
use crate::error::{Error, Result};
use std::path::Path;

/// The folder of the tasks' Slurm logs (`#SBATCH --output`), relative to the plan; the
/// plan creates it.
pub const LOG_DIR: &str = "logs";

/// Write the plan of `study` into `out`; returns the number of cases.
pub fn plan(study: &Study, out: &Path) -> Result<usize> {
    let cases = study.cases()?;
    study.write_resolved(out)?;
    let sdir = out.join("scenarios");
    std::fs::create_dir_all(&sdir).map_err(|e| Error::io(&sdir, e))?;
    let mut jobs = String::new();
    for (k, c) in cases.iter().enumerate() {
        let p = sdir.join(format!("{}.toml", c.name));
        std::fs::write(
            &p,
            toml::to_string(&c.scenario).expect("a scenario serialises"),
        )
        .map_err(|e| Error::io(&p, e))?;
        jobs.push_str(&format!(
            "{k}\t{}\tscenarios/{}.toml\tcases/{}\t{}\n",
            c.name, c.name, c.name, c.scenario_hash
        ));
    }
    let p = out.join("jobs.tsv");
    std::fs::write(&p, jobs).map_err(|e| Error::io(&p, e))?;
    // Slurm opens a task's --output file before the script runs, so the script's own
    // `mkdir -p logs` comes too late: the folder must exist when the array is submitted.
    let logs = out.join(LOG_DIR);
    std::fs::create_dir_all(&logs).map_err(|e| Error::io(&logs, e))?;
    let n = cases.len();
    let script = format!(
        r#"#!/bin/bash
# Slurm array of a backfill-creep study ({n} cases): from this folder,
#   sbatch --array=0-{last} slurm.sh
# Each task runs one line of jobs.tsv (single-threaded); a finished case (done.json with
# its scenario hash) is skipped, so resubmitting resumes. A case checkpoints every 10 min
# (checkpoint.json in its folder) and a resubmitted task continues from there; set
# BACKFILL_STOP_AFTER (e.g. 23h for a 24 h limit) to stop cleanly with a checkpoint
# (exit 75) before the time limit. Then: backfill-creep study collect .
#SBATCH --job-name=backfill-study
#SBATCH --array=0-{last}
#SBATCH --cpus-per-task=1
#SBATCH --output={LOG_DIR}/%A_%a.log
set -euo pipefail
cd "${{SLURM_SUBMIT_DIR:-$(dirname "$0")}}"
mkdir -p {LOG_DIR}
BIN="${{BACKFILL_CREEP:-backfill-creep}}"
line=$(awk -F '\t' -v k="$SLURM_ARRAY_TASK_ID" '$1 == k' jobs.tsv)
[ -n "$line" ] || {{ echo "no job $SLURM_ARRAY_TASK_ID in jobs.tsv" >&2; exit 1; }}
IFS=$'\t' read -r index name scenario out hash <<< "$line"
if [ -f "$out/done.json" ] && grep -q "\"$hash\"" "$out/done.json"; then
  echo "$name: done already"
  exit 0
fi
rm -f "$out/done.json"
"$BIN" creep --scenario "$scenario" --out "$out" ${{BACKFILL_STOP_AFTER:+--stop-after "$BACKFILL_STOP_AFTER"}}
printf '{{"scenario_hash":"%s"}}\n' "$hash" > "$out/done.json"
"#,
        last = n.saturating_sub(1)
    );
    let p = out.join("slurm.sh");
    std::fs::write(&p, script).map_err(|e| Error::io(&p, e))?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let _ = std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o755));
    }
    Ok(n)
}
