//! The native half of benches/lammps_speed.sh: a bonded dense packing of about 20 000
//! balls in a box whose top wall moves down at constant speed (a compression), either
//! exported to LAMMPS or run natively for a fixed number of steps.
//!
//! ```sh
//! cargo run --release --example lammps_speed -- export DIR STEPS [N]
//! cargo run --release --example lammps_speed -- run STEPS [N]
//! ```
//!
//! The packing is `packing::dense_packing(N, 1 mm, 42)` with every radius scaled by 0.95
//! (so the initial overlaps are small), every pair within 0.05 mm bonded (PFC-style
//! parallel bonds that do not break here), no damping (LAMMPS has no local damping, so
//! both codes do the same undamped work), the top wall at 0.05 m/s.
use backfill_creep::World;
use backfill_creep::dem::world::bond::{BondInstall, BondMaterial, LinearAtBonding};
use backfill_creep::dem::world::material::{Material, Stiffness};
use glam::DVec3;

fn build(n: usize) -> World {
    let src = backfill_creep::packing::dense_packing(n, 0.001, 42);
    let mut w = World::new(src.settings.clone());
    w.settings.damping = 0.0;
    w.materials = vec![Material {
        name: "grain".into(),
        density: 2650.0,
        friction: 0.5,
        stiffness: Stiffness::EffectiveModulus {
            emod_pa: 1e8,
            kratio: 1.5,
        },
    }];
    let b = &src.balls;
    for i in 0..b.len() {
        w.balls.push(
            b.id[i],
            b.pos[i],
            DVec3::ZERO,
            DVec3::ZERO,
            0.95 * b.radius[i],
            2650.0,
            0,
            b.fixity[i],
        );
    }
    w.walls = src.walls.clone();
    w.walls[5].velocity = DVec3::new(0.0, 0.0, -0.05);
    w.bond_materials.push(BondMaterial {
        name: "cement".into(),
        emod: 1e8,
        kratio: 1.5,
        radius_multiplier: 1.0,
        tensile_strength: 1e12,
        tensile_strength_sd: 0.0,
        cohesion: 1e12,
        cohesion_sd: 0.0,
        friction_angle_deg: 0.0,
        psc: None,
    });
    w.install_bonds(
        &BondInstall {
            material: 0,
            gap: 5e-5,
            between: None,
            linear: LinearAtBonding::Keep,
        },
        1,
    );
    w
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: lammps_speed export DIR STEPS [N] | run STEPS [N]";
    match args.first().map(String::as_str) {
        Some("export") => {
            let dir = std::path::PathBuf::from(args.get(1).expect(usage));
            let steps: u64 = args.get(2).expect(usage).parse().expect(usage);
            let n: usize = args.get(3).map_or(20_000, |s| s.parse().expect(usage));
            let mut w = build(n);
            w.prepare().unwrap();
            let opts = backfill_creep::io::peers::lammps::ExportOptions {
                steps,
                output_every: steps.max(1),
                wall_fix_per_type: false,
                ..Default::default()
            };
            let s = backfill_creep::io::peers::lammps::export(&w, &opts, &dir).unwrap();
            println!(
                "exported {} balls ({} types), {} bonds ({} types), dt {:e} s, largest \
                 contact-stiffness error from radius classes {:.2e}",
                s.atoms, s.atom_types, s.bonds, s.bond_types, s.dt, s.max_stiffness_error
            );
            for note in s.notes {
                println!("  note: {note}");
            }
        }
        Some("run") => {
            let steps: u64 = args.get(1).expect(usage).parse().expect(usage);
            let n: usize = args.get(2).map_or(20_000, |s| s.parse().expect(usage));
            let mut w = build(n);
            w.prepare().unwrap();
            let t = std::time::Instant::now();
            w.run(steps).unwrap();
            let s = t.elapsed().as_secs_f64();
            println!(
                "native: {} balls, {} bonds, {steps} steps in {s:.3} s: {:.1} ns per particle-step ({} neighbour builds, {} active contacts)",
                w.balls.len(),
                w.bonds.intact_count(),
                s * 1e9 / (steps as f64 * w.balls.len() as f64),
                w.neighbor.builds,
                w.contacts.active_count()
            );
        }
        _ => panic!("{usage}"),
    }
}
