//! The creep experiment end to end (`src/procedure/creep.rs`, issue 5), at the `test`
//! resolution. Specimens and their UCS are built once for this binary and shared.
//!
//! **Snapshot tests pin regressions, not truth.** `type_i_run_is_pinned` and
//! `type_ii_run_is_pinned` record a full creep run (genesis, UCS, load, PSC to
//! failure): the failure time, the crack counts and the history subsampled to 40 rows,
//! every number rounded to 4 significant digits (enough to see a changed model, few
//! enough that the snapshot reads as results). A DEM run is chaotic: any change of
//! arithmetic, even one that is harmless, moves the crack sequence and so these
//! numbers. After an intended change run `cargo insta test --review` (or
//! `cargo insta review`), check that the new run still fails in the same way (the
//! physics tests below must pass), and accept it, saying why in the commit.
//!
//! Physics checks (not snapshots):
//! * the creep curve shows decelerating, steady and accelerating creep: of 20 equal time
//!   bins of the creep curve (rates computed here from the history), the mean rate of
//!   the first and of the last fifth both exceed twice the slowest bin, which is neither
//!   the first nor the last bin;
//! * bad input gives errors that name the field;
//! * a run stopped twice with a checkpoint and resumed each time ends bit for bit as
//!   the run that was not stopped (rows, cracks, snapshots index and summary; only
//!   wall times differ), and a checkpoint of another scenario, or of another build
//!   unless accepted, is not resumed; a graded run stopped once in each stage and
//!   resumed ends as the graded run not stopped.
//!
//! The single-seed records of the load ramp halved and of the stress order (0.75, 0.8,
//! 0.85 of the UCS) are `tests/creep06_single_seed_records.rs` (`#[ignore]`d, stored).

mod measured;

use backfill_creep::io::input::creep_scenario::{CreepScenario, Progress, StageSpec, WaveFloor};
use backfill_creep::procedure::creep::{CreepJob, RunControl, checkpoint};
use backfill_creep::procedure::ucs::run_ucs;
use backfill_creep::results::creep::CreepRun;
use backfill_creep::results::ucs::UcsResult;
use backfill_creep::results::ucs::UcsSettings;
use backfill_creep::specimen::genesis::{self, Specimen};
use backfill_creep::specimen::spec::{Resolution, SpecimenSpec, SpecimenType};
use serde_json::json;
use std::path::PathBuf;
use std::sync::OnceLock;

fn prepared(t: SpecimenType) -> &'static (Specimen, UcsResult) {
    static I: OnceLock<(Specimen, UcsResult)> = OnceLock::new();
    static II: OnceLock<(Specimen, UcsResult)> = OnceLock::new();
    let cell = match t {
        SpecimenType::I => &I,
        SpecimenType::II => &II,
    };
    cell.get_or_init(|| {
        let s = genesis::build(&SpecimenSpec::preset(t, Resolution::Test)).unwrap();
        let u = run_ucs(&s, &UcsSettings::default()).unwrap();
        (s, u)
    })
}

fn scenario(t: SpecimenType, fraction: f64) -> CreepScenario {
    let mut sc = CreepScenario::default_scenario();
    sc.specimen.specimen_type = t;
    sc.specimen.resolution = Resolution::Test;
    sc.creep.stages = vec![StageSpec {
        stress_pa: None,
        stress_fraction_of_ucs: Some(fraction),
        duration_s: None,
    }];
    sc.output.progress = Progress::None;
    sc.output.vtu_snapshots = 2;
    sc
}

fn out_dir(name: &str) -> PathBuf {
    let d = out_dir_path(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Where `out_dir(name)` puts a run (without clearing it).
fn out_dir_path(name: &str) -> PathBuf {
    std::env::temp_dir()
        .join(format!("backfill-creep-tests-{}", std::process::id()))
        .join(name)
}

/// A run; `post` keeps the post-failure stage (the pinned runs), otherwise it is off
/// to save test time (runs that only compare times to failure).
fn run(t: SpecimenType, fraction: f64, name: &str, post: bool) -> CreepRun {
    let (s, u) = prepared(t);
    let mut sc = scenario(t, fraction);
    if !post {
        sc.creep.post_failure_strain = 0.0;
    }
    CreepJob::new(&sc, name, &out_dir(name))
        .on(s.clone(), u.clone())
        .run()
        .unwrap()
}

fn run_i() -> &'static CreepRun {
    static R: OnceLock<CreepRun> = OnceLock::new();
    R.get_or_init(|| run(SpecimenType::I, 0.8, "type_i_0.8", true))
}

fn run_ii() -> &'static CreepRun {
    static R: OnceLock<CreepRun> = OnceLock::new();
    R.get_or_init(|| run(SpecimenType::II, 0.8, "type_ii_0.8", true))
}

/// `x` rounded to 4 significant digits.
fn sig(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let e = x.abs().log10().floor() as i32 - 3;
    let p = 10f64.powi(e);
    (x / p).round() * p
}

