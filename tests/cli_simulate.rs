//! The `simulate` command end to end: the documented files and columns, a run that goes
//! unstable stops with a message and keeps what it wrote, and a checkpointed run
//! resumed from the command line ends where the continuous run ends.

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_backfill-creep"))
}

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("bc-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn header(path: &Path) -> String {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .to_string()
}

#[test]
fn simulate_writes_the_documented_files() {
    let out = tmp("files");
    let st = bin()
        .args(["simulate"])
        .arg(example("collision.toml"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    assert_eq!(
        header(&out.join("balls.csv")),
        "step,time_s,id,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s,\
         fx_N,fy_N,fz_N,mx_Nm,my_Nm,mz_Nm"
    );
    assert_eq!(
        header(&out.join("contacts.csv")),
        "step,time_s,kind,id_a,id_b,overlap_m,fn_N,fsx_N,fsy_N,fsz_N,slipping"
    );
    assert!(header(&out.join("energy.csv")).contains("balance_error_relative"));
    let rows = std::fs::read_to_string(out.join("balls.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(rows, 1 + 2 * 41, "two balls at steps 0, 10, ..., 400");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "completed");
    assert_eq!(summary["steps"], 400);
    // Contacts appear in contacts.csv while the balls touch.
    let contacts = std::fs::read_to_string(out.join("contacts.csv")).unwrap();
    assert!(contacts.lines().count() > 5);
}

#[test]
fn an_unstable_run_stops_with_a_message_and_keeps_its_output() {
    let out = tmp("unstable");
    let text = std::fs::read_to_string(example("collision.toml"))
        .unwrap()
        .replace("dt_s = 1e-5", "dt_s = 1e-3")
        .replace("end_time_s = 0.004", "end_time_s = 1.0")
        .replace("output_interval = 10", "output_interval = 1");
    let sc = out.join("unstable.toml");
    std::fs::write(&sc, text).unwrap();
    let st = bin()
        .args(["simulate"])
        .arg(&sc)
        .arg("--out")
        .arg(out.join("run"))
        .output()
        .unwrap();
    assert!(!st.status.success());
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(err.contains("unstable at step"), "{err}");
    assert!(err.contains("time step"), "{err}");
    let summary = std::fs::read_to_string(out.join("run/summary.json")).unwrap();
    assert!(summary.contains("unstable at step"), "{summary}");
    let balls = std::fs::read_to_string(out.join("run/balls.csv")).unwrap();
    assert!(
        balls.lines().count() > 3,
        "rows written before the failure are kept"
    );
    for line in balls.lines().skip(1) {
        assert!(
            !line.contains("NaN") && !line.contains("inf"),
            "garbage row: {line}"
        );
    }
}

#[test]
fn resume_from_a_checkpoint_matches_the_continuous_run() {
    let out = tmp("resume");
    let text = std::fs::read_to_string(example("box.toml")).unwrap();
    let half = out.join("half.toml");
    let full = out.join("full.toml");
    std::fs::write(&half, text.replace("steps = 10000", "steps = 600")).unwrap();
    std::fs::write(&full, text.replace("steps = 10000", "steps = 1200")).unwrap();
    let run = |args: &[&std::ffi::OsStr]| {
        let st = bin().args(args).output().unwrap();
        assert!(
            st.status.success(),
            "{}",
            String::from_utf8_lossy(&st.stderr)
        );
    };
    let ck = out.join("ck.json");
    run(&[
        "simulate".as_ref(),
        half.as_os_str(),
        "--out".as_ref(),
        out.join("a").as_os_str(),
        "--checkpoint".as_ref(),
        ck.as_os_str(),
    ]);
    run(&[
        "simulate".as_ref(),
        full.as_os_str(),
        "--out".as_ref(),
        out.join("b").as_os_str(),
        "--resume".as_ref(),
        ck.as_os_str(),
    ]);
    run(&[
        "simulate".as_ref(),
        full.as_os_str(),
        "--out".as_ref(),
        out.join("c").as_os_str(),
    ]);
    let last_rows = |p: PathBuf| -> Vec<String> {
        let s = std::fs::read_to_string(p).unwrap();
        s.lines()
            .filter(|l| l.starts_with("1200,"))
            .map(String::from)
            .collect()
    };
    let b = last_rows(out.join("b/balls.csv"));
    assert_eq!(b.len(), 125);
    assert_eq!(b, last_rows(out.join("c/balls.csv")));
}

#[test]
fn a_missing_scenario_names_the_file() {
    let st = bin()
        .args(["simulate", "/nonexistent/x.toml", "--out", "/tmp/never"])
        .output()
        .unwrap();
    assert!(!st.status.success());
    assert!(String::from_utf8_lossy(&st.stderr).contains("/nonexistent/x.toml"));
}
