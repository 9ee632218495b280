//! Probe: the PSC loop on a loaded specimen, explicit against implicit, step by step.
//! `cargo run --profile test --example implicit_probe -- SPECIMEN.json [STEPS]`
//! (env TOL: the implicit tolerance; MODE: explicit, implicit or both; JUMP: print every
//! corrosion step whose balance error moves by more than this, J; INERT: friction made
//! inert, μ = 1000 on every material and contact, so that no contact slides).
use backfill_creep::dem::corrosion::{Equilibrium, PscSettings, StepControl, run_psc_from};
use backfill_creep::dem::energy::EnergyReport;
use backfill_creep::dem::equilibrium::{Criterion, EquilibriumTest};
use backfill_creep::dem::implicit::ImplicitSettings;
use backfill_creep::dem::world::servo::Servo;
use backfill_creep::specimen::genesis::{self, TOP};
use glam::DVec3;

fn main() {
    let path = std::env::args().nth(1).expect("specimen.json");
    let steps: u64 = std::env::args()
        .nth(2)
        .map(|s| s.parse().unwrap())
        .unwrap_or(300);
    let mode = std::env::var("MODE").unwrap_or_else(|_| "both".into());
    let s = genesis::load(std::path::Path::new(&path)).unwrap();
    let mut w = s.world.clone();
    w.settings.damping = 0.7;
    for wall in &mut w.walls {
        wall.velocity = DVec3::ZERO;
    }
    let area = std::f64::consts::PI * s.spec.radius_m.powi(2);
    w.servos.clear();
    w.servos.push(Servo::new(TOP as u32, 5.257e6 * area, 0.05));
    w.prepare().unwrap();
    if std::env::var("INERT").is_ok() {
        for m in &mut w.materials {
            m.friction = 1e3;
        }
        for r in w
            .contacts
            .rec
            .iter_mut()
            .chain(w.wall_contacts.rec.iter_mut())
        {
            r.params.mu = 1e3;
        }
    }
    let t = EquilibriumTest::cycled(Criterion::Average, 1e-4, 1e-2, 400_000);
    assert!(w.equilibrate_by(&t).unwrap().reached);
    let base = PscSettings {
        ratio_limit: 1e-4,
        max_ratio_limit: 1e-2,
        min_eq_steps: 139,
        check_interval: 50,
        max_eq_steps: 20000,
        control: StepControl::PscFis {
            divisor: 4,
            growth: 2.0,
        },
        max_psc_steps: steps,
        density_scaling: true,
        ..PscSettings::default()
    };
    let mut imp = base.clone();
    imp.min_eq_steps = 10;
    imp.settle_after_crack = 139;
    let tol: f64 = std::env::var("TOL")
        .ok()
        .map(|s| s.parse().unwrap())
        .unwrap_or(1e-9);
    imp.equilibrium = Equilibrium::Implicit(ImplicitSettings {
        tolerance: tol,
        ..ImplicitSettings::default()
    });
    for (name, set) in [("explicit", base), ("implicit", imp)] {
        if mode != "both" && mode != name {
            continue;
        }
        let mut x = w.clone();
        let t0 = std::time::Instant::now();
        let mut last = 0usize;
        let mut prev = x.energy();
        let jump: f64 = std::env::var("JUMP")
            .ok()
            .map(|s| s.parse().unwrap())
            .unwrap_or(f64::INFINITY);
        let out = run_psc_from(&mut x, &set, None, |w, _, st| {
            let e = w.energy();
            if (e.balance_error - prev.balance_error).abs() > jump {
                println!(
                    "{name} step {}: {} (cracks {}, {} iterations so far)",
                    st.steps,
                    ledger_change(&prev, &e),
                    w.cracks.len(),
                    w.implicit_counts.iterations
                );
            }
            prev = e;
            if w.cracks.len() != last {
                last = w.cracks.len();
                println!(
                    "{name} step {} psc {:.4e} cracks {}",
                    st.steps,
                    w.psc_time,
                    w.cracks.len()
                );
            }
            false
        })
        .unwrap();
        println!("{name}: {:.2} s", t0.elapsed().as_secs_f64());
        println!(
            "{name}: ledger over the loop: {}",
            ledger_change(&w.energy(), &x.energy())
        );
        println!(
            "{name}: {:?} psc {:.4e} steps {} dem {} cracks {} {:?}",
            out.end,
            out.psc_time,
            out.corrosion_steps,
            out.dem_steps,
            x.cracks.len(),
            x.implicit_counts
        );
    }
}

/// The change of the ledger's terms from `e0` to `e`, J.
fn ledger_change(e0: &EnergyReport, e: &EnergyReport) -> String {
    format!(
        "boundary work {:.4e} J, strain {:.4e} J, slip {:.4e} J, damping {:.4e} J, \
         corrosion release {:.4e} J, bond breaks {:.4e} J, balance error {:.4e} J",
        e.boundary_work - e0.boundary_work,
        e.strain_contact + e.strain_bond - e0.strain_contact - e0.strain_bond,
        e.slip_dissipation - e0.slip_dissipation,
        e.damping_dissipation - e0.damping_dissipation,
        e.corrosion_release - e0.corrosion_release,
        e.bond_break_release - e0.bond_break_release,
        e.balance_error - e0.balance_error
    )
}
