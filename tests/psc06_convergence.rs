//! PSC oracle 6: convergence on a small bonded specimen under constant load.
//!
//! A column of 2 × 2 × 6 balls (radii and positions jittered, seeded), every touching
//! pair bonded with strengths scattered by 10 % (seeded), the bottom layer fixed and the
//! top layer pulled by a constant total force (direct-tension creep). Under stress
//! corrosion bonds weaken, break one by one and the column fails. With the
//! accuracy-controlled step, halving its bound and tightening the equilibrium limit
//! ten-fold must change the time to failure by less than 5 %: the failure time is then a
//! property of the model, not of the numerics. The same specimen is also run with
//! density scaling, which must not change it by more than 5 % either (only equilibria
//! matter between corrosion steps).

mod measured;
use backfill_creep::World;
use backfill_creep::dem::corrosion::{PscEnd, PscSettings, StepControl, run_psc};
use backfill_creep::dem::world::Load;
use backfill_creep::dem::world::ball::Fixity;
use backfill_creep::dem::world::bond::{BondInstall, LinearAtBonding};
use backfill_creep::rng::Rng;
use glam::DVec3;
use psckit::R;

mod psckit;

fn column() -> World {
    let mut w = psckit::world(psckit::bond_material(6.0e6, 5.45e6, (0.6e6, 0.5e6)));
    let mut rng = Rng::new(11);
    let mut id = 1;
    let mut top = Vec::new();
    for iz in 0..6 {
        for iy in 0..2 {
            for ix in 0..2 {
                let x = DVec3::new(ix as f64, iy as f64, iz as f64) * (1.98 * R)
                    + DVec3::new(
                        rng.uniform_in(-0.01, 0.01),
                        rng.uniform_in(-0.01, 0.01),
                        rng.uniform_in(-0.01, 0.01),
                    ) * R;
                let fix = if iz == 0 {
                    Fixity(0b11_1111)
                } else {
                    Fixity::FREE
                };
                let r = R * rng.uniform_in(0.99, 1.01);
                w.balls
                    .push(id, x, DVec3::ZERO, DVec3::ZERO, r, 2000.0, 0, fix);
                if iz == 5 {
                    top.push(w.balls.len() - 1);
                }
                id += 1;
            }
        }
    }
    let made = w.install_bonds(
        &BondInstall {
            material: 0,
            gap: 0.05 * R,
            between: None,
            linear: LinearAtBonding::Reset,
        },
        5,
    );
    assert!(made >= 20, "{made} bonds");
    // Total pull: half the nominal strength of the four vertical bonds of a layer.
    let total = 0.5 * 4.0 * 6.0e6 * std::f64::consts::PI * R * R;
    for &i in &top {
        w.loads.push(Load {
            ball: i as u32,
            force: DVec3::Z * (total / 4.0),
            moment: DVec3::ZERO,
            start: 0.0,
            ramp: 3e-3,
        });
    }
    w.loads.sort_by_key(|l| l.ball);
    psckit::ramp_in(w, 3e-3)
}

fn failure_time(bound: f64, ratio: f64, density_scaling: bool) -> (f64, usize) {
    let mut w = column();
    let out = run_psc(
        &mut w,
        &PscSettings {
            control: StepControl::Accuracy { bound },
            ratio_limit: ratio,
            density_scaling,
            ..PscSettings::default()
        },
        |_| {},
    )
    .unwrap();
    assert_eq!(out.end, PscEnd::Failure, "the column must fail");
    (out.psc_time, w.cracks.len())
}

#[test]
fn failure_time_converges_with_step_bound_and_equilibrium_limit() {
    let (t1, c1) = failure_time(0.02, 1e-5, false);
    let (t2, c2) = failure_time(0.01, 1e-6, false);
    let (t3, c3) = failure_time(0.02, 1e-5, true);
    let d = (t1 - t2).abs() / t2;
    let ds = (t3 - t1).abs() / t1;
    eprintln!(
        "t_f = {t1:.5e} s ({c1} cracks) at bound 0.02, limit 1e-5; {t2:.5e} s ({c2} cracks) \
         at 0.01, 1e-6: change {d:.3e}; with density scaling {t3:.5e} s: change {ds:.3e}"
    );
    measured::record("psc06_convergence.change_percent", 100.0 * d);
    measured::record("psc06_convergence.cracks", c1 as f64);
    measured::record("psc06_convergence.density_change", ds);
    // VALIDATION P6: converged means the same failure, crack for crack, and a progressive
    // one (more than the single break of a one-bond column).
    assert_eq!(
        c1, c2,
        "crack count changed with the step bound and equilibrium limit"
    );
    assert_eq!(c1, c3, "crack count changed with density scaling");
    assert!(c1 >= 2, "{c1} crack(s): not a progressive failure");
    assert!(d < 0.05, "time to failure changed by {d}");
    assert!(
        ds < 0.05,
        "density scaling changed the time to failure by {ds}"
    );
}
