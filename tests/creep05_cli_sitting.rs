//! Sittings from the command line: `--checkpoint-every` and `--stop-after` of `creep`
//! and `study` ([`backfill_creep::procedure::creep::checkpoint`]).
//!
//! * Bad values are refused at once, naming the argument and the accepted range.
//! * `creep --stop-after` stops at the first creep equilibrium after the wall time, with
//!   exit status 75, a checkpoint and no summary.json (the run is not finished); the
//!   bitwise resume itself is `creep01_runs::a_run_stopped_and_resumed_twice_ends_as_the_run_not_stopped`.
//! * `study --stop-after` past its deadline starts no case and exits 75 naming the cases
//!   left.
//! * `study --status-every` prints a status line per running case at that interval:
//!   while the specimen is built, then with the run's latest row (the load's DEM steps,
//!   rising).
//!
//! Cost: two test-resolution geneses and UCS tests and load stages (~1-2 min).

use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_backfill-creep"))
}

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("bc-creep05-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn example(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
}

/// Run `c` with `--out out`; its stderr, after checking that it stopped on request
/// (exit status 75) and said how to go on.
fn stopped(mut c: Command, out: &std::path::Path, says: &str) -> String {
    let o = c.arg("--out").arg(out).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(75), "{err}");
    assert!(err.contains(says), "expected `{says}` in: {err}");
    err
}

#[rstest::rstest]
#[case("creep", &["--stop-after", "0"], "--stop-after", "accepted: a finite duration > 0")]
#[case("creep", &["--stop-after", "soon"], "--stop-after", "not a duration")]
#[case("creep", &["--checkpoint-every=-5min"], "--checkpoint-every", "accepted: a finite duration > 0")]
#[case("study", &["--stop-after", "inf"], "--stop-after", "accepted: a finite duration > 0")]
#[case("study", &["--checkpoint-every", "0s"], "--checkpoint-every", "accepted: a finite duration > 0")]
#[case("creep", &["--stop-after", "1e20"], "--stop-after", "accepted: a wall time in (0, 1e9 s]")]
#[case("study", &["--checkpoint-every", "40yr"], "--checkpoint-every", "accepted: a wall time in (0, 1e9 s]")]
#[case("study", &["--status-every", "0"], "--status-every", "accepted: a finite duration > 0")]
fn bad_values_are_refused_naming_the_argument(
    #[case] command: &str,
    #[case] args: &[&str],
    #[case] field: &str,
    #[case] words: &str,
) {
    let out = out_dir("bad");
    let mut c = bin();
    c.arg(command);
    if command == "study" {
        c.arg(example("study_test.toml"));
    } else {
        c.args(["--resolution", "test"]);
    }
    let o = c.args(args).arg("--out").arg(&out).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert!(
        err.contains(field) && err.contains(words),
        "{args:?}: expected `{field}` and `{words}` in: {err}"
    );
    assert!(!out.exists(), "nothing written");
}

#[test]
fn creep_stop_after_leaves_a_checkpoint_and_exits_75() {
    let out = out_dir("stop");
    let mut c = bin();
    c.args(["creep", "--type", "I", "--resolution", "test"])
        .args(["--stop-after", "1s"]);
    let err = stopped(c, &out, "run the same command again to resume");
    assert!(out.join("checkpoint.json").is_file(), "{err}");
    assert!(
        !out.join("summary.json").exists(),
        "an unfinished run has no summary"
    );
    // What it had written stays: the specimen and UCS caches, the load snapshot.
    for f in ["specimen.json", "ucs_cache.json", "cracks.csv", "creep.pvd"] {
        assert!(out.join(f).is_file(), "{f} kept");
    }
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn study_past_its_deadline_starts_no_case_and_exits_75() {
    let out = out_dir("study");
    let mut c = bin();
    c.arg("study")
        .arg(example("study_test.toml"))
        .args(["--jobs", "2", "--stop-after", "1e-9s"]);
    let err = stopped(c, &out, "6 case(s) not finished at --stop-after");
    assert!(
        !out.join("specimens").exists()
            || std::fs::read_dir(out.join("specimens"))
                .unwrap()
                .next()
                .is_none(),
        "no genesis started: {err}"
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn study_status_lines_report_each_running_case() {
    let out = out_dir("status");
    std::fs::create_dir_all(&out).unwrap();
    let file = out.join("one.toml");
    std::fs::write(
        &file,
        "version = 1\nname = \"status\"\ntypes = [\"I\"]\nseeds = [1]\n\
         resolutions = [\"test\"]\nstress_fractions = [0.8]\n\n[scenario.overrides]\n\
         output = { vtu_snapshots = 0, plots = false }\n",
    )
    .unwrap();
    let mut c = bin();
    c.arg("study").arg(&file).args([
        "--jobs",
        "1",
        "--status-every",
        "0.5s",
        "--stop-after",
        "1s",
    ]);
    let err = stopped(
        c,
        &out.join("study"),
        "1 case(s) not finished at --stop-after",
    );
    let case = "I-a45-s1-f0.8-test";
    let status: Vec<&str> = err
        .lines()
        .filter(|l| l.contains(&format!("study: status {case} (")))
        .collect();
    // Genesis and the UCS take seconds: lines before the first row.
    assert!(
        status.iter().any(|l| l.ends_with("(no history row yet)")),
        "{err}"
    );
    // The load (thousands of steps, seconds) posts its rows; their DEM steps rise.
    let steps: Vec<u64> = status
        .iter()
        .filter_map(|l| {
            l.split(": load, stage 1, PSC time 0.0000e0 s, DEM step ")
                .nth(1)
        })
        .map(|t| t.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert!(!steps.is_empty(), "no load status line: {err}");
    assert!(steps.windows(2).all(|w| w[0] <= w[1]), "{steps:?}");
    assert!(steps[0] > 0, "{steps:?}");
    let _ = std::fs::remove_dir_all(&out);
}
