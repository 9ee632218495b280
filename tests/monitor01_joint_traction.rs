//! The joint-plane measures of issue 29 point 5 (`monitor::joint_crossing`,
//! `monitor::plane_area_in_cylinder`, the history's joint normal and shear stress).
//!
//! Oracles:
//! * the plane's area in the cylinder against a quadrature of its in-plane region
//!   (`|u cos θ| ≤ H/2`, `u² sin²θ + v² ≤ R²`, u up-dip and v along strike), which does
//!   not use the chord formula; tolerance 1e-6 relative (the midpoint rule's error with
//!   2·10⁵ strips, square-root end behaviour included, is below 1e-7);
//! * on a loaded test-resolution Type-I specimen brought to a static state (servo platen
//!   at 5 MPa, cycled to 1e-4, then the implicit solve to a ratio of 1e-9), Newton's third
//!   law for the balls above the plane as one free body: the force the lower side exerts
//!   through the crossing pairs equals minus the platen forces on the upper side's balls
//!   (summed from the wall contacts, which `joint_crossing` does not read). Tolerance
//!   1e-6 of the platen force: the static state's unbalanced force ratio is 1e-9 of the
//!   mean contact force per ball, summed over ~2 000 balls with signs that mostly cancel;
//! * the same state against the uniaxial closed form `σ_n = σ sin²θ`,
//!   `τ = σ sin θ cos θ` (θ from the axis, σ the top platen's force over πR²): the joint
//!   at 45° leaves the specimen through its lateral surface only, so the crossing force
//!   is the top platen's, and the closed form holds up to the platen's tangential force,
//!   which the test asserts is nil (the platens here carry no shear), so the tolerance
//!   is the free body's, 1e-6 of σ.

mod measured;

use backfill_creep::World;
use backfill_creep::dem::equilibrium::{Criterion, EquilibriumTest};
use backfill_creep::dem::implicit::ImplicitSettings;
use backfill_creep::dem::world::ball::NO_ROCK;
use backfill_creep::dem::world::servo::Servo;
use backfill_creep::monitor::{joint_crossing, plane_area_in_cylinder};
use backfill_creep::procedure::creep::monitoring::specimen_joint;
use backfill_creep::specimen::genesis::{self, TOP};
use backfill_creep::specimen::spec::{Resolution, SpecimenSpec, SpecimenType};
use glam::DVec3;
use std::f64::consts::PI;

fn quadrature_area(r: f64, h: f64, theta: f64) -> f64 {
    let (s, c) = (theta.sin(), theta.cos());
    let umax = if s > 0.0 { r / s } else { f64::INFINITY };
    let umax = umax.min(if c > 0.0 { 0.5 * h / c } else { f64::INFINITY });
    let n = 200_000;
    let du = 2.0 * umax / n as f64;
    (0..n)
        .map(|k| {
            let u = -umax + (k as f64 + 0.5) * du;
            2.0 * (r * r - u * u * s * s).max(0.0).sqrt() * du
        })
        .sum()
}

#[test]
fn plane_area_matches_quadrature_at_every_angle() {
    let (r, h) = (0.0375, 0.15);
    let mut worst: f64 = 0.0;
    for deg in [
        0.0, 5.0, 10.0, 20.0, 26.0, 27.0, 30.0, 45.0, 60.0, 70.0, 80.0, 89.0, 90.0,
    ] {
        let th = f64::to_radians(deg);
        let a = plane_area_in_cylinder(r, h, th);
        let q = quadrature_area(r, h, th);
        let e = (a - q).abs() / q;
        worst = worst.max(e);
        assert!(e <= 1e-6, "{deg} deg: {a} against quadrature {q} ({e:e})");
    }
    measured::record("monitor01.area_error", worst);
    // The two limits in closed form.
    assert!((plane_area_in_cylinder(r, h, 0.0) - 2.0 * r * h).abs() <= 1e-15);
    assert!((plane_area_in_cylinder(r, h, PI / 2.0) - PI * r * r).abs() <= 1e-15);
    eprintln!("largest relative difference {worst:e}");
}

fn test(avg: f64, max: f64, cap: u64) -> EquilibriumTest {
    EquilibriumTest::cycled(Criterion::Both, avg, max, cap)
}

