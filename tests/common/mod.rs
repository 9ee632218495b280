//! Helpers shared by the oracle tests.
#![allow(dead_code)]

use backfill_creep::io::input::scenario::{self, Scenario};
use std::path::PathBuf;

/// Path of a file under examples/.
pub fn example_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
}

/// Load an example scenario.
pub fn example(name: &str) -> Scenario {
    scenario::load(&example_path(name)).expect("example scenario is valid")
}

/// Load an example scenario after a textual edit (for variants of one oracle).
pub fn example_with(name: &str, from: &str, to: &str) -> Scenario {
    let text = std::fs::read_to_string(example_path(name)).unwrap();
    assert!(text.contains(from), "{from} not in {name}");
    scenario::parse(&text.replace(from, to), name).expect("variant is valid")
}

/// The bad-input harness (tests/dem08, tests/bond08): `good` with the first `from`
/// replaced by `to` must be rejected; returns the error's message, which must name the
/// field `field` and say `says`.
pub fn rejection(good: &str, from: &str, to: &str, field: &str, says: &str) -> String {
    assert!(good.contains(from), "fixture does not contain {from:?}");
    let text = good.replacen(from, to, 1);
    let msg = scenario::parse(&text, "bad.toml")
        .expect_err("must be rejected")
        .to_string();
    assert!(
        msg.contains(&format!("field `{field}`")),
        "error does not name `{field}`: {msg}"
    );
    assert!(msg.contains(says), "error does not say {says:?}: {msg}");
    msg
}