fn pinned(r: &CreepRun) -> serde_json::Value {
    let h = &r.history;
    let n = h.len();
    let rows: Vec<serde_json::Value> = (0..40)
        .map(|k| k * (n - 1) / 39)
        .map(|i| {
            let x = &h[i];
            json!([
                sig(x.psc_time_s),
                x.stage,
                sig(x.axial_stress_pa),
                sig(x.axial_strain),
                sig(x.lateral_strain),
                x.cracks_tension,
                x.cracks_shear
            ])
        })
        .collect();
    let s = &r.summary;
    json!({
        "status": s.status,
        "failure_time_s": s.failure_time_s.map(sig),
        "ucs_pa": sig(s.ucs_pa),
        "balls": s.balls,
        "bonds": s.bonds,
        "cracks": [s.cracks.0, s.cracks.1],
        "axial_strain_at_end": sig(s.axial_strain_at_end),
        "lateral_strain_at_end": sig(s.lateral_strain_at_end),
        "history_rows": n,
        "history_columns": ["psc_time_s", "stage", "axial_stress_Pa", "axial_strain", "lateral_strain", "cracks_tension", "cracks_shear"],
        "history": rows,
    })
}

#[test]
fn type_i_run_is_pinned() {
    measured::record(
        "creep01_runs.tf_i",
        run_i().summary.failure_time_s.unwrap_or(f64::NAN),
    );
    insta::assert_json_snapshot!("type_i_creep_run", pinned(run_i()));
}

#[test]
fn type_ii_run_is_pinned() {
    measured::record(
        "creep01_runs.tf_ii",
        run_ii().summary.failure_time_s.unwrap_or(f64::NAN),
    );
    insta::assert_json_snapshot!("type_ii_creep_run", pinned(run_ii()));
}

/// The fits of the two pinned runs, as README quotes them (a record of these two
/// single-seed runs, like the snapshots; the statistics over seeds are finding F5 of
/// VALIDATION.md): both laws fitted over the whole creep curve and over the accelerating
/// stage, their R² and AIC, the points of each window and the UCS. The oracle part: both
/// laws fit both windows (a fit that fails is reported by name in summary.json instead),
/// and the R² of each lies in [0, 1] and the AIC is finite.
#[test]
fn fits_of_the_pinned_runs_are_recorded() {
    for r in [run_i(), run_ii()] {
        let s = &r.summary;
        let t = s.specimen_type.to_lowercase();
        let f = s.fits.as_ref().expect("fitted");
        measured::record(&format!("creep01_runs.fit_{t}_points"), f.n_points as f64);
        measured::record(
            &format!("creep01_runs.fit_{t}_points_acc"),
            f.n_accelerating as f64,
        );
        measured::record(&format!("creep01_runs.ucs_{t}_mpa"), s.ucs_pa / 1e6);
        for law in &f.laws {
            let name = law.model.to_string().replace('-', "_");
            for (part, rep) in [("whole", &law.whole), ("acc", &law.accelerating)] {
                let rep = rep
                    .as_ref()
                    .unwrap_or_else(|| panic!("type {t}: {} not fitted over {part}", law.label));
                assert!(
                    (0.0..=1.0).contains(&rep.r2),
                    "{t} {name} {part}: R² {}",
                    rep.r2
                );
                assert!(rep.aic.is_finite(), "{t} {name} {part}: AIC {}", rep.aic);
                measured::record(&format!("creep01_runs.fit_{t}_{name}_{part}_r2"), rep.r2);
                measured::record(&format!("creep01_runs.fit_{t}_{name}_{part}_aic"), rep.aic);
            }
        }
    }
}

/// Mean axial strain rates of the creep curve in 20 equal bins of PSC time, computed
/// here from `r.history` (not from the library's stage detection): the creep rows are
/// those after loading (stage > 0) up to the last equilibrium (a failed run's last row
/// is the lost one), at strictly increasing times; the strain is interpolated linearly
/// at the bin edges.
fn binned_rates(r: &CreepRun) -> Vec<f64> {
    // The creep rows up to the last equilibrium (a failed run's last creep row is the
    // lost one; the post-failure rows after it are not creep).
    let creep: Vec<_> = r
        .history
        .iter()
        .filter(|h| h.phase == backfill_creep::results::creep::Phase::Creep)
        .collect();
    let n = creep.len() - usize::from(r.summary.failure_time_s.is_some());
    let mut pts: Vec<(f64, f64)> = Vec::new();
    for h in &creep[..n] {
        if pts.last().is_none_or(|p| h.psc_time_s > p.0) {
            pts.push((h.psc_time_s, h.axial_strain));
        }
    }
    assert!(pts.len() >= 21, "only {} creep rows", pts.len());
    let (t0, t1) = (pts[0].0, pts[pts.len() - 1].0);
    let strain_at = |t: f64| {
        let k = pts.partition_point(|p| p.0 <= t).clamp(1, pts.len() - 1);
        let (a, b) = (pts[k - 1], pts[k]);
        a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0)
    };
    let edge = |k: usize| t0 + (t1 - t0) * k as f64 / 20.0;
    (0..20)
        .map(|k| (strain_at(edge(k + 1)) - strain_at(edge(k))) / (edge(k + 1) - edge(k)))
        .collect()
}

