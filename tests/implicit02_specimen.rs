//! The implicit solve on a test-resolution Type-I specimen (issue 28, point 2): after
//! the specimen is loaded (servo platen at 5 MPa, cycled to the explicit default's
//! average ratio 1e-4), the implicit state is compared with the explicit state cycled on
//! to a tight ratio, and the explicit default's own error is measured the same way.
//!
//! Quantities: ball positions (against the loading displacement scale), the platen
//! position, and the bonds' Formula (1) tensile stress σ̄ relative to their strength
//! σ̄_c (what sets a bond's corrosion rate, `exp(β₂ σ̄/σ̄_c)` with β₂ = 54.8: an error
//! of 1e-3 in σ̄/σ̄_c changes a bond's rate by 5.6 %).
//!
//! Tolerance: the explicit reference is cycled to an average ratio of 1e-9 and a maximum
//! ratio of 1e-7; its own distance to the exact state scales with its ratio, so the
//! implicit state must agree with it to 1e-5 in σ̄/σ̄_c and 1e-4 of the loading
//! displacement (a hundred times below the default's error measured here, and at the
//! reference's own residual level). No bond breaks on either path at this stress; if one
//! did, the paths would be incomparable and the test says so.

mod measured;

use backfill_creep::World;
use backfill_creep::dem::equilibrium::{Criterion, EquilibriumTest};
use backfill_creep::dem::implicit::ImplicitSettings;
use backfill_creep::dem::world::servo::Servo;
use backfill_creep::laws::parallel_bond;
use backfill_creep::specimen::genesis::{self, TOP};
use backfill_creep::specimen::spec::{Resolution, SpecimenSpec, SpecimenType};
use glam::DVec3;

fn test(avg: f64, max: f64, cap: u64) -> EquilibriumTest {
    EquilibriumTest::cycled(Criterion::Both, avg, max, cap)
}

fn stresses(w: &World) -> Vec<f64> {
    w.bonds
        .rec
        .iter()
        .map(|r| {
            if r.intact {
                parallel_bond::stresses(&r.force, r.radius).0 / r.sigma_c
            } else {
                f64::NAN
            }
        })
        .collect()
}

/// Largest difference of σ̄/σ̄_c over bonds intact in both, and of ball positions.
fn distance(a: &World, b: &World) -> (f64, f64) {
    let (sa, sb) = (stresses(a), stresses(b));
    let ds = sa
        .iter()
        .zip(&sb)
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    let dx = a
        .balls
        .pos
        .iter()
        .zip(&b.balls.pos)
        .map(|(x, y)| (*x - *y).length())
        .fold(0.0, f64::max);
    (ds, dx)
}

/// The test-resolution Type-I specimen, damped, its top platen servo-held at `stress`
/// (Pa), prepared (not yet cycled).
fn servo_held(stress: f64) -> World {
    let s = genesis::build(&SpecimenSpec::preset(SpecimenType::I, Resolution::Test)).unwrap();
    let mut w = s.world.clone();
    w.settings.damping = 0.7;
    for wall in &mut w.walls {
        wall.velocity = DVec3::ZERO;
    }
    let area = std::f64::consts::PI * s.spec.radius_m.powi(2);
    w.servos.clear();
    w.servos.push(Servo::new(TOP as u32, stress * area, 0.05));
    w.prepare().unwrap();
    w
}

/// [`servo_held`] at the main job's creep stress (0.8 of the test specimen's UCS,
/// 5.257 MPa), cycled to the explicit default's ratios.
fn loaded_at_creep_stress() -> World {
    let mut w = servo_held(5.257e6);
    assert!(
        w.equilibrate_by(&test(1e-4, 1e-2, 400_000))
            .unwrap()
            .reached
    );
    w
}

/// The PSC loop of the creep experiment (psc.fis steps, the explicit default's ratios
/// for its fallback cycles) with the implicit equilibrium, for `steps` corrosion steps.
fn implicit_psc(steps: u64) -> backfill_creep::dem::corrosion::PscSettings {
    use backfill_creep::dem::corrosion::{Equilibrium, PscSettings, StepControl};
    PscSettings {
        ratio_limit: 1e-4,
        max_ratio_limit: 1e-2,
        min_eq_steps: 10,
        settle_after_crack: 139,
        check_interval: 50,
        max_eq_steps: 20000,
        control: StepControl::PscFis {
            divisor: 4,
            growth: 2.0,
        },
        max_psc_steps: steps,
        density_scaling: true,
        equilibrium: Equilibrium::Implicit(ImplicitSettings::default()),
        ..PscSettings::default()
    }
}

