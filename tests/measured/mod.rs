//! Measured numbers for VALIDATION.md.
//!
//! A test that measures a number quoted in VALIDATION.md records it here under a key;
//! VALIDATION.md writes that number followed by the marker `<!--v:KEY-->`, and the
//! validation check (see VALIDATION.md, "How the numbers are checked") compares each
//! marked number with the recorded value at the printed precision. Values are written
//! in the unit and scale VALIDATION prints (a percentage as 48.0, not 0.48).
//!
//! Each key is one small JSON file under `target/validation/` so that test binaries
//! and threads never write the same file.
#![allow(dead_code)]

use std::path::PathBuf;

/// The folder the measured values go to.
pub fn dir() -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target"));
    target.join("validation")
}

/// Record `value` under `key` (letters, digits, `.`, `_`, `-`).
pub fn record(key: &str, value: f64) {
    write(key, value, false);
}

/// Record a value measured by an `#[ignore]`d heavy run: as `record`, flagged so that
/// `cargo run --release --example validation -- store` copies it into the committed
/// `validation/ignored.json` (a clean `cargo test` does not run the heavy test).
pub fn record_ignored(key: &str, value: f64) {
    write(key, value, true);
}

fn write(key: &str, value: f64, ignored: bool) {
    assert!(
        !key.is_empty()
            && key
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-')),
        "bad measured key {key:?}"
    );
    let d = dir();
    std::fs::create_dir_all(&d).expect("create target/validation");
    let v = if value.is_finite() {
        format!("{value:e}")
    } else {
        "null".to_string()
    };
    let text = format!("{{\"key\":\"{key}\",\"value\":{v},\"ignored\":{ignored}}}\n");
    std::fs::write(d.join(format!("{key}.json")), text).expect("write measured value");
    println!("measured {key} = {value:e}");
}

/// A value stored by an ignored heavy run in `validation/ignored.json` (a test's bound
/// taken from an ensemble); panics naming the key when it is missing.
pub fn stored(key: &str) -> f64 {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/ignored.json");
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
    j[key].as_f64().unwrap_or_else(|| {
        panic!(
            "{} lacks {key}: rerun the ignored run that stores it (validation/records.json)",
            p.display()
        )
    })
}
