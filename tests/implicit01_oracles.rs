//! Oracles of the implicit quasi-static solve (issue 28, point 2): bonded pairs, chains,
//! a lattice, a clump held by bonds and a servo platen, each against its closed form
//! (statics of parallel-bond springs, `shared/reference/pfc-psc.md` §1.4, computed here
//! from the inputs) and against the explicit solver cycled to a tight equilibrium.
//!
//! Tolerances:
//! * against a closed form, 1e-5 relative: the closed forms are small-displacement
//!   statics and the solver's laws are incremental with rotating normals, so they differ
//!   at the relative order of the rotations, which the loads keep at or below 1e-6; the
//!   solve's own residual (1e-9) is far below;
//! * against the explicit solver, 1e-7 relative of the displacement: both find an
//!   equilibrium of the same laws, and differ by the explicit residual (cycled to force
//!   ratios of 1e-12, moments left to settle over as many cycles again) and by the path
//!   dependence of the incremental shear update, second order in the rotations (1e-12).

mod bondkit;

use approx::assert_relative_eq;
use backfill_creep::World;
use backfill_creep::dem::equilibrium::{Criterion, EquilibriumTest};
use backfill_creep::dem::implicit::{ImplicitSettings, StaticSolve};
use backfill_creep::dem::world::Load;
use backfill_creep::dem::world::ball::Fixity;
use backfill_creep::dem::world::bond::LinearAtBonding;
use backfill_creep::io::input::scenario;
use backfill_creep::rng::Rng;
use bondkit::{Consts, PairSpec};
use glam::{DQuat, DVec3};

const R: f64 = 1e-3;
const GAP: f64 = 1e-6;

fn spec() -> PairSpec {
    PairSpec {
        r_a: R,
        r_b: R,
        gap: GAP,
        damping: 0.7,
        dt: 2e-7,
        ..PairSpec::default()
    }
}

/// A chain of `n` bonded balls along +x, the first fixed in all six, the others free,
/// with loads `(force, moment)` on the last ball.
fn chain(n: usize, force: DVec3, moment: DVec3) -> (World, Consts) {
    let s = spec();
    let mut w = s.build();
    w.balls.fixity[1] = Fixity::FREE;
    let d = 2.0 * R + GAP;
    for k in 2..n {
        w.balls.push(
            k as u64 + 1,
            DVec3::new(k as f64 * d, 0.0, 0.0),
            DVec3::ZERO,
            DVec3::ZERO,
            R,
            s.density,
            0,
            Fixity::FREE,
        );
        assert!(w.add_bond(k - 1, k, 0, LinearAtBonding::Keep, &mut Rng::new(1)));
    }
    w.bonds.sort();
    w.loads.push(Load {
        ball: (n - 1) as u32,
        force,
        moment,
        start: 0.0,
        ramp: 0.0,
    });
    (w, s.consts())
}

fn implicit(w: &mut World) -> StaticSolve {
    let s = w.solve_static(&ImplicitSettings::default()).unwrap();
    assert_eq!(s.fallback, None, "{s:?}");
    assert!(s.ratios.iter().all(|&r| r <= 1e-9), "{s:?}");
    assert!(s.iterations > 0, "{s:?}");
    s
}

/// The explicit solver cycled to force ratios of 1e-12, then at least 200 000 cycles
/// more for the moments, which the force ratios do not see (under a pure moment they are
/// 0/0 and pass at once). The slowest mode here, a twist, has a period of about 40
/// cycles, and local damping 0.7 removes a fixed fraction of its error per period.
fn explicit(w: &mut World) {
    let t = EquilibriumTest {
        criterion: Criterion::Both,
        average_limit: 1e-12,
        maximum_limit: 1e-12,
        min_steps: 100,
        interval: 100,
        max_steps: 200_000,
        settle_after_crack: 0,
    };
    let e = w.equilibrate_by(&t).unwrap();
    w.run(e.cycles.max(200_000)).unwrap();
}

/// The displacement scale of a state: the largest ball displacement.
fn scale(w: &World) -> f64 {
    w.balls.disp.iter().map(|d| d.length()).fold(0.0, f64::max)
}

/// A bound on the rotations of a state: the sum over bonds of their bending and twist
/// angles `|M̄_b|/(k̄_n Ī) + |M̄_t|/(k̄_s J̄)` (a ball's rotation is at most the sum along
/// its path to the fixed ball).
fn rotation_bound(w: &World) -> f64 {
    w.bonds
        .rec
        .iter()
        .map(|r| {
            let (i, j) = (
                std::f64::consts::PI * r.radius.powi(4) / 4.0,
                std::f64::consts::PI * r.radius.powi(4) / 2.0,
            );
            r.force.mb.length() / (r.kn * i) + r.force.mt.abs() / (r.ks * j)
        })
        .sum()
}