#[test]
fn creep_curve_decelerates_steadies_and_accelerates() {
    for r in [run_i(), run_ii()] {
        let s = &r.summary;
        assert!(s.failure_time_s.is_some(), "no failure: {}", s.status);
        let rates = binned_rates(r);
        let (k_min, min) =
            rates
                .iter()
                .copied()
                .enumerate()
                .fold(
                    (0, f64::INFINITY),
                    |a, (k, v)| if v < a.1 { (k, v) } else { a },
                );
        let early = rates[..4].iter().sum::<f64>() / 4.0;
        let late = rates[16..].iter().sum::<f64>() / 4.0;
        let shown: Vec<String> = rates.iter().map(|v| format!("{v:.2e}")).collect();
        eprintln!(
            "type {}: failure at {:?} s; bin rates {shown:?}; early {early:.3e}, slowest {min:.3e} (bin {k_min}), late {late:.3e}",
            s.specimen_type, s.failure_time_s
        );
        let t = s.specimen_type.to_lowercase();
        measured::record(&format!("creep01_runs.early_over_min_{t}"), early / min);
        measured::record(&format!("creep01_runs.late_over_min_{t}"), late / min);
        measured::record(&format!("creep01_runs.slowest_bin_{t}"), k_min as f64);
        // Decelerating, steady, accelerating: the first and last fifths both faster than
        // twice the slowest bin, and the slowest bin inside the curve (neither the first
        // nor the last bin: a rate that only falls or only rises has its minimum at an
        // end). Primary creep may be short: the slowest bin may lie in the first fifth.
        assert!(min > 0.0, "type {t}: a bin with no creep ({min:e})");
        assert!(early > 2.0 * min, "type {t}: no decelerating stage");
        assert!(late > 2.0 * min, "type {t}: no accelerating stage");
        assert!(
            (1..19).contains(&k_min),
            "type {t}: the slowest bin {k_min} is at an end of the curve"
        );
    }
}

/// A value of the committed record of heavy `#[ignore]`d runs (`validation/ignored.json`).
/// The `after_crack` floor, checked from a run's own records: every creep equilibrium
/// (a history row) comes at least `min_cycles` after the one before, and one that
/// follows a new crack comes at least the settle time (a wave crossing) after the
/// latest crack (the cracks' own steps). Returns how many equilibria followed a crack.
fn check_after_crack_floor(r: &CreepRun) -> usize {
    let e = &r.summary.equilibrium;
    assert_eq!(e.wave_floor, WaveFloor::AfterCrack);
    assert!(e.settle_after_crack_cycles as f64 >= e.wave_crossing_cycles);
    let creep: Vec<_> = r
        .history
        .iter()
        .filter(|h| h.phase == backfill_creep::results::creep::Phase::Creep)
        .collect();
    let mut after_crack = 0;
    // The last creep row is the lost equilibrium, not a reached one.
    for w in creep[..creep.len() - 1].windows(2) {
        let (a, b) = (w[0], w[1]);
        assert!(b.step - a.step >= e.min_cycles, "{} -> {}", a.step, b.step);
        if b.cracks_tension + b.cracks_shear > a.cracks_tension + a.cracks_shear {
            let last = r
                .world
                .cracks
                .iter()
                .filter(|c| c.step <= b.step)
                .map(|c| c.step)
                .max()
                .unwrap();
            assert!(
                b.step - last >= e.settle_after_crack_cycles,
                "equilibrium at step {} only {} cycles after a crack",
                b.step,
                b.step - last
            );
            after_crack += 1;
        }
    }
    assert!(after_crack > 0);
    after_crack
}

/// DEM cycles of a run's creep phase (first to last creep row).
fn creep_cycles(r: &CreepRun) -> u64 {
    let mut c = r
        .history
        .iter()
        .filter(|h| h.phase == backfill_creep::results::creep::Phase::Creep);
    let first = c.next().unwrap().step;
    c.next_back().map_or(0, |h| h.step - first)
}

/// The creep01 scenario with the faster equilibrium option (`eq_wave_floor =
/// "after_crack"`, criterion "both") and no post-failure stage.
fn fast_scenario() -> CreepScenario {
    let mut sc = scenario(SpecimenType::I, 0.8);
    sc.creep.post_failure_strain = 0.0;
    sc.creep.eq_wave_floor = WaveFloor::AfterCrack;
    sc.creep.psc.criterion = backfill_creep::dem::equilibrium::Criterion::Both;
    sc
}

/// The Type-I run of [`fast_scenario`] (shared).
fn run_fast() -> &'static CreepRun {
    static R: OnceLock<CreepRun> = OnceLock::new();
    R.get_or_init(|| run_type_i(&fast_scenario(), "after_crack"))
}

/// A run of `sc` on the shared Type-I specimen, into `out_dir(name)`.
fn run_type_i(sc: &CreepScenario, name: &str) -> CreepRun {
    let (s, u) = prepared(SpecimenType::I);
    CreepJob::new(sc, name, &out_dir(name))
        .on(s.clone(), u.clone())
        .run()
        .unwrap()
}

/// The faster equilibrium option (`creep.eq_wave_floor = "after_crack"` with
/// `psc.criterion = "both"`) on the Type-I seed-1 specimen: the floor rule holds on
/// the run's own records (see [`check_after_crack_floor`]), the creep phase takes fewer
/// cycles than the default's, and ln t_f moves from the default's by at most C14's 0.1
/// plus three per-seed paired sd that the `after_crack` ensemble measured between the
/// two floors (`validation/ignored.json`).
#[test]
fn after_crack_floor_waits_a_crossing_after_every_break() {
    let fast = run_fast();
    let n = check_after_crack_floor(fast);
    let def = run_i();
    let d = fast.summary.failure_time_s.expect("failed").ln()
        - def.summary.failure_time_s.expect("failed").ln();
    let sd = measured::stored("creep04_after_crack.I.eq_wave_every.ln_failure_time.paired_sd");
    let (cf, cd) = (creep_cycles(fast), creep_cycles(def));
    eprintln!(
        "after_crack: Δ ln t_f = {d:+.4} (bound 0.1 + 3 × {sd:.4}); creep cycles {cf} \
         against {cd}; {n} of {} equilibria followed a crack",
        fast.summary.equilibrium.count
    );
    measured::record("creep01_runs.after_crack_dln_tf", d);
    measured::record("creep01_runs.after_crack_creep_cycles", cf as f64);
    measured::record("creep01_runs.default_creep_cycles", cd as f64);
    measured::record("creep01_runs.after_crack_eq_after_crack", n as f64);
    measured::record(
        "creep01_runs.after_crack_eq_count",
        fast.summary.equilibrium.count as f64,
    );
    measured::record(
        "creep01_runs.after_crack_eq_cycles_median",
        fast.summary.equilibrium.cycles_median as f64,
    );
    assert!(cf < cd, "{cf} creep cycles against the default's {cd}");
    assert!(
        d.abs() <= 0.1 + 3.0 * sd,
        "Δ ln t_f {d} beyond 0.1 + 3 × {sd}"
    );
}

