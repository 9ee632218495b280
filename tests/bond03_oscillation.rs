//! Bond oracle 3: free oscillation of an undamped bonded pair about the touching state.
//!
//! What it proves: the bond acts in parallel with the linear contact in compression
//! and alone in tension, with the closed-form stiffnesses, and the leapfrog integration
//! with the bond conserves the ledger's total energy.
//!
//! Set-up: two equal balls (R = 1 mm, ρ = 2000 kg/m³, mass m, reduced mass m* = m/2),
//! exactly touching, bonded (λ̄ = 0.8, Ē = 7 GPa), no gravity, no damping, given
//! opposite velocities ±v along the line of centres. Each ball's direct stiffness is
//! 2e7 N/m, so the linear contact is k_n = 2e7·2e7/(2e7+2e7) = 1e7 N/m (series).
//!
//! Closed form: the gap g = |x_b − x_a| − 2R obeys m* g'' = −k g with
//! k = k_n + k̄_n Ā for g < 0 (both springs; the bond was installed force-free at g = 0,
//! the linear contact starts at overlap 0) and k = k̄_n Ā for g > 0 (bond only). The
//! motion is a sequence of half-sine arcs, so a compression phase lasts
//! π sqrt(m*/(k_n + k̄_n Ā)) and a tension phase π sqrt(m*/(k̄_n Ā)).
//!
//! Measurement: zero crossings of g interpolated linearly between steps; durations of
//! the phases between consecutive crossings (the first, partial phase from the initial
//! state is skipped).
//!
//! Tolerance 1e-3 relative on each phase: the leapfrog period error is (ω Δt)²/24
//! = 4e-6 at ω Δt = 0.01; linear interpolation of a crossing errs by O(g''' Δt³), and
//! g'' = 0 at a crossing, so below 1e-6 of a phase of 300 steps; the stiffness kink at
//! g = 0 contributes a phase error of the same O((ωΔt)²) order. 1e-3 leaves a factor of
//! more than 100 in margin while still failing for any wrong stiffness (a missing linear part
//! changes the compression phase by 55%).
//!
//! Energy: with the leapfrog-consistent kinetic energy ½ m v^{t−½}·v^{t+½} the total
//! K + ½kg² of a linear spring is conserved exactly; the kink at g = 0 (stiffness
//! jumps, force continuous) breaks this only at the crossing steps, bounded by
//! O((ωΔt)²) = 1e-4 of the energy and not accumulating (symplectic integrator).
//! We require |balance_error| ≤ 1e-4 × initial total at every step. Independently of
//! the ledger, the same energy is computed in the test from the state and the closed
//! form stiffnesses, `Σ ½ m v₋·v₊ + ½ (k̄_nĀ + [g < 0] k_n) g²` (v₊ = v₋ + Δt F/m, g from
//! the positions), and must stay within the same 1e-4 of the initial energy.

mod bondkit;
mod measured;
use bondkit::PairSpec;
use glam::DVec3;
use std::f64::consts::PI;

#[test]
fn compression_and_tension_half_periods_and_energy() {
    let spec = PairSpec {
        dt: 5e-9,
        fixed: false,
        ball_kn: 2e7,
        ball_ks: 1e7,
        ..PairSpec::default()
    };
    let c = spec.consts();
    let mut w = spec.build();
    let v = 0.01;
    w.balls.vel[0] = DVec3::X * v;
    w.balls.vel[1] = -DVec3::X * v;
    w.prepare().unwrap();
    let m = w.balls.mass[0];
    let ms = m / 2.0;
    let kn_lin = 2e7 * 2e7 / (2e7 + 2e7);
    let kb = c.kn * c.a;
    let t_comp = PI * (ms / (kn_lin + kb)).sqrt();
    let t_tens = PI * (ms / kb).sqrt();
    let e0 = w.energy().total;
    let gap = |w: &backfill_creep::World| (w.balls.pos[1] - w.balls.pos[0]).length() - 2e-3;
    let (mut g_prev, mut t_prev) = (gap(&w), w.time);
    let mut crossings: Vec<(f64, bool)> = Vec::new(); // (time, into tension?)
    let mut worst_energy = 0.0f64;
    let mut worst_state = 0.0f64;
    let mut saw_linear = false;
    let steps = ((6.0 * (t_comp + t_tens)) / spec.dt) as u64;
    for _ in 0..steps {
        w.cycle().unwrap();
        let g = gap(&w);
        saw_linear |= w.contacts.rec.iter().any(|r| r.active);
        if (g_prev < 0.0 && g >= 0.0) || (g_prev > 0.0 && g <= 0.0) {
            let tc = t_prev + (w.time - t_prev) * g_prev / (g_prev - g);
            crossings.push((tc, g >= 0.0));
        }
        let e = w.energy();
        worst_energy = worst_energy.max((e.balance_error / e0).abs());
        let b = &w.balls;
        let kinetic: f64 = (0..2)
            .map(|i| 0.5 * b.mass[i] * b.vel[i].dot(b.vel[i] + w.dt * b.force[i] / b.mass[i]))
            .sum();
        let k = kb + if g < 0.0 { kn_lin } else { 0.0 };
        worst_state = worst_state.max(((kinetic + 0.5 * k * g * g) / e0 - 1.0).abs());
        g_prev = g;
        t_prev = w.time;
    }
    assert!(saw_linear && w.bonds.rec[0].intact);
    assert!(crossings.len() >= 8, "{crossings:?}");
    let (mut worst_c, mut worst_t, mut nc, mut nt) = (0.0f64, 0.0f64, 0, 0);
    for p in crossings.windows(2) {
        let dur = p[1].0 - p[0].0;
        if p[0].1 {
            worst_t = worst_t.max((dur / t_tens - 1.0).abs());
            nt += 1;
        } else {
            worst_c = worst_c.max((dur / t_comp - 1.0).abs());
            nc += 1;
        }
    }
    eprintln!(
        "compression half-period error {worst_c:.3e} ({nc} phases), tension {worst_t:.3e} \
         ({nt} phases); energy balance error / E0 {worst_energy:.3e}"
    );
    measured::record("bond03_oscillation.comp_err", worst_c);
    measured::record("bond03_oscillation.tens_err", worst_t);
    measured::record("bond03_oscillation.energy", worst_energy);
    assert!(nc >= 3 && nt >= 3);
    assert!(worst_c < 1e-3, "compression phase error {worst_c}");
    assert!(worst_t < 1e-3, "tension phase error {worst_t}");
    assert!(worst_energy < 1e-4, "energy error {worst_energy}");
    eprintln!("state energy (closed-form springs) vs E0: {worst_state:.3e}");
    measured::record("bond03_oscillation.state_energy", worst_state);
    assert!(worst_state < 1e-4, "state energy error {worst_state}");
}