/// The implicit state `a` against the explicit state `b`: positions within `tol` of the
/// displacement scale, bond forces within `tol` of the largest. The incremental laws
/// turn their stored shear with the normals, so two paths to one equilibrium differ at
/// first order in the rotations relative to the displacement: `tol` is 1e-7 plus ten
/// times [`rotation_bound`].
fn assert_same_state(a: &World, b: &World) {
    let tol = 1e-7 + 10.0 * rotation_bound(a);
    eprintln!("tolerance {tol:e}");
    let s = scale(a).max(scale(b));
    for i in 0..a.balls.len() {
        let d = (a.balls.pos[i] - b.balls.pos[i]).length();
        assert!(d <= tol * s, "ball {i}: {d:e} m apart, scale {s:e} m");
    }
    // Moments enter as the force couples they make over R.
    let size = |f: &backfill_creep::laws::parallel_bond::BondForce| {
        f.fn_.abs() + f.fs.length() + (f.mt.abs() + f.mb.length()) / R
    };
    let fs = a
        .bonds
        .rec
        .iter()
        .map(|r| size(&r.force))
        .fold(0.0, f64::max);
    for (ra, rb) in a.bonds.rec.iter().zip(&b.bonds.rec) {
        let d = backfill_creep::laws::parallel_bond::BondForce {
            fn_: ra.force.fn_ - rb.force.fn_,
            fs: ra.force.fs - rb.force.fs,
            mt: ra.force.mt - rb.force.mt,
            mb: ra.force.mb - rb.force.mb,
        };
        let df = size(&d);
        assert!(df <= tol * fs, "bond force {df:e} apart, scale {fs:e}");
    }
}

/// A bonded pair under each of the four loads: axial, shear, twist and bending, against
/// the closed forms (derived in the module doc of the test, with `L = R + gap/2` the
/// lever from the contact point to the free ball's centre).
#[test]
fn bonded_pair_under_each_load_matches_its_closed_form() {
    let l = R + 0.5 * GAP;
    let (_, c) = chain(2, DVec3::ZERO, DVec3::ZERO);
    let (kna, ksa, kni, ksj) = (c.kn * c.a, c.ks * c.a, c.kn * c.i, c.ks * c.j);
    // Loads sized for displacements of about 1e-9 m (1e-6 of R).
    let f = 1e-9 * kna;
    let p = 1e-9 * ksa;
    let t = 1e-6 * ksj;
    let m = 1e-6 * kni;
    type Expect = Box<dyn Fn(&World)>;
    let cases: Vec<(&str, DVec3, DVec3, Expect)> = vec![
        (
            "axial",
            DVec3::new(f, 0.0, 0.0),
            DVec3::ZERO,
            Box::new(move |w: &World| {
                assert_relative_eq!(w.balls.disp[1].x, f / kna, max_relative = 1e-5);
                assert_relative_eq!(w.bonds.rec[0].force.fn_, -f, max_relative = 1e-5);
            }),
        ),
        (
            "shear",
            DVec3::new(0.0, p, 0.0),
            DVec3::ZERO,
            Box::new(move |w: &World| {
                let uy = p / ksa + l * l * p / kni;
                assert_relative_eq!(w.balls.disp[1].y, uy, max_relative = 1e-5);
                assert_relative_eq!(w.bonds.rec[0].force.fs.y, -p, max_relative = 1e-5);
                assert_relative_eq!(w.bonds.rec[0].force.mb.z, -l * p, max_relative = 1e-5);
            }),
        ),
        (
            "twist",
            DVec3::ZERO,
            DVec3::new(t, 0.0, 0.0),
            Box::new(move |w: &World| {
                assert_relative_eq!(w.bonds.rec[0].force.mt, -t, max_relative = 1e-5);
                assert!(w.balls.disp[1].length() <= 1e-5 * t / ksj * R);
            }),
        ),
        (
            "bending",
            DVec3::ZERO,
            DVec3::new(0.0, m, 0.0),
            Box::new(move |w: &World| {
                assert_relative_eq!(w.balls.disp[1].z, -l * m / kni, max_relative = 1e-5);
                assert_relative_eq!(w.bonds.rec[0].force.mb.y, -m, max_relative = 1e-5);
            }),
        ),
    ];
    for (_name, force, moment, expect) in cases {
        let (mut w, _) = chain(2, force, moment);
        implicit(&mut w);
        expect(&w);
        let mut e = chain(2, force, moment).0;
        explicit(&mut e);
        assert_same_state(&w, &e);
    }
}

