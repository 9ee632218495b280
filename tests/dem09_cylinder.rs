//! The cylindrical vessel wall (`src/world/wall.rs`): contact with its inner surface is
//! computed analytically.
//!
//! 1. A ball pushed outward by a radial load comes to rest with overlap `F / k_n`,
//!    normal pointing to the axis, and the wall's normal force equal to `F` (damped
//!    static equilibrium: 1e-9 relative, as the plane-wall oracle 2).
//! 2. An undamped frictionless ball bouncing around inside the cylinder along a chord
//!    keeps its energy (elastic wall; the leapfrog's onset/release error per impact is
//!    below `0.25 (ω Δt)²` of the energy, oracle 1b of the DEM core, so the bound is
//!    that times the impact count, at ω Δt = 0.02) and its axial velocity exactly, and never leaves the vessel.
//! 3. A cylinder opening at a constant radial velocity books its work in the ledger
//!    (the balance closes to 1e-6 of the work).

mod measured;
use approx::assert_abs_diff_eq;
use backfill_creep::dem::world::ball::Fixity;
use backfill_creep::dem::world::material::{Material, Stiffness};
use backfill_creep::dem::world::wall::{Wall, WallShape};
use backfill_creep::dem::world::{Load, Settings, TimeStep, World};
use glam::DVec3;

const KN: f64 = 1e5;
/// The vessel: axis through `CENTRE` along `AXIS` (normalised by the wall), radius `RADIUS`.
const CENTRE: DVec3 = DVec3::new(0.1, -0.2, 0.0);
const AXIS: DVec3 = DVec3::new(1.0, 1.0, 2.0);
const RADIUS: f64 = 0.05;

/// The test's own overlap of a ball of radius `r` centred at `x` with the inside of the
/// vessel: the distance of the centre from the axis is `rho = |d − (d·â)â|`
/// (`d = x − CENTRE`, `â = AXIS/|AXIS|`), the centre lies `RADIUS − rho` inside the
/// surface, so the overlap is `r − (RADIUS − rho)`.
fn overlap_inside(x: DVec3, r: f64) -> f64 {
    let a = AXIS.normalize();
    let d = x - CENTRE;
    let rho = (d - a * d.dot(a)).length();
    r - (RADIUS - rho)
}

fn world(damping: f64, dt: Option<f64>) -> World {
    let mut w = World::new(Settings {
        timestep: dt.map_or(TimeStep::Auto { safety: 0.1 }, TimeStep::Fixed),
        damping,
        ..Settings::default()
    });
    for name in ["ball", "wall"] {
        w.materials.push(Material {
            name: name.into(),
            density: 2000.0,
            friction: 0.0,
            stiffness: Stiffness::Direct {
                kn_n_m: 2.0 * KN,
                ks_n_m: 2.0 * KN,
            },
        });
    }
    w.walls.push(Wall::cylinder(1, CENTRE, AXIS, RADIUS, 1));
    w
}

#[test]
fn radial_load_gives_overlap_f_over_kn() {
    let mut w = world(0.7, None);
    let axis = AXIS.normalize();
    let out = axis.any_orthonormal_vector();
    let r = 0.004;
    let x = CENTRE + axis * 0.03 + out * (RADIUS - r - 1e-4);
    w.balls
        .push(1, x, DVec3::ZERO, DVec3::ZERO, r, 2000.0, 0, Fixity::FREE);
    let f = 2.0;
    w.loads.push(Load {
        ball: 0,
        force: out * f,
        moment: DVec3::ZERO,
        start: 0.0,
        ramp: 0.0,
    });
    w.prepare().unwrap();
    w.run(40_000).unwrap();
    // The overlap from the ball's position and the vessel's radius (not from the wall's
    // own geometry), so a wrong cylinder geometry in the library would show here.
    let overlap = overlap_inside(w.balls.pos[0], r);
    let (n, _) = w.walls[0].geometry(w.balls.pos[0]);
    let e_o = (overlap - f / KN).abs() / (f / KN);
    let e_f = (w.walls[0].normal_force - f).abs() / f;
    eprintln!("overlap error {e_o:.3e}, normal force error {e_f:.3e}");
    measured::record("dem09_cylinder.static", e_o.max(e_f));
    assert!(e_o < 1e-9 && e_f < 1e-9);
    assert!((n + out).length() < 1e-9, "normal must point to the axis");
}

