//! Caching: the specimen and its UCS are reused from the output folder when the
//! description is unchanged (`specimen.json`, `ucs_cache.json`, keyed by an FNV-1a hash).

use crate::error::{Error, Result};
use crate::io::input::creep_scenario::CreepScenario;
use crate::io::output::specimen::write_specimen;
use crate::io::output::ucs::write_ucs;
use crate::io::output::vtu::rock_id_per_ball;
use crate::io::output::vtu::write_balls_vtu;
use crate::procedure::ucs::{UcsResult, run_ucs};
use crate::specimen::genesis::{self, Specimen};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// 64-bit FNV-1a of `s`, hex.
pub fn fnv1a(s: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in s.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The identity of a creep run: FNV-1a of the scenario's canonical TOML and of the
/// specimen description it resolves to (preset and overrides), so that a change of a
/// preset's default (β₂, say) changes the hash even where the scenario file does not
/// (a study's resume key). A scenario naming a specimen file hashes the file's path.
pub fn scenario_hash(sc: &CreepScenario, origin: &str) -> String {
    let spec = sc
        .specimen_spec(origin)
        .ok()
        .flatten()
        .map(|s| serde_json::to_string(&s).expect("spec serialises"))
        .unwrap_or_default();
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
