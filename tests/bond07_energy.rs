//! Bond oracle 7: bond strain energy and the energy ledger through a bond break.
//!
//! (a) What it proves: `EnergyReport::strain_bond` is the bond strain energy
//! E = F̄_n²/(2k̄_nĀ) + |F̄_s|²/(2k̄_sĀ) + M̄_t²/(2k̄_sJ̄) + |M̄_b|²/(2k̄_nĪ), with the
//! constants computed here from the inputs (k̄_n = Ē/(R_a+R_b), k̄_s = k̄_n/κ̄,
//! R̄ = λ̄ min R, Ā, Ī, J̄ of the disc), after a combined prescribed deformation (all four
//! modes at once). The same formula on the same forces, so the only difference is the
//! round-off of evaluating the constants: tolerance 1e-12 relative.
//!
//! (b) What it proves: the ledger `W − ΔE − D` closes through a bond break, with the
//! break booked as `bond_break_release`. Scenario examples/bonded_pair.toml (ball 1
//! fixed, ball 2 pulled along +x by a force ramped to 40 N over 0.02 s, local damping
//! 0.7, tensile break at σ̄_c Ā = 18.85 N).
//! * `balance_error_relative` ≤ 1e-9 at every step: the ledger's channels are exact
//!   sums of leapfrog-consistent increments, so only round-off (≈1e-16 per step over
//!   2e4 steps) remains; 1e-9 is the project's ledger tolerance, before and through the
//!   break (`ledger_balances_through_tensile_break`).
//! * The release is what the bond holds when it stops acting. A broken bond exerts
//!   nothing at the end of its break step, so the leapfrog kinetic energy sees only the
//!   first half of the bond's work in that step (the trapezoid with the previous force,
//!   ½ F̄_n,prev Δu, Δu the opening in that step: ball 2's x displacement; the pull is
//!   along the line of centres so shear, twist and bending stay exactly zero). The
//!   release must therefore be E_prev − ½ F̄_n,prev Δu (F̄_n compression-positive, so in
//!   tension this adds ½ |F̄_n,prev| Δu) — checked to 1e-9 relative (round-off of Δu from
//!   positions). It differs from the strain energy of the last intact step by at most
//!   that step's work increment |F̄_n,prev Δu| + k̄_nĀΔu²/2 (checked as stated).
//! * The crack's mode is tension and its recorded energy equals the release.

mod bondkit;
mod common;
mod measured;
use backfill_creep::laws::parallel_bond::FailureMode;
use bondkit::{PairSpec, energy, prescribe};
use glam::DVec3;
use std::f64::consts::PI;

#[test]
fn strain_bond_is_closed_form_energy_of_the_bond_forces() {
    let spec = PairSpec::default();
    let c = spec.consts();
    let mut w = spec.build();
    prescribe(
        &mut w,
        DVec3::ZERO,
        DVec3::new(2e-4, -3e-4, 1e-4),
        DVec3::new(1e-6, 0.5e-6, -0.3e-6),
        DVec3::new(-1e-4, 4e-4, 2e-4),
    );
    w.prepare().unwrap();
    w.run(1000).unwrap();
    let f = w.bonds.rec[0].force;
    assert!(f.fn_ != 0.0 && f.fs.length() > 0.0 && f.mt != 0.0 && f.mb.length() > 0.0);
    let e = w.energy();
    let expect = energy(&f, &c);
    let err = ((e.strain_bond - expect) / expect).abs();
    eprintln!("strain_bond relative error {err:.3e} (E = {expect:.6e} J)");
    measured::record("bond07_energy.strain_err", err);
    assert!(err < 1e-12, "{} vs {expect}", e.strain_bond);
    assert_eq!(e.strain_contact, 0.0, "the linear part must stay out");
}

/// Run examples/bonded_pair.toml; per step: max |balance_error_relative| before the
/// break, after the break, and the break data
/// `(fn_prev, e_prev, du, release, balance_error_at_break)`; and the largest difference
/// between the ledger's kinetic + strain energy and the same energy computed here from
/// the state, over the bond's strain energy at its strength `(σ̄_cĀ)²/2k̄_nĀ`: kinetic
/// `½ m v₋·v₊ + ½ I ω₋·ω₊` of ball 2 (the leapfrog's kinetic energy at a time, v₋ and v₊
/// the stored half-step velocities before and after the step; ball 1 is fixed), strain
/// `F̄_n²/2k̄_nĀ` with k̄_nĀ from the example's inputs (`example_consts`; shear, twist and
/// bending stay zero in this pull, asserted) and `½F_n²/k_n + ½|F_s|²/k_s` per active
/// linear contact.
/// `(fn_prev, e_prev, du, release, balance_error_at_break)` of the break step.
type BreakData = (f64, f64, f64, f64, f64);

