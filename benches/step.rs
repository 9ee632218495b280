//! Criterion benches: one full time step (motion, contact detection, forces) on dense
//! packings of 2k, 8k and 32k balls with linear contacts. Throughput is reported per
//! ball, so criterion's "elements/s" is particle-steps per second.

use backfill_creep::packing::dense_packing;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::time::Duration;

fn step(c: &mut Criterion) {
    let mut g = c.benchmark_group("step/linear");
    g.measurement_time(Duration::from_secs(5));
    g.sample_size(20);
    for n in [2_000usize, 8_000, 32_000] {
        let mut w = dense_packing(n, 0.001, 42);
        w.prepare().unwrap();
        w.run(20).unwrap(); // warm buffers up: no allocation inside the timed steps
        g.throughput(Throughput::Elements(w.balls.len() as u64));
        g.bench_function(format!("{}k", n / 1000), |b| b.iter(|| w.cycle().unwrap()));
    }
    g.finish();
}

criterion_group!(benches, step);
criterion_main!(benches);