/// A chain of five: under an axial load each bond stretches by F/(k̄_n Ā), so ball k moves
/// k F/(k̄_n Ā); under a twist each bond twists by T/(k̄_s J̄). A shear load (a discrete
/// cantilever) against the explicit solver.
#[test]
fn bonded_chain_in_tension_twist_and_bending() {
    let (_, c) = chain(2, DVec3::ZERO, DVec3::ZERO);
    let (kna, ksj) = (c.kn * c.a, c.ks * c.j);
    let f = 1e-9 * kna;
    let (mut w, _) = chain(5, DVec3::new(f, 0.0, 0.0), DVec3::ZERO);
    implicit(&mut w);
    for k in 1..5 {
        assert_relative_eq!(w.balls.disp[k].x, k as f64 * f / kna, max_relative = 1e-5);
    }
    let t = 1e-6 * ksj;
    let (mut w, _) = chain(5, DVec3::ZERO, DVec3::new(t, 0.0, 0.0));
    implicit(&mut w);
    for rec in &w.bonds.rec {
        assert_relative_eq!(rec.force.mt, -t, max_relative = 1e-5);
    }
    let p = 1e-9 * c.ks * c.a;
    let (mut w, _) = chain(5, DVec3::new(0.0, 0.0, p), DVec3::ZERO);
    implicit(&mut w);
    let (mut e, _) = chain(5, DVec3::new(0.0, 0.0, p), DVec3::ZERO);
    explicit(&mut e);
    assert_same_state(&w, &e);
}

/// A simple cubic lattice, 3 × 3 balls in plan and 4 layers, the bottom layer fixed, each
/// top ball pulled up by F: the vertical bonds are four springs in series per column and
/// the horizontal ones carry nothing (a central-force cubic lattice has no Poisson
/// effect), so `u_top = 3 F/(k̄_n Ā)` and the modulus is `E = k̄_n Ā / a`, `a` the spacing.
#[test]
fn bonded_lattice_modulus_matches_its_closed_form() {
    let s = spec();
    let mut w = s.build();
    w.bonds = Default::default();
    w.contacts = Default::default();
    w.balls = Default::default();
    let a = 2.0 * R + GAP;
    let idx = |x: usize, y: usize, z: usize| (z * 9 + y * 3 + x) as u32;
    for z in 0..4 {
        for y in 0..3 {
            for x in 0..3 {
                let fix = if z == 0 {
                    Fixity(0b11_1111)
                } else {
                    Fixity::FREE
                };
                w.balls.push(
                    idx(x, y, z) as u64 + 1,
                    DVec3::new(x as f64, y as f64, z as f64) * a,
                    DVec3::ZERO,
                    DVec3::ZERO,
                    R,
                    s.density,
                    0,
                    fix,
                );
            }
        }
    }
    let mut rng = Rng::new(1);
    for z in 0..4 {
        for y in 0..3 {
            for x in 0..3 {
                let i = idx(x, y, z) as usize;
                for (dx, dy, dz) in [(1, 0, 0), (0, 1, 0), (0, 0, 1)] {
                    let (x2, y2, z2) = (x + dx, y + dy, z + dz);
                    if x2 < 3 && y2 < 3 && z2 < 4 {
                        let j = idx(x2, y2, z2) as usize;
                        assert!(w.add_bond(i, j, 0, LinearAtBonding::Keep, &mut rng));
                    }
                }
            }
        }
    }
    w.bonds.sort();
    let c = s.consts();
    let kna = c.kn * c.a;
    let f = 1e-9 * kna;
    for k in 27..36 {
        w.loads.push(Load {
            ball: k,
            force: DVec3::new(0.0, 0.0, f),
            moment: DVec3::ZERO,
            start: 0.0,
            ramp: 0.0,
        });
    }
    implicit(&mut w);
    for k in 27..36 {
        assert_relative_eq!(w.balls.disp[k].z, 3.0 * f / kna, max_relative = 1e-5);
        assert!(w.balls.disp[k].truncate().length() <= 1e-5 * 3.0 * f / kna);
    }
    let strain = w.balls.disp[31].z / (3.0 * a);
    let modulus = (f / (a * a)) / strain;
    assert_relative_eq!(modulus, kna / a, max_relative = 1e-5);
}