/// The graded scenario: 0.6 of the UCS for a tenth of the constant-load failure time,
/// then 0.85 until failure (no post-failure stage). It runs the faster equilibrium
/// option (`after_crack`, criterion "both"): what its tests check is the stages'
/// sequence, servo targets, joint fit and resumption, not the equilibrium setting, and
/// the option takes a third of the default's cycles.
fn graded_scenario() -> CreepScenario {
    let d = 0.1 * run_i().summary.failure_time_s.unwrap();
    let mut sc = scenario(SpecimenType::I, 0.8);
    sc.creep.post_failure_strain = 0.0;
    sc.creep.eq_wave_floor = WaveFloor::AfterCrack;
    sc.creep.psc.criterion = backfill_creep::dem::equilibrium::Criterion::Both;
    sc.creep.stages = vec![
        StageSpec {
            stress_pa: None,
            stress_fraction_of_ucs: Some(0.6),
            duration_s: Some(d),
        },
        StageSpec {
            stress_pa: None,
            stress_fraction_of_ucs: Some(0.85),
            duration_s: None,
        },
    ];
    sc
}

/// The graded run (shared by the tests that use it).
fn graded_run() -> &'static CreepRun {
    static R: OnceLock<CreepRun> = OnceLock::new();
    R.get_or_init(|| run_type_i(&graded_scenario(), "graded"))
}

#[test]
fn graded_creep_runs_its_stages_in_order() {
    // Two stages: 0.6 of the UCS for a tenth of the constant-load failure time, then
    // 0.85 until failure. The first stage ends exactly at its duration (corrosion steps
    // are clipped there); the servo holds each stage's stress.
    let u = &prepared(SpecimenType::I).1;
    let d = 0.1 * run_i().summary.failure_time_s.unwrap();
    let r = graded_run();
    let st = &r.summary.stages;
    eprintln!("graded: {st:?}");
    assert_eq!(st.len(), 2, "{}", r.summary.status);
    assert_eq!(st[0].end_s, d, "stage 1 must end at its duration");
    assert_eq!(st[1].start_s, d);
    measured::record("creep01_runs.graded_stage1_end", st[0].end_s);
    measured::record(
        "creep01_runs.graded_failure",
        r.summary.failure_time_s.unwrap(),
    );
    assert!(r.summary.failure_time_s.unwrap() > d);
    // The joint fit over both stress levels identifies sigma_f (the graded preset's
    // point): eq (7) fitted with sigma_f free, in [0, last stage's stress) (the last
    // stage accelerates to failure, so its viscoplastic element acts; the first may
    // creep by its Kelvin elements alone, so sigma_f may lie above it), and creep.svg
    // marks the stage boundary.
    let fits = r.summary.fits.as_ref().expect("fits on");
    assert!(
        fits.sigma_f_rule.starts_with("fitted"),
        "{}",
        fits.sigma_f_rule
    );
    let eq7 = fits.law(backfill_creep::creep_law::Model::Eq7).unwrap();
    let whole = eq7.whole.as_ref().unwrap_or_else(|| {
        panic!("eq (7) not fitted: {:?}", eq7.whole_failure);
    });
    assert!(
        !whole.fixed.iter().any(|f| f == "sigma_f"),
        "{:?}",
        whole.fixed
    );
    let sf = *whole.params.get("sigma_f").unwrap();
    eprintln!(
        "graded: eq (7) sigma_f = {sf:e} Pa (stages at {:e} and {:e} Pa)",
        st[0].stress_pa, st[1].stress_pa
    );
    let last = st.last().unwrap().stress_pa;
    assert!(
        sf >= 0.0 && sf < last,
        "sigma_f {sf:e} outside [0, {last:e})"
    );
    measured::record(
        "creep01_runs.graded_sigma_f_over_ucs",
        sf / u.peak_stress_pa,
    );
    let svg = std::fs::read_to_string(out_dir_path("graded").join("creep.svg")).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    assert!(
        doc.descendants()
            .any(|n| n.text().is_some_and(|t| t.contains("stage 2"))),
        "creep.svg has no stage-2 marker"
    );
    for (k, target) in [(1usize, 0.6), (2, 0.85)] {
        let rows: Vec<_> = r.history.iter().filter(|h| h.stage == k).collect();
        assert!(!rows.is_empty());
        // At equilibria the platen stress is the stage's within the load tolerance
        // (1 %) plus the servo's lag; the lost last equilibrium is excluded.
        let m = &rows[rows.len() / 2];
        let rel =
            (m.axial_stress_pa - target * u.peak_stress_pa).abs() / (target * u.peak_stress_pa);
        assert!(
            rel < 0.02,
            "stage {k}: stress {} vs {}",
            m.axial_stress_pa,
            target * u.peak_stress_pa
        );
        assert!(rows.iter().all(|h| if k == 1 {
            h.psc_time_s <= d
        } else {
            h.psc_time_s >= d
        }));
    }
}

