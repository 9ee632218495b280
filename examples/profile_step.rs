//! Run a dense packing for a while and report neighbour builds and time per step
//! (a quick profiling aid): `cargo run --release --example profile_step -- N STEPS
//! [bonded] [morton | shuffle]`, e.g. `... -- 100000 200 bonded morton`.
//! * `bonded`: every pair within 0.1 mm parallel-bonded with a bond that never breaks
//!   (the packing of the `scaling` bench; its bond has no PSC parameters, which a plain
//!   cycle does not use);
//! * the storage order of the balls: the lattice's x-fastest order by default, `morton`
//!   (`world::order`'s Z-curve order of one-diameter cells) or `shuffle` (a seeded random order, the
//!   control: a specimen's order is unrelated to position).

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let num = |i: usize, d: usize| {
        args.get(i).map_or(d, |a| {
            a.parse()
                .unwrap_or_else(|_| panic!("argument {}: a count, got {a}", i + 1))
        })
    };
    let (n, steps) = (num(0, 8000), num(1, 500));
    let mut bonded = false;
    let mut order_name = "lattice";
    for a in args.iter().skip(2) {
        match a.as_str() {
            "bonded" => bonded = true,
            "morton" | "shuffle" | "lattice" => order_name = a,
            other => panic!("unknown option {other}: accepted bonded, lattice, morton, shuffle"),
        }
    }
    let mut w = backfill_creep::packing::dense_packing(n, 0.001, 42);
    let mut order: Vec<usize> = (0..w.balls.len()).collect();
    match order_name {
        "morton" => order = backfill_creep::dem::world::order::spatial_order(&w.balls.pos, 0.002),
        "shuffle" => order = backfill_creep::dem::world::order::shuffled_order(w.balls.len(), 7),
        _ => {}
    }
    w.reorder_balls(&order);
    if bonded {
        w.bond_materials
            .push(backfill_creep::packing::unbreakable_bond_material(None));
        w.install_bonds(&backfill_creep::packing::BENCH_BONDING, 1);
    }
    w.prepare().unwrap();
    w.run(20).unwrap();
    let builds0 = w.neighbor.builds;
    let t = std::time::Instant::now();
    w.run(steps as u64).unwrap();
    let s = t.elapsed().as_secs_f64();
    println!(
        "{} balls, {} bonds, {order_name} order, {steps} steps: {:.1} ns per particle-step, {} neighbour builds, {} active contacts",
        w.balls.len(),
        w.bonds.len(),
        s * 1e9 / (steps as f64 * w.balls.len() as f64),
        w.neighbor.builds - builds0,
        w.contacts.active_count()
    );
}