#[test]
fn ball_bouncing_inside_keeps_its_energy() {
    // ω Δt = 0.02 with ω = sqrt(k_n / m).
    let m = 2000.0 * 4.0 / 3.0 * std::f64::consts::PI * 0.004f64.powi(3);
    let mut w = world(0.0, Some(0.02 / (KN / m).sqrt()));
    let axis = w.walls[0].normal;
    let e1 = axis.any_orthonormal_vector();
    let e2 = axis.cross(e1);
    let r = 0.004;
    let v = e1 * 7.0 + e2 * 3.0 + axis * 1.0;
    w.balls.push(
        1,
        DVec3::new(0.1, -0.2, 0.0),
        v,
        DVec3::ZERO,
        r,
        2000.0,
        0,
        Fixity::FREE,
    );
    w.prepare().unwrap();
    let e0 = w.energy().total;
    let mut max_err = 0.0f64;
    let mut max_rho = 0.0f64;
    let mut contacts = 0;
    let mut was = false;
    for _ in 0..200_000 {
        w.cycle().unwrap();
        max_err = max_err.max((w.energy().total - e0).abs() / e0);
        let (_, h) = w.walls[0].geometry(w.balls.pos[0]);
        max_rho = max_rho.max(0.05 - h);
        let now = h < r;
        if now && !was {
            contacts += 1;
        }
        was = now;
    }
    let va = w.balls.vel[0].dot(axis);
    eprintln!("{contacts} impacts, energy error {max_err:.3e}, max radial position {max_rho:.5}");
    measured::record("dem09_cylinder.bounce_energy", max_err);
    measured::record("dem09_cylinder.impacts", contacts as f64);
    measured::record(
        "dem09_cylinder.bound",
        0.25 * 0.02f64.powi(2) * contacts as f64,
    );
    assert!(contacts > 10, "only {contacts} impacts");
    let bound = 0.25 * 0.02f64.powi(2) * contacts as f64;
    assert!(max_err < bound, "energy error {max_err:e} > {bound:e}");
    assert_abs_diff_eq!(va, v.dot(axis), epsilon = 1e-12); // the axial velocity must not change
    assert!(max_rho < 0.05, "ball centre left the vessel");
}

#[test]
fn opening_cylinder_books_its_work() {
    let mut w = world(0.3, None);
    let axis = w.walls[0].normal;
    let out = axis.any_orthonormal_vector();
    let r = 0.004;
    let x = DVec3::new(0.1, -0.2, 0.0) + out * (0.05 - r);
    w.balls
        .push(1, x, DVec3::ZERO, DVec3::ZERO, r, 2000.0, 0, Fixity::FREE);
    w.loads.push(Load {
        ball: 0,
        force: out * 2.0,
        moment: DVec3::ZERO,
        start: 0.0,
        ramp: 0.0,
    });
    w.prepare().unwrap();
    w.run(5_000).unwrap();
    if let WallShape::Cylinder {
        radial_velocity, ..
    } = &mut w.walls[0].shape
    {
        *radial_velocity = 0.01;
    }
    w.run(20_000).unwrap();
    let e = w.energy();
    let work = e.work_walls.abs() + e.work_loads.abs();
    eprintln!(
        "wall work {:.4e}, load work {:.4e}, balance error {:.3e}",
        e.work_walls,
        e.work_loads,
        e.balance_error / work
    );
    measured::record("dem09_cylinder.opening", (e.balance_error / work).abs());
    assert!(
        e.work_walls < 0.0,
        "an opening wall takes energy from the ball"
    );
    assert!(
        e.balance_error.abs() < 1e-6 * work,
        "balance {:e}",
        e.balance_error
    );
}
