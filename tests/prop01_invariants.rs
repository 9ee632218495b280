//! Property tests of the solver's invariants on random small bonded packings.
//!
//! Each case is 8 to 40 balls (radii 1.7-1.9 mm) on a jittered cubic lattice of pitch
//! 3.6 mm, so that neighbours overlap by up to ~0.5 mm or stand apart by up to ~0.5 mm,
//! with random velocities (≤ 0.5 m/s per component) and spins (≤ 100 rad/s), frictional
//! (μ random in [0, 1)); the pairs closer than a gap of 0.1 mm are bonded (the test's own
//! pair rule, from the unrotated coordinates). No walls, no gravity, no damping, so:
//!
//! 1. Newton's third law: after every step the forces on the balls sum to zero, and the
//!    moments plus the moments of the forces about the origin sum to zero (contacts and
//!    bonds act in equal and opposite pairs, so only the round-off of accumulating the
//!    ≤ 40 per-ball sums remains: ≤ ~100 ε of the summed magnitudes; tolerance 1e-12 of
//!    them);
//! 2. linear and angular momentum `Σ m v`, `Σ x × m v + I ω` (x after the step, v the
//!    half-step velocity that moved it: the leapfrog conserves that pairing exactly when
//!    the torques balance, `x_{n+1} × v = x_n × v`) stay at their initial values over
//!    200 steps to round-off (≈ ε of the momentum scale per step, 200 steps: 1e-11 of the
//!    scale);
//! 3. the energy ledger closes: after 400 steps at the automatic step with safety 0.1,
//!    `|balance_error_relative| ≤ 0.25 (ω Δt)²` per contact onset or release counted in
//!    the run (the only errors of the scheme are those events', O((ω Δt)²) each, as in
//!    dem05 and dem09; `EVENT_ERROR`);
//! 4. objectivity: the whole initial state turned by a random rotation Q gives, after 60
//!    steps, positions, velocities, spins, forces and bond forces equal to Q times those
//!    of the unturned run (tolerance below);
//! 5. a checkpoint written after N steps and read back, run M more steps, is bit for bit
//!    the state of N + M steps straight (the checkpoint text holds every f64 in its
//!    shortest round-trip form, so equal texts are equal bits).
//!
//! Failure persistence is off: the cases are drawn from proptest's deterministic seed of
//! the test's name, and a failing case is printed shrunk; a committed regressions file
//! would only re-run what the printed case already shows.

use backfill_creep::World;
use backfill_creep::dem::world::ball::Fixity;
use backfill_creep::dem::world::bond::{BondMaterial, LinearAtBonding};
use backfill_creep::dem::world::material::{Material, Stiffness};
use backfill_creep::dem::world::{Settings, TimeStep};
use backfill_creep::io::input::checkpoint;
use backfill_creep::rng::Rng;
use glam::{DQuat, DVec3};
use proptest::prelude::*;

/// One ball: position, velocity, spin, radius.
type BallSpec = (DVec3, DVec3, DVec3, f64);

/// A random packing and its contact and bond properties.
#[derive(Clone, Debug)]
struct Packing {
    balls: Vec<BallSpec>,
    friction: f64,
    kratio: f64,
    /// Bond tensile strength and cohesion, Pa (1e30: unbreakable).
    strength: f64,
}

const PITCH: f64 = 3.6e-3;
const BOND_GAP: f64 = 1e-4;