fn run_bonded_pair() -> (f64, f64, BreakData, backfill_creep::World, f64) {
    let mut w = common::example("bonded_pair.toml").world;
    w.prepare().unwrap();
    let (kb, sigma_c_a) = example_consts();
    let scale = sigma_c_a * sigma_c_a / (2.0 * kb);
    let (mut before, mut after) = (0.0f64, 0.0f64);
    let mut state_diff = 0.0f64;
    let mut broke = None;
    for _ in 0..20000 {
        let e_now = w.energy();
        let f_bond = w.bonds.rec[0].force;
        let fn_prev = f_bond.fn_;
        let e_prev = e_now.strain_bond;
        let x_prev = w.balls.pos[1].x - w.balls.pos[0].x;
        let mut strain_state = 0.0;
        if w.bonds.rec[0].intact {
            assert!(f_bond.fs == DVec3::ZERO && f_bond.mt == 0.0 && f_bond.mb == DVec3::ZERO);
            strain_state += fn_prev * fn_prev / (2.0 * kb);
        }
        let l = &w.contacts;
        for k in 0..l.len() {
            if l.rec[k].active {
                strain_state += l.rec[k].fn_.powi(2) / (2.0 * l.rec[k].params.kn)
                    + l.rec[k].fs.length_squared() / (2.0 * l.rec[k].params.ks);
            }
        }
        let (v_minus, s_minus) = (w.balls.vel[1], w.balls.spin[1]);
        w.cycle().unwrap();
        let b = &w.balls;
        let kinetic_state = 0.5 * b.mass[1] * b.mass_scale[1] * v_minus.dot(b.vel[1])
            + 0.5 * b.inertia[1] * b.mass_scale[1] * s_minus.dot(b.spin[1]);
        let ledger = e_now.kinetic_translational
            + e_now.kinetic_rotational
            + e_now.strain_bond
            + e_now.strain_contact;
        state_diff = state_diff.max((kinetic_state + strain_state - ledger).abs() / scale);
        let e = w.energy();
        if broke.is_none() && !w.bonds.rec[0].intact {
            let du = (w.balls.pos[1].x - w.balls.pos[0].x) - x_prev;
            broke = Some((fn_prev, e_prev, du, e.bond_break_release, e.balance_error));
        }
        if broke.is_none() {
            before = before.max(e.balance_error_relative.abs());
        } else {
            after = after.max(e.balance_error_relative.abs());
        }
    }
    (
        before,
        after,
        broke.expect("the bond must break"),
        w,
        state_diff,
    )
}

/// k̄_n Ā and σ̄_c Ā of the example, from its inputs (R = 1 mm, Ē = 7 GPa, λ̄ = 1,
/// σ̄_c = 6 MPa).
fn example_consts() -> (f64, f64) {
    let r = 1e-3;
    (7.0e9 / (2.0 * r) * PI * r * r, 6.0e6 * PI * r * r)
}

#[test]
fn break_release_is_the_bond_energy_at_the_break_step() {
    let (before, _, (fn_prev, e_prev, du, release, _), w, _) = run_bonded_pair();
    let (kb, sigma_c_a) = example_consts();
    assert_eq!(w.cracks.len(), 1);
    assert_eq!(w.cracks[0].mode, FailureMode::Tension);
    assert_eq!(w.cracks[0].energy, release);
    let f_break = fn_prev - kb * du;
    let expect = e_prev - 0.5 * fn_prev * du;
    let err = ((release - expect) / expect).abs();
    let work_inc = (fn_prev * du).abs() + 0.5 * kb * du * du;
    eprintln!(
        "ledger |balance_error_relative| before the break {before:.3e}; release \
         {release:.6e} J vs closed form {expect:.6e} J: relative error {err:.3e}; \
         |release - E_prev| = {:.3e} J <= step work {work_inc:.3e} J; break load {:.6} N \
         vs sigma_c A {sigma_c_a:.6} N",
        (release - e_prev).abs(),
        -f_break
    );
    assert!(before < 1e-9, "ledger error before the break {before}");
    measured::record("bond07_energy.release_err", err);
    assert!(err < 1e-9, "release {release} vs {expect}");
    assert!((release - e_prev).abs() <= work_inc * (1.0 + 1e-9));
    // Sanity of the break load itself (bond02 checks it precisely).
    assert!(-fn_prev < sigma_c_a && -f_break >= sigma_c_a * (1.0 - 1e-12));
}

/// The ledger must close to 1e-9 through the break too. (A first version booked the
/// release as E(F̄_break), the energy after the break step's increment, and left the
/// ledger off by ½ F̄_break Δu, 1.1e-4 relative at the break; this test caught it.)
#[test]
fn ledger_balances_through_tensile_break() {
    let (before, after, (fn_prev, _, du, _, err_at_break), _, state_diff) = run_bonded_pair();
    let (kb, _) = example_consts();
    let f_break = fn_prev - kb * du;
    let half_work = 0.5 * f_break.abs() * du.abs();
    eprintln!(
        "max |balance_error_relative| before {before:.3e}, after the break {after:.3e}; \
         balance error at break {err_at_break:.4e} J = {:.6} x (½ F_break du = \
         {half_work:.4e} J)",
        err_at_break / half_work
    );
    assert!(
        before < 1e-9 && after < 1e-9,
        "ledger error {before} / {after}"
    );
    eprintln!(
        "ledger vs state energy: max difference {state_diff:.3e} of the bond's energy at strength"
    );
    measured::record("bond07_energy.ledger_before", before);
    measured::record("bond07_energy.ledger_after", after);
    measured::record("bond07_energy.state_diff", state_diff);
    // The same terms summed in another order: round-off.
    assert!(state_diff < 1e-12, "ledger vs state energy {state_diff}");
}
