//! PSC oracle 7: stress corrosion from the command line. `simulate` runs
//! `examples/psc_single_bond.toml` (the single bond of oracle 5 under a constant
//! tension P = 0.6 P_c, ramped in by the DEM run, then the scenario's `[psc]` section)
//! and its time to failure in summary.json must match the quadrature of the rate law
//! (`psckit::quadrature_time_to_failure`, the integral oracle 5 uses), computed here
//! from the parameters the scenario file itself gives.
//!
//! Tolerance 0.5 %: the accuracy control at bound 1e-3 integrates the rate law by
//! forward Euler in the radius with forces frozen over a step, an error of about half
//! the bound (VALIDATION row P5a measures 5.0e-4 in process).

use backfill_creep::io::input::scenario;
use std::path::{Path, PathBuf};
use std::process::Command;

mod measured;
mod psckit;

fn example() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/psc_single_bond.toml")
}

#[test]
fn cli_time_to_failure_matches_the_quadrature() {
    // The oracle's inputs, read from the scenario (so file and oracle cannot drift).
    let sc = scenario::load(&example()).unwrap();
    let w = &sc.world;
    let bm = &w.bond_materials[0];
    let psc = bm.psc.unwrap();
    let p = w.loads[0].force.length();
    let r0 = bm.radius_multiplier * w.balls.radius[0].min(w.balls.radius[1]);
    let exact =
        psckit::quadrature_time_to_failure(p, r0, bm.tensile_strength, psc.beta1_m_s, psc.beta2);

    let out = std::env::temp_dir().join(format!("bc-psc07-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let st = Command::new(env!("CARGO_BIN_EXE_backfill-creep"))
        .arg("simulate")
        .arg(example())
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );

    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "completed");
    assert_eq!(summary["psc"]["end"], "failure", "{summary}");
    let t = summary["psc"]["psc_time"].as_f64().unwrap();
    let err = (t - exact) / exact;
    eprintln!("CLI t_f = {t:.6e} s, quadrature {exact:.6e} s, relative error {err:.3e}");
    measured::record("psc07_cli_single_bond.tf_rel_error", err);
    assert!(err.abs() < 5e-3, "relative error {err}");
    assert_eq!(summary["cracks"], serde_json::json!([1, 0]));

    // cracks.csv: the one tension crack, at the failure's PSC time.
    let cracks = std::fs::read_to_string(out.join("cracks.csv")).unwrap();
    let mut rows = csv::Reader::from_reader(cracks.as_bytes());
    let head = rows.headers().unwrap().clone();
    let col = |name: &str| head.iter().position(|h| h == name).unwrap();
    let recs: Vec<csv::StringRecord> = rows.records().map(|r| r.unwrap()).collect();
    assert_eq!(recs.len(), 1);
    assert_eq!(&recs[0][col("mode")], "tension");
    assert_eq!(recs[0][col("psc_time_s")].parse::<f64>().unwrap(), t);

    // energy.csv: PSC time never decreases, starts at 0, ends at t with one crack.
    let energy = std::fs::read_to_string(out.join("energy.csv")).unwrap();
    let mut rows = csv::Reader::from_reader(energy.as_bytes());
    let head = rows.headers().unwrap().clone();
    let (ct, cp) = (
        head.iter().position(|h| h == "cracks_tension").unwrap(),
        head.iter().position(|h| h == "psc_time_s").unwrap(),
    );
    let recs: Vec<csv::StringRecord> = rows.records().map(|r| r.unwrap()).collect();
    let times: Vec<f64> = recs.iter().map(|r| r[cp].parse().unwrap()).collect();
    assert_eq!(times[0], 0.0);
    assert!(times.windows(2).all(|w| w[1] >= w[0]), "PSC time decreased");
    assert!(
        times.iter().filter(|&&x| x > 0.0).count() > 10,
        "too few PSC rows"
    );
    assert_eq!(*times.last().unwrap(), t);
    assert_eq!(&recs.last().unwrap()[ct], "1");
    let _ = std::fs::remove_dir_all(&out);
}