fn vec3(r: f64) -> impl Strategy<Value = DVec3> {
    (-r..r, -r..r, -r..r).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

/// 8-40 balls; `breakable` draws bond strengths that some bonds exceed (ln-uniform from
/// 1e4 to 1e7 Pa: the bonded pairs' loads span that range), else unbreakable bonds.
fn packing(breakable: bool) -> impl Strategy<Value = Packing> {
    let ball = (vec3(1.5e-4), vec3(0.5), vec3(100.0), 1.7e-3..1.9e-3f64);
    let strength = if breakable {
        4.0..7.0f64
    } else {
        30.0..30.0001
    };
    (
        prop::collection::vec(ball, 8..=40),
        0.0..1.0f64,
        0.5..3.0f64,
        strength,
    )
        .prop_map(|(mut balls, friction, kratio, log_s)| {
            for (k, b) in balls.iter_mut().enumerate() {
                let cell = DVec3::new((k % 4) as f64, ((k / 4) % 4) as f64, (k / 16) as f64);
                b.0 += cell * PITCH;
            }
            Packing {
                balls,
                friction,
                kratio,
                strength: 10f64.powf(log_s),
            }
        })
}

/// A unit quaternion from four uniform deviates (normalised; proptest draws them).
fn rotation() -> impl Strategy<Value = DQuat> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)
        .prop_filter("not near zero", |(a, b, c, d)| {
            a * a + b * b + c * c + d * d > 0.1
        })
        .prop_map(|(a, b, c, d)| DQuat::from_xyzw(a, b, c, d).normalize())
}

/// The world of `p` with every vector turned by `q`, at the automatic step `safety`.
/// Bonded pairs are chosen here from the unturned coordinates (gap ≤ `BOND_GAP`), so the
/// turned and unturned worlds hold the same bonds.
fn build(p: &Packing, q: DQuat, safety: f64) -> World {
    let mut w = World::new(Settings {
        timestep: TimeStep::Auto { safety },
        skin: 5e-4,
        ..Settings::default()
    });
    w.materials.push(Material {
        name: "m".into(),
        density: 2500.0,
        friction: p.friction,
        stiffness: Stiffness::EffectiveModulus {
            emod_pa: 1e7,
            kratio: p.kratio,
        },
    });
    w.bond_materials.push(BondMaterial {
        name: "b".into(),
        emod: 1e7,
        kratio: p.kratio,
        radius_multiplier: 0.8,
        tensile_strength: p.strength,
        tensile_strength_sd: 0.0,
        cohesion: p.strength,
        cohesion_sd: 0.0,
        friction_angle_deg: 30.0,
        psc: None,
    });
    for (k, (x, v, s, r)) in p.balls.iter().enumerate() {
        w.balls.push(
            k as u64,
            q * *x,
            q * *v,
            q * *s,
            *r,
            2500.0,
            0,
            Fixity::FREE,
        );
    }
    let mut rng = Rng::new(1);
    for i in 0..p.balls.len() {
        for j in i + 1..p.balls.len() {
            let (a, b) = (&p.balls[i], &p.balls[j]);
            if (a.0 - b.0).length() - a.3 - b.3 <= BOND_GAP {
                w.add_bond(i, j, 0, LinearAtBonding::Keep, &mut rng);
            }
        }
    }
    w.prepare().unwrap();
    w
}

/// The ledger's error per contact onset or release, over the energy scale: below
/// `0.25 (ω Δt)²` (dem09's bound per impact, oracle 1b of the DEM core) with ω Δt ≈ 0.11
/// at safety 0.1 (dem05), a contact's energy being at most the energy scale. While
/// springs act the leapfrog and the ledger's trapezoidal work balance exactly.
const EVENT_ERROR: f64 = 0.25 * 0.11 * 0.11;

/// Steps of the objectivity property, and its tolerance on each compared quantity over
/// that quantity's largest magnitude in the run. Justification: the two initial states
/// differ by the round-off of turning them (≈ ε relative); one leapfrog step maps a
/// perturbation of (x ω, v) by at most 1 + ω Δt + (ω Δt)² with ω Δt ≈ 0.11 at safety
/// 0.1, so after 60 steps it has grown at most 1.12⁶⁰ ≈ 1e3 times, and each step adds a
/// few ε more: ≲ 60 · 4 ε · 1e3 ≈ 5e-11. The tolerance is 1e-9, 20 times that; a frame
/// dependence (a force law using a global axis, a shear not carried with its contact
/// plane) shows at O(1).
const STEPS_TURNED: u64 = 60;
const TURNED_TOL: f64 = 1e-9;

