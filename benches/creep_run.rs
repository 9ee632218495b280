//! Wall time of a full Type-I creep run at the test resolution: genesis, UCS, load and
//! PSC creep to failure (issue 5's benchmark). One run (a run takes tens of seconds, too
//! long for criterion's repeated sampling); prints the time of each phase.
//!
//! `cargo bench --bench creep_run`

use backfill_creep::io::input::creep_scenario::{CreepScenario, Progress};
use backfill_creep::procedure::creep::CreepJob;
use backfill_creep::procedure::ucs::run_ucs;
use backfill_creep::specimen::genesis;
use backfill_creep::specimen::spec::{Resolution, SpecimenSpec, SpecimenType};
use std::time::Instant;

fn main() {
    // `cargo bench` passes --bench; `cargo test --benches` runs it too: skip there.
    if !std::env::args().any(|a| a == "--bench") {
        return;
    }
    let t0 = Instant::now();
    let spec = SpecimenSpec::preset(SpecimenType::I, Resolution::Test);
    let s = genesis::build(&spec).unwrap();
    let t1 = Instant::now();
    let mut sc = CreepScenario::default_scenario();
    sc.specimen.resolution = Resolution::Test;
    sc.output.progress = Progress::None;
    let u = run_ucs(&s, &sc.ucs).unwrap();
    let t2 = Instant::now();
    let out = std::env::temp_dir().join("backfill-creep-bench-creep-run");
    let r = CreepJob::new(&sc, "bench", &out)
        .on(s.clone(), u)
        .run()
        .unwrap();
    let t3 = Instant::now();
    println!(
        "creep_run/type_I/test: {} balls; genesis {:.2} s, UCS {:.2} s, load + creep {:.2} s \
         ({} DEM steps, {} corrosion steps, {}); total {:.2} s",
        r.summary.balls,
        (t1 - t0).as_secs_f64(),
        (t2 - t1).as_secs_f64(),
        (t3 - t2).as_secs_f64(),
        r.summary.dem_steps,
        r.summary.corrosion_steps,
        r.summary.status,
        (t3 - t0).as_secs_f64()
    );
}
