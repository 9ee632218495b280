//! Criterion benches: one full time step (motion, contact detection, forces) on dense
//! packings of 2k, 8k and 32k balls with linear contacts, and on 8k and 32k balls with
//! every touching pair parallel-bonded; one PSC outer step (corrosion increment plus
//! re-equilibration) on a small bonded packing; the bonded step from 1k to 100k balls
//! (`scaling`: the cost per particle-step should not grow with the size), with the
//! packing stored in the two orders a specimen can have: `random` (a seeded shuffle: the
//! order of creation of a genesis, which places balls at random) and `spatial` (the
//! Z-curve order of `world::order`, the fine preset's), and the resident memory each
//! bonded world adds, per ball, printed; and `install_bonds` at
//! about 10⁴ and 10⁵ bonds (`setup`: linear if the time per bond stays flat).
//! Throughput is reported per ball (per bond for `setup`), so criterion's
//! "elements/s" is particle-steps (bonds) per second.
//!
//! ```sh
//! cargo bench --bench step -- scaling   # or setup, step, psc
//! ```

use backfill_creep::dem::corrosion::{PscSettings, StepControl, run_psc};
use backfill_creep::dem::world::World;
use backfill_creep::dem::world::bond::{BondMaterial, PscParams};
use backfill_creep::dem::world::order::{shuffled_order, spatial_order};
use backfill_creep::packing::{BENCH_BONDING as BONDING, dense_packing, unbreakable_bond_material};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::time::Duration;

/// The benches' bond material: strong (no bond breaks), corroding slowly.
fn bond_material() -> BondMaterial {
    unbreakable_bond_material(Some(PscParams {
        beta1_m_s: 1e-12,
        beta2: 8.0,
        sigma_a_pa: 0.0,
    }))
}

/// The bonded packing in its lattice order.
fn bonded(n: usize) -> World {
    bonded_in(n, None)
}

/// The bonded packing, its balls first stored in `order` of `dense_packing`'s (before
/// the bonds are made, as genesis does) when given.
fn bonded_in(n: usize, order: Option<fn(&World) -> Vec<usize>>) -> World {
    let mut w = dense_packing(n, 0.001, 42);
    if let Some(order) = order {
        let o = order(&w);
        w.reorder_balls(&o);
    }
    w.bond_materials.push(bond_material());
    w.install_bonds(&BONDING, 1);
    w
}

/// The spatial order of `world::order`, one-diameter cells.
fn spatial(w: &World) -> Vec<usize> {
    spatial_order(&w.balls.pos, 0.002)
}

/// A seeded random order: a genesis's order of creation.
fn random(w: &World) -> Vec<usize> {
    shuffled_order(w.balls.len(), 7)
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

/// Resident set size of this process, bytes (Linux `/proc/self/statm`; 0 elsewhere).
fn rss_bytes() -> usize {
    std::fs::read_to_string("/proc/self/statm")
        .ok()
        .and_then(|s| s.split_whitespace().nth(1)?.parse::<usize>().ok())
        .map_or(0, |pages| pages * 4096)
}

fn scaling(c: &mut Criterion) {
    let mut g = c.benchmark_group("scaling");
    g.measurement_time(Duration::from_secs(5));
    g.sample_size(10);
    for n in [1_000usize, 4_000, 16_000, 64_000, 100_000] {
        for (order, arrange) in [
            ("spatial", spatial as fn(&World) -> Vec<usize>),
            ("random", random),
        ] {
            let before = rss_bytes();
            let mut w = bonded_in(n, Some(arrange));
            w.prepare().unwrap();
            w.run(20).unwrap();
            let after = rss_bytes();
            // The growth of the resident set: a lower bound (a world reuses the pages
            // the allocator kept from the worlds before it); VALIDATION's memory per
            // ball is the peak of a process of its own (`examples/profile_step`).
            eprintln!(
                "scaling: {} balls, {} bonds, {} contacts, {order} order: {:.0} bytes of \
                 resident memory per ball added",
                w.balls.len(),
                w.bonds.len(),
                w.contacts.len(),
                after.saturating_sub(before) as f64 / w.balls.len() as f64
            );
            g.throughput(Throughput::Elements(w.balls.len() as u64));
            g.bench_function(format!("{order}/{}k", n / 1000), |b| {
                b.iter(|| w.cycle().unwrap())
            });
        }
    }
    g.finish();
}

fn setup(c: &mut Criterion) {
    let mut g = c.benchmark_group("setup");
    g.sample_size(10);
    for n in [12_000usize, 120_000] {
        let mut w0 = dense_packing(n, 0.001, 42);
        w0.bond_materials.push(bond_material());
        let bonds = w0.clone().install_bonds(&BONDING, 1);
        g.throughput(Throughput::Elements(bonds as u64));
        g.bench_function(format!("install_bonds/{}k_bonds", bonds / 1000), |b| {
            b.iter_batched(
                || w0.clone(),
                |mut w| w.install_bonds(&BONDING, 1),
                criterion::BatchSize::LargeInput,
            )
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

criterion_group!(benches, step, psc_step, scaling, setup);
criterion_main!(benches);
