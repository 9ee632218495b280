//! Caching: the specimen and its UCS are reused from the output folder when the
//! description is unchanged (`specimen.json`, `ucs_cache.json`, keyed by an FNV-1a hash).

use crate::error::{Error, Result};
pub use crate::hash::{fnv1a, fnv1a_bytes};
use crate::io::input::creep_scenario::CreepScenario;
use crate::io::output::specimen::write_specimen;
use crate::io::output::ucs::write_ucs;
use crate::io::output::vtu::rock_id_per_ball;
use crate::io::output::vtu::write_balls_vtu;
use crate::procedure::ucs::run_ucs;
use crate::results::ucs::UcsResult;
use crate::specimen::genesis::{self, Specimen};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The identity of a creep run: FNV-1a of the scenario's canonical TOML and of the
/// specimen description it resolves to (preset and overrides), so that a change of a
/// preset's default (β₂, say) changes the hash even where the scenario file does not
/// (a study's resume key). A scenario naming a specimen file hashes the file's content
/// with its path, so that a file rebuilt in place is another run (an unreadable file
/// hashes as such; the run then fails on reading it).
pub fn scenario_hash(sc: &CreepScenario, origin: &str) -> String {
    let spec = match &sc.specimen.file {
        Some(f) => match std::fs::read(f) {
            Ok(bytes) => format!("file:{}", fnv1a_bytes(&bytes)),
            Err(_) => "file:unreadable".to_string(),
        },
        None => sc
            .specimen_spec(origin)
            .ok()
            .flatten()
            .map(|s| serde_json::to_string(&s).expect("spec serialises"))
            .unwrap_or_default(),
    };
    fnv1a(&format!(
        "{}{spec}",
        toml::to_string(sc).expect("scenario serialises")
    ))
}

/// The specimen of a scenario: loaded, taken from the cache in `out`, or built.
pub fn obtain_specimen(sc: &CreepScenario, origin: &str, out: &Path) -> Result<Specimen> {
    if let Some(f) = &sc.specimen.file {
        return genesis::load(f);
    }
    let spec = sc
        .specimen_spec(origin)?
        .expect("a scenario without a file has a spec");
    let cache = out.join("specimen.json");
    if cache.exists()
        && let Ok(s) = genesis::load(&cache)
        && s.spec == spec
    {
        return Ok(s);
    }
    let s = genesis::build(&spec)?;
    write_specimen(&s, out)?;
    write_balls_vtu(
        &out.join("specimen.vtu"),
        &s.world,
        Some(&rock_id_per_ball(&s.world)),
    )?;
    Ok(s)
}

/// The UCS of `specimen` under `sc.ucs`, from the cache in `out` or measured.
pub fn obtain_ucs(sc: &CreepScenario, specimen: &Specimen, out: &Path) -> Result<UcsResult> {
    #[derive(Serialize, Deserialize)]
    struct Cached {
        key: String,
        result: UcsResult,
    }
    let key = fnv1a(&format!(
        "{}{}",
        serde_json::to_string(&specimen.spec).expect("spec serialises"),
        serde_json::to_string(&sc.ucs).expect("settings serialise")
    ));
    let cache = out.join("ucs_cache.json");
    if let Ok(text) = std::fs::read_to_string(&cache)
        && let Ok(c) = serde_json::from_str::<Cached>(&text)
        && c.key == key
    {
        return Ok(c.result);
    }
    let r = run_ucs(specimen, &sc.ucs)?;
    write_ucs(&r, out)?;
    let text = serde_json::to_string(&Cached {
        key,
        result: r.clone(),
    })
    .expect("serialises");
    std::fs::write(&cache, text).map_err(|e| Error::io(&cache, e))?;
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::input::creep_scenario::{DEFAULT_SCENARIO, parse};

    /// A scenario naming a specimen file is keyed by the file's content: a file rebuilt
    /// in place is another run (a study's resume and a checkpoint's check rely on the
    /// key), the same content at the same path the same run.
    #[test]
    fn a_specimen_file_is_hashed_by_its_content() {
        let dir = std::env::temp_dir().join(format!("bc-hash-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("specimen.json");
        let from = "# file = \"out/specimen/specimen.json\"";
        assert!(DEFAULT_SCENARIO.contains(from));
        let text = DEFAULT_SCENARIO.replacen(from, &format!("file = {:?}", f.to_str().unwrap()), 1);
        let sc = parse(&text, "t.toml").unwrap();
        let unreadable = scenario_hash(&sc, "t.toml");
        std::fs::write(&f, "one").unwrap();
        let one = scenario_hash(&sc, "t.toml");
        assert_eq!(one, scenario_hash(&sc, "t.toml"));
        std::fs::write(&f, "two").unwrap();
        let two = scenario_hash(&sc, "t.toml");
        std::fs::write(&f, "one").unwrap();
        assert_eq!(one, scenario_hash(&sc, "t.toml"));
        assert_ne!(one, two);
        assert_ne!(one, unreadable);
        // The preset scenario's key is unchanged by the file branch.
        let preset = parse(DEFAULT_SCENARIO, "t.toml").unwrap();
        assert_ne!(scenario_hash(&preset, "t.toml"), one);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
