//! Bond oracle 2: failure of the parallel bond at the closed-form strength, in each
//! pure mode, and Formula (1) under random combined loading.
//!
//! Set-up: a bonded pair (R = 1 mm, λ̄ = 0.8 so R̄ = 0.8 mm, Ē = 7 GPa, κ̄ = 1.25,
//! σ̄_c = 6 MPa, c̄ = 5.45 MPa, φ̄ = 0, no scatter), all DOFs fixed, driven by a
//! prescribed constant relative motion (see bond01 for the kinematics of each mode).
//!
//! Closed forms (Formula (1) with one load component non-zero):
//! * tension: σ̄ = −F̄_n/Ā ≥ σ̄_c  ⇔  |F̄_n| = σ̄_c Ā;   crack mode tension;
//! * bending: σ̄ = |M̄_b| R̄/Ī     ⇔  |M̄_b| = σ̄_c Ī/R̄; crack mode tension;
//! * shear:   τ̄ = |F̄_s|/Ā        ⇔  |F̄_s| = c̄ Ā;      crack mode shear;
//! * twist:   τ̄ = |M̄_t| R̄/J̄     ⇔  |M̄_t| = c̄ J̄/R̄;  crack mode shear.
//!
//! The load grows by a known increment per step (k̄_nĀ v Δt, k̄_sĀ v Δt, k̄_nĪ 2ωΔt,
//! k̄_sJ̄ 2ωΔt; ≈5e-4 of the strength, ~2000 steps to failure). Check: the last intact
//! step's load is below the closed form and the closed form is at most one increment
//! above it (so the failing step, whose load would have been last + increment, reached
//! it): the test's tolerance is exactly one step increment, plus 1e-9 relative for the
//! round-off and for the cos θ ≤ 1 shortening of the shear increment (normal turned by
//! ≤ 1e-3 rad, 1e-7 relative, which only makes the true increment smaller).
//!
//! Proptest (combined loads): random constant translation of ball b and spins of both
//! balls, random φ̄ ∈ [0°, 30°]. At every step while the bond is intact the test's own
//! Formula (1) (from the reported forces) gives σ̄ < σ̄_c and τ̄ < c̄ − σ tan φ̄
//! (σ = −F̄_n/Ā capped at σ̄_c). At the break step, the forces the bond would have had
//! are extrapolated linearly from the last two intact steps (the loading is at a
//! constant rate, so the increments are constant up to the turning of the contact frame,
//! ≤ 1e-6 rad per step); they must reach a strength within 1e-6 relative (the
//! extrapolation error is second order in the increment, ≈(5e-4)² plus the frame
//! turning), and the crack mode must be the one Formula (1) names (tension checked
//! first), unless both criteria are within that tolerance.

mod bondkit;
mod measured;
use backfill_creep::laws::parallel_bond::{BondForce, FailureMode};
use bondkit::{Consts, PairSpec, formula1, prescribe};
use glam::DVec3;
use proptest::prelude::*;
use rstest::rstest;

const SIGMA_C: f64 = 6e6;
const COHESION: f64 = 5.45e6;

fn spec() -> PairSpec {
    PairSpec {
        sigma_c: SIGMA_C,
        cohesion: COHESION,
        ..PairSpec::default()
    }
}

#[derive(Clone, Copy, Debug)]
enum Mode {
    Tension,
    Shear,
    Bending,
    Twist,
}