/// A rigid clump of two pebbles (centres at z = ±1.5R), each bonded along x to a fixed
/// ball. Equal loads F on both pebbles: the two bonds in parallel, translation
/// `F/(k̄_n Ā)` and no rotation. A load on one pebble only: against the explicit solver.
#[test]
fn clump_held_by_two_bonds() {
    let build = |loads: &[(u32, f64)]| -> (World, Consts) {
        let s = spec();
        let mut w = s.build();
        w.bonds = Default::default();
        w.contacts = Default::default();
        w.balls = Default::default();
        let d = 2.0 * R + GAP;
        let zs = [-1.5 * R, 1.5 * R];
        for (k, z) in zs.iter().enumerate() {
            w.balls.push(
                k as u64 + 1,
                DVec3::new(-d, 0.0, *z),
                DVec3::ZERO,
                DVec3::ZERO,
                R,
                s.density,
                0,
                Fixity(0b11_1111),
            );
        }
        for (k, z) in zs.iter().enumerate() {
            w.balls.push(
                k as u64 + 3,
                DVec3::new(0.0, 0.0, *z),
                DVec3::ZERO,
                DVec3::ZERO,
                R,
                s.density,
                0,
                Fixity::FREE,
            );
        }
        let m = w.balls.mass[2];
        let inertia = 0.4 * m * R * R;
        let moments = DVec3::new(
            2.0 * (inertia + m * (1.5 * R).powi(2)),
            2.0 * (inertia + m * (1.5 * R).powi(2)),
            2.0 * inertia,
        );
        w.add_clump(
            10,
            vec![2, 3],
            2.0 * m,
            DVec3::ZERO,
            moments,
            DQuat::IDENTITY,
        );
        let mut rng = Rng::new(1);
        assert!(w.add_bond(0, 2, 0, LinearAtBonding::Keep, &mut rng));
        assert!(w.add_bond(1, 3, 0, LinearAtBonding::Keep, &mut rng));
        w.bonds.sort();
        for &(ball, fx) in loads {
            w.loads.push(Load {
                ball,
                force: DVec3::new(fx, 0.0, 0.0),
                moment: DVec3::ZERO,
                start: 0.0,
                ramp: 0.0,
            });
        }
        (w, s.consts())
    };
    let (_, c) = build(&[]);
    let kna = c.kn * c.a;
    let f = 1e-9 * kna;
    let (mut w, _) = build(&[(2, f), (3, f)]);
    implicit(&mut w);
    assert_relative_eq!(w.clumps[0].disp.x, f / kna, max_relative = 1e-5);
    let angle = w.clumps[0].orient.angle_between(DQuat::IDENTITY);
    assert!(angle <= 1e-5 * f / kna / R, "rotated by {angle:e} rad");
    let (mut w, _) = build(&[(3, f)]);
    implicit(&mut w);
    let (mut e, _) = build(&[(3, f)]);
    explicit(&mut e);
    assert_same_state(&w, &e);
    let de = (w.clumps[0].disp - e.clumps[0].disp).length();
    let tol = 1e-7 + 10.0 * rotation_bound(&w);
    assert!(de <= tol * w.clumps[0].disp.length(), "{de:e}");
}

/// The servo platen on a column of three balls (the scenario of servo01): the explicit
/// cycle brings the column to equilibrium under 50 N, the target is raised to 80 N, and
/// the implicit solve puts the servo wall's and the bottom wall's compression at the
/// target (statics of the column) and every overlap at F/k_n, to the solve's tolerance;
/// the solve leaves the energy ledger's balance where it was (to 1e-9 of the energy:
/// its work is the trapezoid, exact for linear springs).
#[test]
fn servo_platen_force_balance() {
    let mut s = scenario::parse(SERVO, "servo.toml").unwrap();
    let w = &mut s.world;
    w.run(3000).unwrap();
    let target = 80.0;
    w.servos[0].target_force = target;
    let before = w.energy();
    let ratio = w.equilibrium_ratio();
    let solve = implicit(w);
    let (top, bottom) = (w.wall_compression(1), w.wall_compression(0));
    assert_relative_eq!(top, target, max_relative = 1e-9);
    assert_relative_eq!(bottom, target, max_relative = 1e-9);
    let kn = 1.0e6; // two 2e6 N/m springs in series
    for k in 0..2 {
        let overlap = 0.01 - (w.balls.pos[k + 1] - w.balls.pos[k]).length();
        assert_relative_eq!(overlap, target / kn, max_relative = 1e-9);
    }
    let e = w.energy();
    eprintln!(
        "ratio before {ratio:e}: {solve:?}; balance before {:e} J, after {:e} J",
        before.balance_error, e.balance_error
    );
    let change = (e.balance_error - before.balance_error).abs();
    assert!(
        change <= 1e-9 * e.total.abs(),
        "the solve moved the ledger's balance by {change:e} J"
    );
}

/// The column of servo01 (its scenario file).
const SERVO: &str = include_str!("../examples/servo_column.toml");
