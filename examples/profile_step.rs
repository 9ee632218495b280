//! Run a dense packing for a while and report neighbour builds and time per step
//! (a quick profiling aid: `cargo run --release --example profile_step -- 8000 500`).
fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let (n, steps) = (
        args.first().copied().unwrap_or(8000),
        args.get(1).copied().unwrap_or(500),
    );
    let mut w = backfill_creep::packing::dense_packing(n, 0.001, 42);
    w.prepare().unwrap();
    let t = std::time::Instant::now();
    w.run(steps as u64).unwrap();
    let s = t.elapsed().as_secs_f64();
    println!(
        "{} balls, {steps} steps: {:.1} ns per particle-step, {} neighbour builds, {} active contacts",
        w.balls.len(),
        s * 1e9 / (steps as f64 * w.balls.len() as f64),
        w.neighbor.builds,
        w.contacts.active_count()
    );
}
