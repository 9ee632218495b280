//! PSC oracle 5: a single bond under a constant tensile load P.
//!
//! Ball A is fixed, ball B is pulled along the line of centres by a constant force P;
//! the bond carries P, so `σ̄ = P/(π R̄²)` (no moment) and the rate law
//! `dR̄/dt = −½ β₁ exp(β₂ P / (π R̄² σ̄_c))` holds with the load fixed. The bond fails
//! when `σ̄ = σ̄_c`, i.e. at `R_f = sqrt(P/(π σ̄_c))`, so the time to failure is
//!
//! ```text
//! t_f = ∫_{R_f}^{R_0} 2 dR / (β₁ exp(β₂ P/(π R² σ̄_c)))
//! ```
//!
//! evaluated here by composite Simpson quadrature (2·10⁴ panels, error < 1e-10
//! relative). The solver integrates the rate law with forces frozen over each PSC step
//! (forward Euler in the radius), re-equilibrating between steps, so its error is about
//! half the accuracy bound on the change of `β₂ σ̄/σ̄_c` per step: with the bound at
//! 1e-3 it must be within 0.5 % at each of five load levels. The psc.fis step control
//! (a quarter of the earliest failure estimate, doubling every 4 steps) is measured
//! against the same quadrature and reported: its estimate uses the current, slowest
//! rate, so on a single bond it overshoots the failure time by more than 100 %. Below the activation stress the bond
//! never corrodes (static-fatigue limit: infinite life), and t_f decreases with P.
//!
//! `cargo test --test psc05_single_bond -- --ignored regenerate` rewrites the
//! static-fatigue curve `oracles/psc/static_fatigue.csv` from these runs.

mod measured;
use approx::assert_relative_eq;
use backfill_creep::World;
use backfill_creep::dem::corrosion::{PscEnd, PscSettings, StepControl, run_psc};
use backfill_creep::dem::world::Load;
use backfill_creep::dem::world::ball::Fixity;
use backfill_creep::dem::world::bond::LinearAtBonding;
use backfill_creep::rng::Rng;
use glam::DVec3;
use psckit::{BETA1, BETA2, R, SIGMA_A_RATIO};
use std::f64::consts::PI;

mod psckit;

const SIGMA_C: f64 = 6.0e6;
const SIGMA_A: f64 = SIGMA_A_RATIO * SIGMA_C;

fn pair(p: f64) -> World {
    let mut w = psckit::world(psckit::bond_material(SIGMA_C, 1e30, (0.0, 0.0)));
    w.balls.push(
        1,
        DVec3::ZERO,
        DVec3::ZERO,
        DVec3::ZERO,
        R,
        2000.0,
        0,
        Fixity(0b11_1111),
    );
    w.balls.push(
        2,
        DVec3::X * 2.0 * R,
        DVec3::ZERO,
        DVec3::ZERO,
        R,
        2000.0,
        0,
        Fixity::FREE,
    );
    w.add_bond(0, 1, 0, LinearAtBonding::Keep, &mut Rng::new(1));
    w.loads.push(Load {
        ball: 1,
        force: DVec3::X * p,
        moment: DVec3::ZERO,
        start: 0.0,
        ramp: 2e-3,
    });
    // Ramp the load in quasi-statically (a sudden load would overshoot to 2P).
    psckit::ramp_in(w, 2e-3)
}

/// The rate-law quadrature of the time to failure (shared with psc07, `tests/psckit`).
fn quadrature(p: f64) -> f64 {
    psckit::quadrature_time_to_failure(p, R, SIGMA_C, BETA1, BETA2)
}

fn solve(p: f64, control: StepControl) -> (PscEnd, f64, u64) {
    let mut w = pair(p);
    let settings = PscSettings {
        control,
        ..PscSettings::default()
    };
    let out = run_psc(&mut w, &settings, |_| {}).unwrap();
    (out.end, w.psc_time, out.corrosion_steps)
}

const LEVELS: [f64; 5] = [0.4, 0.5, 0.6, 0.7, 0.8];

fn p_of(level: f64) -> f64 {
    level * SIGMA_C * PI * R * R
}

