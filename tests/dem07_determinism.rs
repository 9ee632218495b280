//! Oracle 7: determinism.
//!
//! The same scenario run twice gives a bitwise-identical final state, and N steps equal
//! N/2 steps, a checkpoint written and read back, and N/2 more steps, bit for bit
//! (contact history, neighbour-list state and energy accumulators included).

mod common;
use backfill_creep::World;
use backfill_creep::io::input::checkpoint;

fn bits(w: &World) -> Vec<u64> {
    let b = &w.balls;
    let mut out = Vec::new();
    for i in 0..b.len() {
        for v in [b.pos[i], b.vel[i], b.spin[i], b.force[i], b.moment[i]] {
            out.extend(v.to_array().map(f64::to_bits));
        }
    }
    for k in 0..w.contacts.len() {
        out.extend(w.contacts.rec[k].fs.to_array().map(f64::to_bits));
        out.push(w.contacts.rec[k].fn_.to_bits());
    }
    let e = w.energy();
    out.extend(e.values().map(f64::to_bits));
    out.push(w.time.to_bits());
    out.push(w.dt.to_bits());
    out
}

#[test]
fn same_input_same_bits() {
    let run = || {
        let mut s = common::example("compress.toml");
        s.world.run(3000).unwrap();
        bits(&s.world)
    };
    assert_eq!(run(), run());
}

#[test]
fn checkpoint_resume_is_bitwise_continuous() {
    let mut a = common::example("compress.toml").world;
    a.run(3000).unwrap();

    let mut b = common::example("compress.toml").world;
    b.run(1500).unwrap();
    let text = checkpoint::to_string(&b);
    drop(b);
    let mut c = checkpoint::from_str(&text, "memory").unwrap();
    c.run(1500).unwrap();
    assert_eq!(c.step, 3000);
    assert_eq!(bits(&a), bits(&c));
}

#[test]
fn checkpoint_file_round_trip_is_exact() {
    let mut a = common::example("box.toml").world;
    a.run(500).unwrap();
    let dir = std::env::temp_dir().join(format!("bc-ckpt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("state.json");
    checkpoint::save(&a, &path).unwrap();
    let b = checkpoint::load(&path).unwrap();
    assert_eq!(bits(&a), bits(&b));
    std::fs::remove_dir_all(&dir).ok();
}

/// Files written before the contact and bond records (`ContactRec`, `BondRec`: the
/// lists' columns became one record per pair and per bond) load unchanged, and the
/// state they hold continues as that build continued it. Oracle: two checkpoints
/// written by the build of commit 5b733ab, in the column layout
/// (`tests/data/legacy/bonded_box.toml` says how): read back and written again, the
/// first is the same text byte for byte; run the same 1000 steps, it becomes the
/// second, byte for byte (every f64 in its shortest round-trip form, so any changed
/// bit would show). The state is a bonded stack pressed until bonds break: active and
/// separated contacts with shear history, intact and broken bonds carrying force and
/// moment, wall contacts.
#[test]
fn checkpoints_written_in_the_column_layout_load_and_continue_bit_for_bit() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/legacy");
    let read = |name: &str| std::fs::read_to_string(dir.join(name)).unwrap();
    let (first, second) = (read("step1000.json"), read("step2000.json"));
    let mut w = checkpoint::from_str(&first, "step1000.json").unwrap();
    assert_eq!(w.step, 1000);
    let (intact, broken) = (
        w.bonds.intact_count(),
        w.bonds.len() - w.bonds.intact_count(),
    );
    assert!(intact > 0 && broken > 0, "{intact} intact, {broken} broken");
    assert!(
        checkpoint::to_string(&w) == first,
        "the first file, written again, differs"
    );
    w.run(1000).unwrap();
    assert!(
        checkpoint::to_string(&w) == second,
        "1000 steps on, the state differs from the second file"
    );
    // A damaged file (a column cut short) is refused, naming the column.
    let cut = first.replacen("\"kn\":[", "\"kn\":[1.0,", 1);
    let e = checkpoint::from_str(&cut, "cut.json")
        .unwrap_err()
        .to_string();
    assert!(e.contains("bond column `kn`"), "{e}");
}