/// A CSV file's header and records, parsed by the csv crate.
fn read_csv(path: &std::path::Path) -> (Vec<String>, Vec<csv::StringRecord>) {
    let mut rd = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let head = rd.headers().unwrap().iter().map(String::from).collect();
    let rows = rd.records().map(|r| r.unwrap()).collect();
    (head, rows)
}

/// The column of `name` in `head`.
fn col(head: &[String], name: &str) -> usize {
    head.iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("no column {name} in {head:?}"))
}

/// The summary without its wall times and sittings (the only fields a stop may change).
fn summary_but_wall_times(r: &CreepRun) -> serde_json::Value {
    let mut v = serde_json::to_value(&r.summary).unwrap();
    let m = v.as_object_mut().unwrap();
    for k in ["wall_time_s", "phase_wall_times_s", "sittings"] {
        assert!(m.remove(k).is_some(), "summary field {k}");
    }
    v
}

#[test]
fn a_run_stopped_and_resumed_twice_ends_as_the_run_not_stopped() {
    // Oracle: the uninterrupted run. Bitwise continuity is the claim: the world is
    // written exactly (dem07's checkpoint oracle) and so must be every loop state. The
    // run is the faster equilibrium option's (a third of the default's cycles), whose
    // loop state is the default's plus the settle-after-crack count, so it covers the
    // default's too.
    let whole = run_fast();
    let n = whole.summary.corrosion_steps;
    assert!(n >= 30, "a run long enough to stop twice: {n} steps");
    let (s, u) = prepared(SpecimenType::I);
    let sc = fast_scenario();
    let dir = out_dir("type_i_0.8_resumed");
    let ckpt = dir.join("checkpoint.json");
    let stop_at = |k: u64| RunControl {
        checkpoint_every: None,
        deadline: None,
        stop_after_corrosion_steps: Some(k),
        accept_other_build: false,
        status: None,
    };
    let mut stopped_at = Vec::new();
    for k in [n / 3, 2 * n / 3] {
        let e = CreepJob::new(&sc, "resumed", &dir)
            .on(s.clone(), u.clone())
            .control(stop_at(k))
            .run()
            .expect_err("stops before failure");
        let backfill_creep::Error::Interrupted { psc_time_s, .. } = e else {
            panic!("not an interruption: {e}");
        };
        assert!(ckpt.is_file(), "checkpoint written");
        assert!(
            !dir.join("summary.json").exists(),
            "no summary of an unfinished run"
        );
        stopped_at.push(psc_time_s);
    }
    assert!(
        0.0 < stopped_at[0] && stopped_at[0] < stopped_at[1],
        "{stopped_at:?}"
    );

    // A checkpoint of another scenario (another stress) is not resumed: that run
    // starts afresh and stops at its first creep equilibrium, PSC time 0.
    let other = out_dir("type_i_0.85_from_foreign_checkpoint");
    std::fs::create_dir_all(&other).unwrap();
    std::fs::copy(&ckpt, other.join("checkpoint.json")).unwrap();
    let e = CreepJob::new(&scenario(SpecimenType::I, 0.85), "other", &other)
        .on(s.clone(), u.clone())
        .control(stop_at(0))
        .run()
        .expect_err("stops at once");
    assert!(
        matches!(e, backfill_creep::Error::Interrupted { psc_time_s, .. } if psc_time_s == 0.0),
        "{e}"
    );

    // A checkpoint of another build (its source hash altered here) is ignored by
    // default, and resumed when accepted (the run then goes on from where it stood).
    let foreign = out_dir("type_i_0.8_other_build");
    std::fs::create_dir_all(&foreign).unwrap();
    let own = format!("\"source_hash\":\"{}\"", checkpoint::source_hash());
    let text = std::fs::read_to_string(&ckpt).unwrap();
    assert!(text.contains(&own));
    let text = text.replace(&own, "\"source_hash\":\"0000000000000000\"");
    for accept in [false, true] {
        std::fs::write(foreign.join("checkpoint.json"), &text).unwrap();
        let control = RunControl {
            accept_other_build: accept,
            ..stop_at(0)
        };
        let e = CreepJob::new(&sc, "resumed", &foreign)
            .on(s.clone(), u.clone())
            .control(control.clone())
            .run()
            .expect_err("stops at once");
        let backfill_creep::Error::Interrupted { psc_time_s, .. } = e else {
            panic!("not an interruption: {e}");
        };
        if accept {
            assert!(psc_time_s > stopped_at[1], "resumed: {psc_time_s}");
        } else {
            assert_eq!(psc_time_s, 0.0, "started afresh");
        }
    }

    let r = CreepJob::new(&sc, "resumed", &dir)
        .on(s.clone(), u.clone())
        .control(stop_at(u64::MAX))
        .run()
        .unwrap();
    assert_eq!(r.summary.sittings, 3);
    assert!(!ckpt.exists(), "a finished run removes its checkpoint");
    let common = r.history.len().min(whole.history.len());
    if let Some(k) = (0..common).find(|&k| js(&r.history[k]) != js(&whole.history[k])) {
        panic!(
            "history row {k} differs (stopped at PSC times {stopped_at:?}):\n resumed {}\n whole   {}",
            js(&r.history[k]),
            js(&whole.history[k])
        );
    }
    assert_eq!(r.history.len(), whole.history.len(), "history rows");
    assert_eq!(js(&r.rocks), js(&whole.rocks), "rock displacements");
    assert_eq!(r.crack_classes, whole.crack_classes, "crack classes");
    assert_eq!(summary_but_wall_times(&r), summary_but_wall_times(whole));
    let file = |d: &std::path::Path, f: &str| std::fs::read_to_string(d.join(f)).unwrap();
    let whole_dir = out_dir_path("after_crack");
    for f in [
        "history.csv",
        "rocks.csv",
        "cracks.csv",
        "crack_classes.csv",
    ] {
        assert_eq!(file(&dir, f), file(&whole_dir, f), "{f}");
    }
    // Entries are relative to the .pvd's folder, so the two folders' indexes are equal.
    assert_eq!(
        file(&dir, "creep.pvd"),
        file(&whole_dir, "creep.pvd"),
        "snapshot index"
    );
    eprintln!(
        "resumed at PSC times {stopped_at:?} of {:.4e} s: identical",
        whole.summary.failure_time_s.unwrap()
    );
}