#[test]
fn time_to_failure_matches_quadrature_of_the_rate_law() {
    let mut last = f64::INFINITY;
    let (mut err_lo, mut err_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut steps_lo, mut steps_hi) = (u64::MAX, 0u64);
    let (mut def_lo, mut def_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut fis_steps = 0u64;
    for level in LEVELS {
        let p = p_of(level);
        let exact = quadrature(p);
        let (end, t, steps) = solve(p, StepControl::Accuracy { bound: 1e-3 });
        let (_, t_fis, steps_fis) = solve(
            p,
            StepControl::PscFis {
                divisor: 4,
                growth: 2.0,
            },
        );
        let (_, t_default, _) = solve(p, StepControl::Accuracy { bound: 1e-2 });
        let err_default = (t_default - exact) / exact;
        let (err, err_fis) = ((t - exact) / exact, (t_fis - exact) / exact);
        eprintln!(
            "P/Pc = {level}: t_f = {exact:.6e} s; accuracy(1e-3) error {err:.3e} in {steps} \
             steps; accuracy(1e-2) error {err_default:.3e}; psc.fis error {err_fis:.3e} in \
             {steps_fis} steps"
        );
        assert!(
            err_default.abs() < 1e-2,
            "default bound error {err_default}"
        );
        assert_eq!(
            end,
            PscEnd::Failure,
            "once the bond breaks the load cannot be held"
        );
        assert!(err.abs() < 5e-3, "error {err} at P/Pc = {level}");
        assert!(t < last, "t_f must decrease with the load");
        last = t;
        (err_lo, err_hi) = (err_lo.min(err), err_hi.max(err));
        (steps_lo, steps_hi) = (steps_lo.min(steps), steps_hi.max(steps));
        (def_lo, def_hi) = (def_lo.min(err_default), def_hi.max(err_default));
        fis_steps = fis_steps.max(steps_fis);
        if level == 0.4 || level == 0.8 {
            measured::record(
                &format!("psc05_single_bond.fis_percent_{}", (level * 10.0) as u32),
                100.0 * err_fis,
            );
        }
    }
    measured::record("psc05_single_bond.err_min", err_lo);
    measured::record("psc05_single_bond.err_max", err_hi);
    measured::record("psc05_single_bond.steps_min", steps_lo as f64);
    measured::record("psc05_single_bond.steps_max", steps_hi as f64);
    measured::record("psc05_single_bond.default_min", def_lo);
    measured::record("psc05_single_bond.default_max", def_hi);
    measured::record("psc05_single_bond.fis_steps", fis_steps as f64);
}

/// VALIDATION P5e: the static-fatigue curve, t_f strictly decreasing in P over the whole
/// range 0.25-0.9 of P/P_c that `oracles/psc/static_fatigue.csv` covers, with the default
/// bound (1e-2, within 1 % of the quadrature, row P5a) and for the quadrature itself.
#[test]
fn static_fatigue_curve_decreases_over_0_25_to_0_9() {
    let levels = [0.25, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9];
    let mut last = (f64::INFINITY, f64::INFINITY);
    for level in levels {
        let p = p_of(level);
        let exact = quadrature(p);
        let (end, t, _) = solve(p, StepControl::Accuracy { bound: 1e-2 });
        assert_eq!(end, PscEnd::Failure, "P/Pc = {level}");
        eprintln!("P/Pc = {level}: t_f = {t:.4e} s (quadrature {exact:.4e} s)");
        assert!(
            approx::relative_eq!(t, exact, max_relative = 1e-2),
            "P/Pc = {level}: {t} vs {exact}"
        );
        assert!(
            t < last.0 && exact < last.1,
            "t_f must decrease at P/Pc = {level}"
        );
        last = (t, exact);
    }
}

#[test]
fn below_the_activation_stress_the_bond_lives_forever() {
    let p = 0.9 * SIGMA_A * PI * R * R;
    let mut w = pair(p);
    let out = run_psc(&mut w, &PscSettings::default(), |_| {}).unwrap();
    assert_eq!(out.end, PscEnd::StaticFatigueLimit);
    assert_eq!(out.corrosion_steps, 0);
    assert_eq!(w.psc_time, 0.0);
    assert!(w.bonds.rec[0].intact);
}

#[test]
fn the_bond_breaks_in_tension_at_the_predicted_radius() {
    let p = p_of(0.6);
    let mut w = pair(p);
    let out = run_psc(&mut w, &PscSettings::default(), |_| {}).unwrap();
    assert_eq!(w.cracks.len(), 1);
    let c = &w.cracks[0];
    let rf = (p / (PI * SIGMA_C)).sqrt();
    eprintln!("failure radius {:.6e} vs {rf:.6e}", c.bond_radius);
    measured::record(
        "psc05_single_bond.radius_err",
        (c.bond_radius - rf).abs() / rf,
    );
    assert_eq!(
        c.mode,
        backfill_creep::laws::parallel_bond::FailureMode::Tension
    );
    assert_relative_eq!(c.bond_radius, rf, max_relative = 1e-3);
    // Oracle 7: the ledger balances through thousands of corrosion increments and the
    // break (the corrosion channel books the strain energy each increment removes).
    let e = w.energy();
    eprintln!(
        "ledger: corrosion release {:.4e} J, break release {:.4e} J, balance error {:.3e} \
         (relative)",
        e.corrosion_release, e.bond_break_release, e.balance_error_relative
    );
    assert!(e.corrosion_release > 0.0 && e.bond_break_release > 0.0);
    measured::record("psc05_single_bond.ledger", e.balance_error_relative.abs());
    measured::record(
        "psc05_single_bond.corrosion_steps",
        out.corrosion_steps as f64,
    );
    assert!(e.balance_error_relative.abs() < 1e-6);
}

#[test]
#[ignore = "regenerates oracles/psc/static_fatigue.csv"]
fn regenerate() {
    let mut csv = String::from(
        "load_ratio,sigma_over_sigma_c,t_f_quadrature_s,t_f_accuracy_1e-3_s,t_f_pscfis_s\n",
    );
    for level in [0.25, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9] {
        let p = p_of(level);
        let (_, t, _) = solve(p, StepControl::Accuracy { bound: 1e-3 });
        let (_, tf, _) = solve(
            p,
            StepControl::PscFis {
                divisor: 4,
                growth: 2.0,
            },
        );
        csv += &format!("{level},{level},{:e},{t:e},{tf:e}\n", quadrature(p));
    }
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("oracles/psc/static_fatigue.csv");
    std::fs::write(path, csv).unwrap();
}

/// The same oracle with the implicit equilibrium between corrosion steps
/// (`backfill_creep::dem::implicit`, issue 28): the single bond re-equilibrated exactly
/// after each corrosion step carries P again, so t_f is the quadrature's within the same
/// 5e-3, and it is the explicit loop's t_f (same step control) within 1e-4: both loops
/// integrate the same rate law over the same steps, and differ only by the explicit
/// equilibrium's residual (ratio 1e-5, a relative bond-stress error of that order,
/// times β₂ = 8 in the rate). A solve that saw a corrosion step's change of the bond
/// force one step late would be off by about half the accuracy bound, 5e-4.
#[test]
fn implicit_equilibrium_time_to_failure_matches_quadrature() {
    use backfill_creep::dem::corrosion::Equilibrium;
    use backfill_creep::dem::implicit::ImplicitSettings;
    for level in [0.5, 0.8] {
        let p = p_of(level);
        let exact = quadrature(p);
        let mut w = pair(p);
        let settings = PscSettings {
            control: StepControl::Accuracy { bound: 1e-3 },
            equilibrium: Equilibrium::Implicit(ImplicitSettings::default()),
            ..PscSettings::default()
        };
        let out = run_psc(&mut w, &settings, |_| {}).unwrap();
        let err = (w.psc_time - exact) / exact;
        let (_, t_explicit, _) = solve(p, StepControl::Accuracy { bound: 1e-3 });
        let against = (w.psc_time - t_explicit) / t_explicit;
        eprintln!(
            "implicit, P/Pc = {level}: error {err:.3e}, against explicit {against:.3e}, {:?}",
            w.implicit_counts
        );
        assert!(against.abs() < 1e-4, "{against} from the explicit loop");
        let tag = (level * 10.0) as u32;
        measured::record(&format!("psc05_single_bond.implicit_err_{tag}"), err);
        measured::record(
            &format!("psc05_single_bond.implicit_vs_explicit_{tag}"),
            against,
        );
        assert_eq!(out.end, PscEnd::Failure);
        assert!(err.abs() < 5e-3, "error {err} at P/Pc = {level}");
        assert!(w.implicit_counts.converged > 0);
    }
}

/// β₁ is a pure time scale (issue 31: `calibrate-psc --lab` fits it as a shift of
/// `ln t_f`): the rate law's right side is proportional to β₁, and both step controls
/// choose their PSC steps in proportion to the current time scale, so the same
/// corrosion increments are taken in times `∝ 1/β₁`, and `t_f(k β₁) = t_f(β₁)/k`. Oracle:
/// that identity, to 1e-9 relative (the increments are equal to round-off, ~1e-16
/// relative each, over a few thousand steps), for both controls.
#[test]
fn time_to_failure_scales_as_one_over_beta1() {
    let p = p_of(0.6);
    for control in [
        StepControl::Accuracy { bound: 1e-2 },
        StepControl::PscFis {
            divisor: 4,
            growth: 2.0,
        },
    ] {
        let run = |k: f64| {
            let mut w = pair(p);
            if let Some(ps) = w.bond_materials[0].psc.as_mut() {
                ps.beta1_m_s *= k;
            }
            let settings = PscSettings {
                control,
                ..PscSettings::default()
            };
            let out = run_psc(&mut w, &settings, |_| {}).unwrap();
            assert_eq!(out.end, PscEnd::Failure);
            (w.psc_time, out.corrosion_steps)
        };
        let (t1, n1) = run(1.0);
        let (t3, n3) = run(3.0);
        assert_eq!(n1, n3, "the same corrosion steps");
        let err = t3 * 3.0 / t1 - 1.0;
        measured::record(
            &format!(
                "psc05_single_bond.beta1_scaling_{}",
                if matches!(control, StepControl::Accuracy { .. }) {
                    "accuracy"
                } else {
                    "fis"
                }
            ),
            err,
        );
        assert!(
            err.abs() < 1e-9,
            "{control:?}: t_f(3 β₁) · 3 / t_f(β₁) − 1 = {err:e}"
        );
    }
}