/// The largest of `|Q u_a − u_b| / max |u_a|` over the balls' positions (about the
/// packing's extent), velocities, spins, forces and moments, and over the bonds' normal
/// forces, shear forces, twisting and bending moments.
fn turned_mismatch(a: &World, b: &World, q: DQuat) -> f64 {
    fn vecs(ua: &[DVec3], ub: &[DVec3], q: DQuat, scale: f64) -> f64 {
        let scale = ua.iter().map(|u| u.length()).fold(scale, f64::max);
        ua.iter()
            .zip(ub)
            .map(|(x, y)| (q * *x - *y).length() / scale)
            .fold(0.0, f64::max)
    }
    fn scalars(ua: &[f64], ub: &[f64]) -> f64 {
        let scale = ua.iter().map(|u| u.abs()).fold(f64::MIN_POSITIVE, f64::max);
        ua.iter()
            .zip(ub)
            .map(|(x, y)| (x - y).abs() / scale)
            .fold(0.0, f64::max)
    }
    let (ba, bb) = (&a.balls, &b.balls);
    let fa: Vec<_> = a.bonds.rec.iter().map(|r| r.force).collect();
    let fb: Vec<_> = b.bonds.rec.iter().map(|r| r.force).collect();
    let col = |f: &[backfill_creep::laws::parallel_bond::BondForce], k: usize| -> Vec<DVec3> {
        f.iter().map(|f| if k == 0 { f.fs } else { f.mb }).collect()
    };
    let sc = |f: &[backfill_creep::laws::parallel_bond::BondForce], k: usize| -> Vec<f64> {
        f.iter()
            .map(|f| if k == 0 { f.fn_ } else { f.mt })
            .collect()
    };
    [
        vecs(&ba.pos, &bb.pos, q, 4.0 * PITCH),
        vecs(&ba.vel, &bb.vel, q, f64::MIN_POSITIVE),
        vecs(&ba.spin, &bb.spin, q, f64::MIN_POSITIVE),
        vecs(&ba.force, &bb.force, q, f64::MIN_POSITIVE),
        vecs(&ba.moment, &bb.moment, q, f64::MIN_POSITIVE),
        vecs(&col(&fa, 0), &col(&fb, 0), q, f64::MIN_POSITIVE),
        vecs(&col(&fa, 1), &col(&fb, 1), q, f64::MIN_POSITIVE),
        scalars(&sc(&fa, 0), &sc(&fb, 0)),
        scalars(&sc(&fa, 1), &sc(&fb, 1)),
    ]
    .into_iter()
    .fold(0.0, f64::max)
}

fn mass(w: &World, i: usize) -> f64 {
    w.balls.mass[i] * w.balls.mass_scale[i]
}