#[rstest]
#[case::tension(Mode::Tension)]
#[case::shear(Mode::Shear)]
#[case::bending(Mode::Bending)]
#[case::twist(Mode::Twist)]
fn pure_mode_breaks_at_closed_form_strength(#[case] mode: Mode) {
    let s = spec();
    let c = s.consts();
    let mut w = s.build();
    let (v, om, dt) = (1e-3, 0.5, s.dt);
    let z = DVec3::ZERO;
    let perp = DVec3::new(0.0, 0.6, 0.8);
    let (closed, inc, want) = match mode {
        Mode::Tension => {
            prescribe(&mut w, z, z, DVec3::X * v, z);
            (SIGMA_C * c.a, c.kn * c.a * v * dt, FailureMode::Tension)
        }
        Mode::Shear => {
            prescribe(&mut w, z, z, perp * v, z);
            (COHESION * c.a, c.ks * c.a * v * dt, FailureMode::Shear)
        }
        Mode::Bending => {
            prescribe(&mut w, z, -perp * om, z, perp * om);
            (
                SIGMA_C * c.i / c.r,
                c.kn * c.i * 2.0 * om * dt,
                FailureMode::Tension,
            )
        }
        Mode::Twist => {
            prescribe(&mut w, z, -DVec3::X * om, z, DVec3::X * om);
            (
                COHESION * c.j / c.r,
                c.ks * c.j * 2.0 * om * dt,
                FailureMode::Shear,
            )
        }
    };
    let load = |f: &BondForce| match mode {
        Mode::Tension => -f.fn_,
        Mode::Shear => f.fs.length(),
        Mode::Bending => f.mb.length(),
        Mode::Twist => f.mt.abs(),
    };
    w.prepare().unwrap();
    let mut last = 0.0;
    for _ in 0..10000 {
        last = load(&w.bonds.rec[0].force);
        w.cycle().unwrap();
        if !w.bonds.rec[0].intact {
            break;
        }
    }
    assert!(!w.bonds.rec[0].intact, "{mode:?}: no break");
    assert_eq!(w.cracks.len(), 1);
    assert_eq!(w.cracks[0].mode, want, "{mode:?}");
    let frac = (closed - last) / inc;
    let err = ((last + inc) - closed).abs() / closed;
    measured::record(
        &format!("bond02_failure.frac_{}", format!("{mode:?}").to_lowercase()),
        frac,
    );
    eprintln!(
        "{mode:?}: closed form {closed:.6e}, last intact load {last:.6e}, increment \
         {inc:.3e}: (closed - last)/increment = {frac:.4}; |load at break - closed|/closed \
         = {err:.3e}"
    );
    assert!(last < closed, "{mode:?}: intact above strength");
    assert!(
        closed <= (last + inc) * (1.0 + 1e-9),
        "{mode:?}: broke late"
    );
}

/// Shear strength `c̄ − σ tan φ̄`, σ = −F̄_n/Ā capped at σ̄_c (the test's own rule).
fn shear_strength(f: &BondForce, c: &Consts, tan_phi: f64) -> f64 {
    COHESION - (-f.fn_ / c.a).min(SIGMA_C) * tan_phi
}

fn extrapolate(a: &BondForce, b: &BondForce) -> BondForce {
    // 2b - a
    BondForce {
        fn_: 2.0 * b.fn_ - a.fn_,
        fs: b.fs * 2.0 - a.fs,
        mt: 2.0 * b.mt - a.mt,
        mb: b.mb * 2.0 - a.mb,
    }
}

fn vec3(r: f64) -> impl Strategy<Value = DVec3> {
    (-r..r, -r..r, -r..r).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn combined_loading_obeys_formula_1(
        vb in vec3(1e-3),
        wa in vec3(0.5),
        wb in vec3(0.5),
        phi in 0.0f64..30.0,
    ) {
        let s = PairSpec { phi_deg: phi, ..spec() };
        let c = s.consts();
        let tan_phi = phi.to_radians().tan();
        let mut w = s.build();
        prescribe(&mut w, DVec3::ZERO, wa, vb, wb);
        w.prepare().unwrap();
        let (mut f1, mut f2) = (BondForce::default(), BondForce::default());
        let mut steps = 0;
        while w.bonds.rec[0].intact && steps < 100_000 {
            f1 = f2;
            f2 = w.bonds.rec[0].force;
            let (sig, tau) = formula1(&f2, &c);
            prop_assert!(sig < SIGMA_C, "intact with sigma {sig}");
            prop_assert!(tau < shear_strength(&f2, &c, tan_phi), "intact with tau {tau}");
            w.cycle().unwrap();
            steps += 1;
        }
        prop_assume!(!w.bonds.rec[0].intact && steps > 10);
        let fe = extrapolate(&f1, &f2);
        let (sig, tau) = formula1(&fe, &c);
        let tc = shear_strength(&fe, &c, tan_phi);
        let tol = 1e-6;
        let (rs, rt) = (sig / SIGMA_C, tau / tc);
        prop_assert!(rs >= 1.0 - tol || rt >= 1.0 - tol,
            "extrapolated load below both strengths: {rs} {rt}");
        let mode = w.cracks[0].mode;
        if rs >= 1.0 + tol {
            prop_assert_eq!(mode, FailureMode::Tension);
        } else if rs < 1.0 - tol && rt >= 1.0 + tol {
            prop_assert_eq!(mode, FailureMode::Shear);
        }
    }
}