#[test]
fn a_graded_run_stopped_in_each_stage_and_resumed_ends_as_the_run_not_stopped() {
    // Oracle: the graded run not stopped. One stop in stage 1, one in stage 2, so that
    // a resume restores the stage index, its start and accumulated end, and the
    // finished stages' steps and equilibria.
    let whole = graded_run();
    let rows_in = |k: usize| {
        whole
            .history
            .iter()
            .filter(|h| h.stage == k && h.phase == backfill_creep::results::creep::Phase::Creep)
            .count() as u64
    };
    let (n1, n2) = (rows_in(1), rows_in(2));
    assert!(n1 >= 4 && n2 >= 4, "steps per stage: {n1}, {n2}");
    let (s, u) = prepared(SpecimenType::I);
    let sc = graded_scenario();
    let dir = out_dir("graded_resumed");
    let mut stages_stopped = Vec::new();
    for k in [n1 / 2, n1 + n2 / 2] {
        let control = RunControl {
            checkpoint_every: None,
            deadline: None,
            stop_after_corrosion_steps: Some(k),
            accept_other_build: false,
            status: None,
        };
        let e = CreepJob::new(&sc, "graded", &dir)
            .on(s.clone(), u.clone())
            .control(control.clone())
            .run()
            .expect_err("stops before failure");
        let backfill_creep::Error::Interrupted { psc_time_s, .. } = e else {
            panic!("not an interruption: {e}");
        };
        stages_stopped.push(1 + usize::from(psc_time_s >= whole.summary.stages[0].end_s));
    }
    assert_eq!(stages_stopped, [1, 2], "one stop in each stage");
    let r = CreepJob::new(&sc, "graded", &dir)
        .on(s.clone(), u.clone())
        .run()
        .unwrap();
    assert_eq!(r.summary.sittings, 3);
    assert!(
        js(&r.history) == js(&whole.history),
        "history rows differ (stops in stages {stages_stopped:?})"
    );
    assert_eq!(summary_but_wall_times(&r), summary_but_wall_times(whole));
}

/// JSON text of a value (exact floats), for bitwise comparisons.
fn js<T: serde::Serialize>(x: &T) -> String {
    serde_json::to_string(x).unwrap()
}

