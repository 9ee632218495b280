//! Criterion benches: one full time step (motion, contact detection, forces) on dense
//! packings of 2k, 8k and 32k balls with linear contacts, and on 8k and 32k balls with
//! every touching pair parallel-bonded; and one PSC outer step (corrosion increment plus
//! re-equilibration) on a small bonded packing. Throughput is reported per ball, so
//! criterion's "elements/s" is particle-steps per second.

use backfill_creep::corrosion::{PscSettings, StepControl, run_psc};
use backfill_creep::packing::dense_packing;
use backfill_creep::world::World;
use backfill_creep::world::bond::{BondInstall, BondMaterial, LinearAtBonding, PscParams};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::time::Duration;

fn bonded(n: usize) -> World {
    let mut w = dense_packing(n, 0.001, 42);
    w.bond_materials.push(BondMaterial {
        name: "b".into(),
        emod: 1e8,
        kratio: 1.5,
        radius_multiplier: 1.0,
        tensile_strength: 1e30,
        tensile_strength_sd: 0.0,
        cohesion: 1e30,
        cohesion_sd: 0.0,
        friction_angle_deg: 0.0,
        psc: Some(PscParams {
            beta1_m_s: 1e-12,
            beta2: 8.0,
            sigma_a_pa: 0.0,
        }),
    });
    w.install_bonds(
        &BondInstall {
            material: 0,
            gap: 0.1e-3,
            between: None,
            linear: LinearAtBonding::Reset,
        },
        1,
    );
    w
}

fn step(c: &mut Criterion) {
    let mut g = c.benchmark_group("step");
    g.measurement_time(Duration::from_secs(5));
    g.sample_size(20);
    for n in [2_000usize, 8_000, 32_000] {
        let mut w = dense_packing(n, 0.001, 42);
        w.prepare().unwrap();
        w.run(20).unwrap(); // warm buffers up: no allocation inside the timed steps
        g.throughput(Throughput::Elements(w.balls.len() as u64));
        g.bench_function(format!("linear/{}k", n / 1000), |b| {
            b.iter(|| w.cycle().unwrap())
        });
    }
    for n in [8_000usize, 32_000] {
        let mut w = bonded(n);
        w.prepare().unwrap();
        w.run(20).unwrap();
        g.throughput(Throughput::Elements(w.balls.len() as u64));
        g.bench_function(format!("bonded/{}k", n / 1000), |b| {
            b.iter(|| w.cycle().unwrap())
        });
    }
    g.finish();
}

fn psc_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("psc");
    g.sample_size(10);
    let mut w = bonded(1000);
    w.prepare().unwrap();
    w.run(200).unwrap();
    g.bench_function("outer_step/1k", |b| {
        b.iter(|| {
            let settings = PscSettings {
                control: StepControl::Accuracy { bound: 0.01 },
                max_psc_steps: 1,
                ..PscSettings::default()
            };
            run_psc(&mut w, &settings, |_| {}).unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, step, psc_step);
criterion_main!(benches);