#[test]
fn loaded_specimen_implicit_against_tightly_cycled_explicit() {
    let mut w = servo_held(5.0e6);
    let x0: Vec<DVec3> = w.balls.pos.clone();
    let loaded = w.equilibrate_by(&test(1e-4, 1e-2, 400_000)).unwrap();
    assert!(loaded.reached, "{loaded:?}");
    w.run(2000).unwrap();
    let default = w.equilibrate_by(&test(1e-4, 1e-2, 400_000)).unwrap();
    assert!(default.reached);
    let cracks = w.cracks.len();
    let scale = w
        .balls
        .pos
        .iter()
        .zip(&x0)
        .map(|(x, y)| (*x - *y).length())
        .fold(0.0, f64::max);

    let mut imp = w.clone();
    let solve = imp.solve_static(&ImplicitSettings::default()).unwrap();
    eprintln!("implicit: {solve:?}");
    assert_eq!(solve.fallback, None);

    let mut exp = w.clone();
    let tight = exp.equilibrate_by(&test(1e-9, 1e-7, 2_000_000)).unwrap();
    eprintln!("explicit to 1e-9: {tight:?}");
    assert!(tight.reached);
    assert_eq!(
        exp.cracks.len(),
        cracks,
        "a bond broke on the explicit path"
    );
    assert_eq!(
        imp.cracks.len(),
        cracks,
        "a bond broke on the implicit path"
    );

    let (ds_default, dx_default) = distance(&w, &exp);
    let (ds, dx) = distance(&imp, &exp);
    let platen = (imp.walls[TOP].point - exp.walls[TOP].point).length();
    eprintln!(
        "loading displacement scale {scale:e} m; explicit default vs tight: sigma/sigma_c {ds_default:e}, \
         position {dx_default:e} m; implicit vs tight: sigma/sigma_c {ds:e}, position {dx:e} m, platen {platen:e} m"
    );
    measured::record("implicit02.default_sigma_error", ds_default);
    measured::record("implicit02.implicit_sigma_error", ds);
    measured::record("implicit02.implicit_position_error", dx / scale);
    measured::record("implicit02.newton_iterations", solve.iterations as f64);
    assert!(ds <= 1e-5, "sigma/sigma_c differs by {ds:e}");
    assert!(dx <= 1e-4 * scale, "positions differ by {dx:e} m");
    assert!(platen <= 1e-4 * scale, "platen differs by {platen:e} m");
}

/// The implicit loop keeps its factor from one corrosion step to the next, so a resumed
/// loop must get it back to continue bit for bit (`World::implicit_factor`, saved by the
/// creep checkpoint). Oracle: the loop that was not interrupted. The world and the
/// factor go through their JSON forms, as in a checkpoint. The same resume without the
/// factor is shown to differ, so the comparison can fail.
#[test]
fn implicit_loop_resumed_with_its_factor_continues_bit_for_bit() {
    use backfill_creep::dem::corrosion::{PscState, run_psc_from};
    use backfill_creep::dem::implicit::FactorInputs;
    let w = loaded_at_creep_stress();
    let (n, k) = (40u64, 20u64);
    let set = implicit_psc(n);
    let mut whole = w.clone();
    let mut saved: Option<(String, String, String)> = None;
    run_psc_from(&mut whole, &set, None, |w, reached, st| {
        if reached && st.steps == k {
            saved = Some((
                serde_json::to_string(w).unwrap(),
                serde_json::to_string(st).unwrap(),
                serde_json::to_string(&w.implicit_factor().expect("a factor")).unwrap(),
            ));
        }
        false
    })
    .unwrap();
    let (world_json, state_json, factor_json) = saved.expect("the loop passed step k");
    assert!(
        whole.implicit_counts.converged > k,
        "{:?}",
        whole.implicit_counts
    );
    let resume = |with_factor: bool| {
        let mut r: World = serde_json::from_str(&world_json).unwrap();
        if with_factor {
            let f: FactorInputs<'static> = serde_json::from_str(&factor_json).unwrap();
            r.restore_implicit_factor(&f).unwrap();
        }
        let st: PscState = serde_json::from_str(&state_json).unwrap();
        run_psc_from(&mut r, &set, Some(st), |_, _, _| false).unwrap();
        r
    };
    let text = |w: &World| serde_json::to_string(w).unwrap();
    let resumed = resume(true);
    assert_eq!(resumed.implicit_counts, whole.implicit_counts);
    assert!(
        text(&resumed) == text(&whole),
        "the resumed world differs from the whole loop's"
    );
    assert!(
        text(&resume(false)) != text(&whole),
        "without its factor the resumed loop should differ in the last bits"
    );
}

/// The energy ledger through the implicit PSC loop (I11): 200 corrosion steps on the
/// servo-held test-resolution specimen at 5.257 MPa, with the solve's fallbacks (the
/// explicit settle after each break) in it.
///
/// Oracle: energy conservation, `W = ΔE + D` over the loop (`dem::energy`). Tolerance:
/// a tenth of the smallest of the slip dissipation and the bond-break release the ledger
/// books over the loop (each about a tenth of the boundary work here), so that every
/// term stays resolved to 10 %. The defect this guards against (a failed solve leaving
/// the world at an iterate gone astray, session 32) put the error at 7-29 % of the
/// boundary work, larger than either term. A planted halving of the return mapping's
/// slip booking fails it (9.0e-5 J against 3.5e-5 J); a 20 % under-booking passes: the
/// bound resolves gross defects, not a fine bias. This window has no singular or
/// unsettled fallback, so the restore of the solve's start is not exercised here.
#[test]
fn implicit_loop_keeps_the_energy_ledger() {
    use backfill_creep::dem::corrosion::run_psc_from;
    let mut w = loaded_at_creep_stress();
    let set = implicit_psc(200);
    let e0 = w.energy();
    let cracks0 = w.cracks.len();
    run_psc_from(&mut w, &set, None, |_, _, _| false).unwrap();
    let e = w.energy();
    let work = e.boundary_work - e0.boundary_work;
    let slip = e.slip_dissipation - e0.slip_dissipation;
    let breaks = e.bond_break_release - e0.bond_break_release;
    let err = e.balance_error - e0.balance_error;
    let c = &w.implicit_counts;
    assert!(
        w.cracks.len() > cracks0 && c.fallback_crack > 0 && c.converged > 100,
        "the loop should break bonds and converge most solves: {c:?}"
    );
    let tol = 0.1 * slip.min(breaks);
    measured::record("implicit02.ledger_error_relative", 100.0 * err / work);
    measured::record("implicit02.ledger_tolerance_relative", 100.0 * tol / work);
    assert!(
        err.abs() <= tol,
        "balance error {err:.3e} J over the loop against {tol:.3e} J (boundary work {work:.3e} J, \
         slip {slip:.3e} J, bond breaks {breaks:.3e} J)"
    );
}
