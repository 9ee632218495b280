//! Build script: a hash of the crate's source (src/, Cargo.toml, Cargo.lock), so that a
//! creep checkpoint is resumed only by a binary built from the same source (a mixed run
//! would match neither build's uninterrupted run).

use std::path::{Path, PathBuf};

// The crate's one hash (src/hash.rs), shared with the build script.
#[path = "src/hash.rs"]
mod hash;

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("directory entry").path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            files(&p, out);
        } else {
            out.push(p);
        }
    }
}

fn main() {
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("set by cargo"));
    let mut list = Vec::new();
    files(&root.join("src"), &mut list);
    list.push(root.join("Cargo.toml"));
    list.push(root.join("Cargo.lock"));
    // FNV-1a, 64 bit, over each file's relative path and bytes.
    let mut h = hash::Fnv1a::new();
    let mut eat = |bytes: &[u8]| h.eat(bytes);
    for p in &list {
        let rel = p.strip_prefix(&root).unwrap_or(p);
        eat(rel.to_string_lossy().replace('\\', "/").as_bytes());
        eat(&[0]);
        if let Ok(bytes) = std::fs::read(p) {
            eat(&bytes);
        }
        eat(&[0]);
    }
    println!(
        "cargo:rustc-env=BACKFILL_CREEP_SOURCE_HASH={:016x}",
        h.value()
    );
    println!("cargo:rerun-if-changed=src");
    println!("cargo:rerun-if-changed=Cargo.toml");
    println!("cargo:rerun-if-changed=Cargo.lock");
}