#[test]
fn outputs_are_written() {
    let r = run_i();
    let d = std::env::temp_dir()
        .join(format!("backfill-creep-tests-{}", std::process::id()))
        .join("type_i_0.8");
    // history.csv: the columns, one row per equilibrium, the run's values exactly.
    let (head, rows) = read_csv(&d.join("history.csv"));
    assert_eq!(rows.len(), r.history.len());
    let c: Vec<usize> = [
        "psc_time_s",
        "step",
        "stage",
        "axial_stress_Pa",
        "axial_strain",
        "lateral_strain",
        "volumetric_strain",
        "cracks_tension",
        "cracks_shear",
    ]
    .iter()
    .map(|n| col(&head, n))
    .collect();
    for (row, h) in rows.iter().zip(&r.history) {
        let f = |k: usize| row[c[k]].parse::<f64>().unwrap();
        assert_eq!(f(0), h.psc_time_s);
        assert_eq!(row[c[1]].parse::<u64>().unwrap(), h.step);
        assert_eq!(row[c[2]].parse::<usize>().unwrap(), h.stage);
        assert_eq!(f(3), h.axial_stress_pa);
        assert_eq!(f(4), h.axial_strain);
        assert_eq!(f(5), h.lateral_strain);
        assert_eq!(f(6), h.volumetric_strain);
        assert_eq!(row[c[7]].parse::<usize>().unwrap(), h.cracks_tension);
        assert_eq!(row[c[8]].parse::<usize>().unwrap(), h.cracks_shear);
    }
    // rocks.csv: one row per monitored rock and history row, rock ids ascending.
    let (head, rows) = read_csv(&d.join("rocks.csv"));
    let (t, rock, lat) = (
        col(&head, "psc_time_s"),
        col(&head, "rock"),
        col(&head, "lateral_m"),
    );
    let want: usize = r.rocks.iter().map(Vec::len).sum();
    assert!(want > 0);
    assert_eq!(rows.len(), want);
    let mut k = 0;
    for (h, rocks) in r.history.iter().zip(&r.rocks) {
        for dsp in rocks {
            assert_eq!(rows[k][t].parse::<f64>().unwrap(), h.psc_time_s);
            assert_eq!(rows[k][rock].parse::<u32>().unwrap(), dsp.rock);
            assert_eq!(rows[k][lat].parse::<f64>().unwrap(), dsp.lateral);
            k += 1;
        }
    }
    // cracks.csv: one row per crack of the run, each with a mode.
    let (head, rows) = read_csv(&d.join("cracks.csv"));
    let mode = col(&head, "mode");
    col(&head, "psc_time_s");
    assert_eq!(rows.len(), r.world.cracks.len());
    assert!(rows.iter().all(|row| !row[mode].is_empty()));
    // creep.pvd: a Collection listing the load and final snapshots; every listed .vtu
    // is an UnstructuredGrid of the specimen's balls.
    let pvd = std::fs::read_to_string(d.join("creep.pvd")).unwrap();
    let doc = roxmltree::Document::parse(&pvd).unwrap();
    assert_eq!(doc.root_element().attribute("type"), Some("Collection"));
    let files: Vec<&str> = doc
        .descendants()
        .filter(|n| n.has_tag_name("DataSet"))
        .map(|n| n.attribute("file").unwrap())
        .collect();
    assert!(files.iter().any(|f| f.ends_with("load.vtu")), "{files:?}");
    assert!(files.iter().any(|f| f.ends_with("final.vtu")), "{files:?}");
    for f in &files {
        let text = std::fs::read_to_string(d.join(f)).unwrap();
        let vtu = roxmltree::Document::parse(&text).unwrap();
        assert_eq!(
            vtu.root_element().attribute("type"),
            Some("UnstructuredGrid")
        );
        let piece = vtu.descendants().find(|n| n.has_tag_name("Piece")).unwrap();
        let n: usize = piece.attribute("NumberOfPoints").unwrap().parse().unwrap();
        assert_eq!(n, r.world.balls.len(), "{f}");
    }
    // The four plots: SVG documents with their title and at least one drawn line.
    for (f, title) in [
        ("creep.svg", "Creep curve"),
        ("run.svg", "The whole Type-I run"),
        ("rocks.svg", "Monitored waste rocks"),
        ("cracks.svg", "Cracks"),
    ] {
        let text = std::fs::read_to_string(d.join(f)).unwrap();
        let svg = roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(svg.root_element().has_tag_name("svg"), "{f}");
        assert!(
            svg.descendants().any(|n| n.has_tag_name("polyline")),
            "{f}: no line"
        );
        assert!(
            svg.descendants()
                .filter(|n| n.has_tag_name("text"))
                .any(|n| n.text().is_some_and(|t| t.contains(title))),
            "{f}: no title {title:?}"
        );
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["failure_time_s"].as_f64(), r.summary.failure_time_s);
    assert_eq!(summary["seed"], 1);
    assert!(summary["fits"]["laws"].as_array().unwrap().len() == 2);
}