/// Linear and angular momentum about the origin, and their magnitude scales
/// `Σ m|v|`, `Σ (|x| m|v| + I|ω|)`.
fn momenta(w: &World) -> (DVec3, DVec3, f64, f64) {
    let b = &w.balls;
    let (mut p, mut l, mut ps, mut ls) = (DVec3::ZERO, DVec3::ZERO, 0.0, 0.0);
    for i in 0..b.len() {
        let (m, inertia) = (mass(w, i), b.inertia[i] * b.mass_scale[i]);
        p += m * b.vel[i];
        l += b.pos[i].cross(m * b.vel[i]) + inertia * b.spin[i];
        ps += m * b.vel[i].length();
        ls += b.pos[i].length() * m * b.vel[i].length() + inertia * b.spin[i].length();
    }
    (p, l, ps, ls)
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 32,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// Invariants 1 and 2 (module doc), with breakable bonds.
    #[test]
    fn forces_balance_and_momenta_are_conserved(p in packing(true)) {
        let mut w = build(&p, DQuat::IDENTITY, 0.3);
        let (p0, l0, _, _) = momenta(&w);
        let (mut p_scale, mut l_scale) = (0.0f64, 0.0f64);
        for _ in 0..200 {
            w.cycle().unwrap();
            let b = &w.balls;
            let fsum: DVec3 = b.force.iter().copied().sum();
            let fscale: f64 = b.force.iter().map(|f| f.length()).sum();
            prop_assert!(fsum.length() <= 1e-12 * fscale, "Σ F = {fsum} of {fscale}");
            let msum: DVec3 = (0..b.len()).map(|i| b.moment[i] + b.pos[i].cross(b.force[i])).sum();
            let mscale: f64 = (0..b.len())
                .map(|i| b.moment[i].length() + b.pos[i].length() * b.force[i].length())
                .sum();
            prop_assert!(msum.length() <= 1e-12 * mscale, "Σ M = {msum} of {mscale}");
            let (pn, ln, ps, ls) = momenta(&w);
            p_scale = p_scale.max(ps);
            l_scale = l_scale.max(ls);
            prop_assert!((pn - p0).length() <= 1e-11 * p_scale,
                "linear momentum drift {} of {p_scale}", (pn - p0).length());
            prop_assert!((ln - l0).length() <= 1e-11 * l_scale,
                "angular momentum drift {} of {l_scale}", (ln - l0).length());
        }
    }

    /// Invariant 3 (module doc), with breakable bonds.
    #[test]
    fn energy_ledger_closes(p in packing(true)) {
        let mut w = build(&p, DQuat::IDENTITY, 0.1);
        let active = |w: &World| -> std::collections::BTreeSet<(u32, u32)> {
            let c = &w.contacts;
            (0..c.len()).filter(|&k| c.rec[k].active).map(|k| (c.a[k], c.b[k])).collect()
        };
        let (mut before, mut events) = (active(&w), 0usize);
        for _ in 0..400 {
            w.cycle().unwrap();
            let now = active(&w);
            events += now.symmetric_difference(&before).count();
            before = now;
        }
        let e = w.energy();
        let bound = EVENT_ERROR * events.max(1) as f64;
        prop_assert!(e.balance_error_relative.abs() <= bound,
            "balance error {:e} > {bound:e} ({events} contact onsets and releases; break \
             release {:e} J, slip {:e} J, E0 {:e} J)",
            e.balance_error_relative, e.bond_break_release, e.slip_dissipation,
            w.ledger.initial_total);
    }

    /// Invariant 5 (module doc), with breakable bonds.
    #[test]
    fn checkpoint_resume_is_bitwise(p in packing(true), n in 1u64..150, m in 1u64..150) {
        let mut straight = build(&p, DQuat::IDENTITY, 0.3);
        straight.run(n + m).unwrap();
        let mut first = build(&p, DQuat::IDENTITY, 0.3);
        first.run(n).unwrap();
        let text = checkpoint::to_string(&first);
        drop(first);
        let mut resumed = checkpoint::from_str(&text, "memory").unwrap();
        resumed.run(m).unwrap();
        prop_assert_eq!(resumed.step, n + m);
        prop_assert!(checkpoint::to_string(&resumed) == checkpoint::to_string(&straight),
            "resumed state differs from the straight run");
        let bits = |w: &World| w.energy().values().map(f64::to_bits);
        prop_assert_eq!(bits(&resumed), bits(&straight));
    }

    /// Invariant 4 (module doc), with unbreakable bonds (a break is a threshold: the
    /// turned run's round-off could cross it where the unturned run does not).
    #[test]
    fn a_rigid_rotation_of_the_initial_state_turns_the_state_after_60_steps(
        p in packing(false),
        q in rotation(),
    ) {
        let mut a = build(&p, DQuat::IDENTITY, 0.1);
        let mut b = build(&p, q, 0.1);
        a.run(STEPS_TURNED).unwrap();
        b.run(STEPS_TURNED).unwrap();
        let worst = turned_mismatch(&a, &b, q);
        prop_assert!(worst < TURNED_TOL, "turned run differs by {worst:e} of its scale");
    }
}