#[test]
fn crossing_force_balances_the_platens_and_matches_the_uniaxial_closed_form() {
    let s = genesis::build(&SpecimenSpec::preset(SpecimenType::I, Resolution::Test)).unwrap();
    let mut w: World = s.world.clone();
    w.settings.damping = 0.7;
    for wall in &mut w.walls {
        wall.velocity = DVec3::ZERO;
    }
    let area = PI * s.spec.radius_m.powi(2);
    let sigma = 5.0e6;
    w.servos.clear();
    w.servos.push(Servo::new(TOP as u32, sigma * area, 0.05));
    w.prepare().unwrap();
    assert!(
        w.equilibrate_by(&test(1e-4, 1e-2, 400_000))
            .unwrap()
            .reached
    );
    let solve = w.solve_static(&ImplicitSettings::default()).unwrap();
    assert_eq!(solve.fallback, None, "{solve:?}");

    // Sides as the monitor gives them: a rock's balls its side, a cement ball its
    // centre's in the specimen's reference state.
    let joint = specimen_joint(&s);
    let mut side_of_rock =
        vec![0i8; 1 + s.layout.rocks.iter().map(|r| r.id).max().unwrap_or(0) as usize];
    for r in &s.layout.rocks {
        side_of_rock[r.id as usize] = r.side;
    }
    let side: Vec<i8> = (0..w.balls.len())
        .map(|i| {
            let rk = w.balls.rock[i];
            if rk != NO_ROCK && side_of_rock[rk as usize] != 0 {
                side_of_rock[rk as usize]
            } else if joint.signed_distance(s.world.balls.pos[i]) >= 0.0 {
                1
            } else {
                -1
            }
        })
        .collect();
    let cross = joint_crossing(&w, &side);

    // External forces on the upper side: the walls' (a wall contact's normal points
    // from the wall to its ball, and `f_n n + f_s` is the force on the ball) and gravity.
    let wc = &w.wall_contacts;
    let mut external = DVec3::ZERO;
    for k in 0..wc.len() {
        let r = &wc.rec[k];
        if r.active && side[wc.a[k] as usize] == 1 {
            external += r.normal * r.fn_ + r.fs;
        }
    }
    for (&sd, &m) in side.iter().zip(&w.balls.mass) {
        if sd == 1 {
            external += m * w.settings.gravity;
        }
    }
    let platen = w.walls[TOP].normal_force;
    let imbalance = (cross.force + external).length() / platen;
    eprintln!(
        "crossing pairs {}, rock contacts across {}, crossing force {:?} N, external on the upper side {:?} N, imbalance {imbalance:e} of the platen force",
        cross.pairs, cross.rock_contacts, cross.force, external
    );
    assert!(
        cross.pairs > 100,
        "the plane is crossed by {} pairs",
        cross.pairs
    );
    assert!(
        imbalance <= 1e-6,
        "free body out of balance by {imbalance:e}"
    );

    let th = joint.measured_angle_from_axis();
    let a = plane_area_in_cylinder(s.spec.radius_m, s.spec.height_m, th);
    let e_u = joint.dip_direction();
    let sn = cross.force.dot(joint.normal) / a;
    let tau = cross.force.dot(e_u) / a;
    let sigma_top = platen / area;
    let (sn0, tau0) = (
        sigma_top * th.sin().powi(2),
        sigma_top * th.sin() * th.cos(),
    );
    eprintln!(
        "theta {:.2} deg: sigma_n {sn:e} Pa against {sn0:e}, tau {tau:e} Pa against {tau0:e} (platen stress {sigma_top:e})",
        th.to_degrees()
    );
    let tangential = (external - external.dot(DVec3::Z) * DVec3::Z).length();
    assert!(tangential <= 1e-9 * platen, "platen shear {tangential} N");
    assert!(
        (sn - sn0).abs() <= 1e-6 * sigma_top,
        "sigma_n {sn} against {sn0}"
    );
    assert!(
        (tau - tau0).abs() <= 1e-6 * sigma_top,
        "tau {tau} against {tau0}"
    );
    measured::record("monitor01.free_body_imbalance", imbalance);
    measured::record("monitor01.sigma_n_error", (sn - sn0).abs() / sigma_top);
    measured::record("monitor01.crossing_pairs", cross.pairs as f64);
}