#[test]
fn bad_input_names_the_field() {
    let (s, u) = prepared(SpecimenType::I);
    // A creep stress above the UCS.
    let mut sc = scenario(SpecimenType::I, 0.8);
    sc.creep.stages[0] = StageSpec {
        stress_pa: Some(2.0 * u.peak_stress_pa),
        stress_fraction_of_ucs: None,
        duration_s: None,
    };
    let e = CreepJob::new(&sc, "bad.toml", &out_dir("bad"))
        .on(s.clone(), u.clone())
        .run()
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("creep.stages[0].stress_pa") && e.contains("UCS"),
        "{e}"
    );
    // Negative duration and unknown type, through the TOML.
    let text = backfill_creep::io::input::creep_scenario::DEFAULT_SCENARIO.replace(
        "stages = [{ stress_fraction_of_ucs = 0.8 }]",
        "stages = [{ stress_fraction_of_ucs = 0.6, duration_s = -5.0 }, { stress_fraction_of_ucs = 0.8 }]",
    );
    let e = backfill_creep::io::input::creep_scenario::parse(&text, "bad.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("creep.stages[0].duration_s") && e.contains("> 0"),
        "{e}"
    );
    let text = backfill_creep::io::input::creep_scenario::DEFAULT_SCENARIO
        .replace("type = \"I\"", "type = \"III\"");
    let e = backfill_creep::io::input::creep_scenario::parse(&text, "bad.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("specimen.type"), "{e}");
    let text = backfill_creep::io::input::creep_scenario::DEFAULT_SCENARIO.replace(
        "stress_fraction_of_ucs = 0.8 }]",
        "stress_fraction_of_ucs = 1.2 }]",
    );
    let e = backfill_creep::io::input::creep_scenario::parse(&text, "bad.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("stress_fraction_of_ucs") && e.contains("below the UCS"),
        "{e}"
    );
    // The command line refuses an unknown type.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_backfill-creep"))
        .args(["creep", "--type", "III"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--type") && err.contains("III"), "{err}");
}

/// Point 4 of issue 12: after the creep failure, corrosion is frozen and the top platen
/// moves at the UCS strain rate until 0.2 % more axial strain. Oracle: displacement
/// control, so the extra strain is `ε̇ Δt_DEM` (the platen's travel over the height) to
/// round-off (1e-9 relative: a sum of a few 10⁴ position increments), the target is
/// reached within one recording interval, the PSC time stays at the failure time, and
/// the rows are marked post-failure after every creep row.
#[test]
fn post_failure_stage_reaches_its_strain_target() {
    use backfill_creep::results::creep::Phase;
    for r in [run_i(), run_ii()] {
        let s = &r.summary;
        let p = s
            .post_failure
            .as_ref()
            .expect("a failed run has a post-failure stage");
        let rate = UcsSettings::default().strain_rate_per_s;
        eprintln!(
            "type {}: post-failure {} after {} cycles: extra strain {:.4e} (rate x time {:.4e}), {} cracks; kinematics at end {:?}",
            s.specimen_type,
            p.end,
            p.cycles,
            p.extra_axial_strain,
            rate * p.dem_time_s,
            p.cracks,
            s.kinematics_at_end
        );
        let key = |n: &str| format!("creep01_runs.{}_{n}", s.specimen_type.to_lowercase());
        let k = &s.kinematics_at_end;
        let e = &s.equilibrium;
        for (n, v) in [
            ("failure_time_s", s.failure_time_s.unwrap()),
            ("pf_cycles", p.cycles as f64),
            ("pf_cracks", p.cracks as f64),
            ("slip_mm", k.slip_m * 1e3),
            ("opening_mm", k.opening_m * 1e3),
            ("dilatancy_deg", k.dilatancy_angle_deg),
            ("lower_rocks_radial_mm", k.lower_rocks_radial_m * 1e3),
            ("surface_radial_mm", k.surface_radial_m * 1e3),
            ("monitored_lateral_mm", s.monitored_mean_lateral_m * 1e3),
            ("eq_count", e.count as f64),
            ("eq_cycles_min", e.cycles_min as f64),
            ("eq_cycles_median", e.cycles_median as f64),
            ("eq_cycles_max", e.cycles_max as f64),
            ("eq_wave_cycles", e.wave_crossing_cycles),
            ("eq_max_ratio_median", e.maximum_ratio_median),
            ("eq_max_ratio_max", e.maximum_ratio_max),
            ("load_bonds_broken", s.bonds_broken_in_loading as f64),
            (
                "cracks_creep_joint_band",
                s.crack_classes.creep.joint_band as f64,
            ),
            (
                "cracks_creep_interface",
                s.crack_classes.creep.interface as f64,
            ),
            ("cracks_creep_matrix", s.crack_classes.creep.matrix as f64),
            (
                "cracks_pf_joint_band",
                s.crack_classes.post_failure.joint_band as f64,
            ),
            (
                "cracks_pf_interface",
                s.crack_classes.post_failure.interface as f64,
            ),
            (
                "cracks_pf_matrix",
                s.crack_classes.post_failure.matrix as f64,
            ),
        ] {
            measured::record(&key(n), v);
        }
        eprintln!(
            "{} mode {}: crack classes {:?}",
            s.specimen_type, k.mode, s.crack_classes
        );
        assert_eq!(p.end, "strain target reached");
        let expect = rate * p.dem_time_s;
        // Round-off: the platen position (~0.15 m) takes ~5·10⁴ increments, each rounded
        // to ~2e-16 × 0.15 m, against an extra shortening of ~3e-4 m: ~6e-9 relative.
        assert!(
            (p.extra_axial_strain - expect).abs() <= 1e-8 * expect,
            "{} vs {expect}",
            p.extra_axial_strain
        );
        assert!(p.extra_axial_strain >= 0.002);
        let h = r.specimen.height_ref_m;
        // Within one recording interval (1000 cycles; the automatic step varies by
        // far less than the 1.5 allowed here between neighbour builds).
        let per_row = p.platen_speed_m_s * 1000.0 * r.world.dt * 1.5 / h;
        assert!(p.extra_axial_strain < 0.002 + per_row);
        let rows = &r.history[p.start_row..];
        assert!(!rows.is_empty());
        assert!(rows.iter().all(|h| h.phase == Phase::PostFailure
            && h.psc_time_s == s.failure_time_s.unwrap()));
        assert!(
            r.history[..p.start_row]
                .iter()
                .all(|h| h.phase != Phase::PostFailure)
        );
        // Every crack is classified once, by place and angle.
        assert_eq!(r.crack_classes.len(), r.world.cracks.len());
        let c = &s.crack_classes;
        let n: usize = [&c.load, &c.creep, &c.post_failure]
            .iter()
            .map(|t| t.joint_band + t.interface + t.matrix + t.rock)
            .sum();
        assert_eq!(n, r.world.cracks.len());
        assert!(
            r.crack_classes
                .iter()
                .all(|c| (0.0..=90.0).contains(&c.angle_to_joint_deg))
        );
        // Load-phase cracks: those of loading plus any the specimen came with.
        assert_eq!(
            c.load.joint_band + c.load.matrix + c.load.interface + c.load.rock,
            s.bonds_broken_in_loading + r.specimen.world.cracks.len()
        );
        // The equilibria: every one took at least the wave-crossing minimum.
        let e = &s.equilibrium;
        eprintln!(
            "equilibria: {e:?}; load strain rate {:.3e} /s, {} bonds broken in loading",
            s.load_strain_rate_per_s, s.bonds_broken_in_loading
        );
        assert!(e.count > 0 && e.cycles_min >= e.min_cycles && e.cycles_max <= e.max_cycles);
        // The floor. "every" (the default): every equilibrium ran at least a wave
        // crossing. "after_crack": checked from the run itself, every creep equilibrium
        // (a history row) that follows a new crack comes at least a crossing after the
        // latest crack (the cracks' own steps).
        match e.wave_floor {
            WaveFloor::Every => {
                assert!(e.min_cycles as f64 >= e.wave_crossing_cycles);
                assert_eq!(e.settle_after_crack_cycles, 0);
            }
            WaveFloor::AfterCrack => {
                check_after_crack_floor(r);
            }
        }
        assert!(s.load_strain_rate_per_s <= rate * (1.0 + 1e-12));
    }
}
