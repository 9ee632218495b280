//! Oracle 1: head-on collision of two equal balls with the linear model, no damping.
//!
//! Closed form: with reduced mass m* = m/2 and contact stiffness k_n, the overlap is a
//! half sine of angular frequency ω = sqrt(k_n/m*), so the contact lasts
//! `t_c = π sqrt(m*/k_n)` and the balls leave with their approach speed (restitution 1).
//!
//! The contact duration is measured between the zero crossings of the overlap,
//! linearly interpolated between steps (the interpolation error near a zero of a sine is
//! O(dt³)). Leapfrog's phase error makes the measured duration err by O((ω dt)²), so the
//! test checks the error at two steps and that halving the step cuts it by about 4.
//! The restitution is 1 within C (ω dt)² with C = 1: the only deviation comes from the
//! steps in which the contact starts and ends (the modified energy of the leapfrog is
//! conserved exactly while the spring acts).

mod common;
mod measured;
use approx::assert_abs_diff_eq;
use backfill_creep::World;

struct Impact {
    duration: f64,
    restitution: f64,
    omega: f64,
}

fn collide(dt: f64) -> Impact {
    let mut s = common::example_with("collision.toml", "dt_s = 1e-5", &format!("dt_s = {dt}"));
    let w: &mut World = &mut s.world;
    w.prepare().unwrap();
    let m = w.balls.mass[0];
    let kn = 1.0e5 * 1.0e5 / 2.0e5; // two ball springs of 1e5 N/m in series
    let omega = (kn / (m / 2.0)).sqrt();
    let overlap = |w: &World| 0.02 - (w.balls.pos[1] - w.balls.pos[0]).length();
    let v_in = (w.balls.vel[1] - w.balls.vel[0]).x;
    let (mut t_on, mut t_off) = (None, None);
    let (mut prev_t, mut prev_o) = (w.time, overlap(w));
    while t_off.is_none() {
        w.cycle().unwrap();
        let o = overlap(w);
        if prev_o <= 0.0 && o > 0.0 {
            t_on = Some(prev_t + (w.time - prev_t) * (-prev_o) / (o - prev_o));
        }
        if prev_o > 0.0 && o <= 0.0 {
            t_off = Some(prev_t + (w.time - prev_t) * prev_o / (prev_o - o));
        }
        prev_t = w.time;
        prev_o = o;
        assert!(w.step < 10_000_000, "no separation");
    }
    w.run(5).unwrap();
    let v_out = (w.balls.vel[1] - w.balls.vel[0]).x;
    Impact {
        duration: t_off.unwrap() - t_on.unwrap(),
        restitution: -v_out / v_in,
        omega,
    }
}

#[test]
fn contact_duration_and_restitution() {
    let dt = 1e-5;
    let a = collide(dt);
    let b = collide(dt / 2.0);
    let tc = std::f64::consts::PI / a.omega;
    let (ea, eb) = ((a.duration - tc) / tc, (b.duration - tc) / tc);
    let wdt = a.omega * dt;
    eprintln!(
        "omega dt = {wdt:.4}: duration error {ea:.3e} (dt), {eb:.3e} (dt/2), ratio {:.2}; \
         restitution - 1 = {:.3e}, {:.3e}",
        ea / eb,
        a.restitution - 1.0,
        b.restitution - 1.0
    );
    // Leapfrog phase error is (ω dt)²/24 relative: allow twice that.
    assert!(ea.abs() < wdt * wdt / 12.0, "duration error {ea}");
    let ratio = ea / eb;
    measured::record("dem01_collision.duration_err", ea);
    measured::record("dem01_collision.duration_err_half", eb);
    measured::record("dem01_collision.duration_ratio", ratio);
    measured::record("dem01_collision.restitution_err", a.restitution - 1.0);
    measured::record(
        "dem01_collision.restitution_per_wdt2",
        (a.restitution - 1.0) / (wdt * wdt),
    );
    measured::record("dem01_collision.restitution_err_half", b.restitution - 1.0);
    assert!((3.0..5.0).contains(&ratio), "error ratio {ratio} is not ~4");
    assert_abs_diff_eq!(a.restitution, 1.0, epsilon = wdt * wdt);
    assert_abs_diff_eq!(b.restitution, 1.0, epsilon = (wdt / 2.0).powi(2));
}
