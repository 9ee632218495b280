//! Checkpoints: the whole [`World`] as JSON, every f64 written in its shortest
//! round-trip form and read back exactly (`serde_json` with `float_roundtrip`), so a
//! resumed run continues bit for bit.

use crate::dem::world::World;
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

const FORMAT: &str = "backfill-creep-checkpoint";
const VERSION: u32 = 1;

#[derive(Serialize, Deserialize)]
struct Checkpoint<W> {
    format: String,
    version: u32,
    crate_version: String,
    world: W,
}

/// Serialise a world to a JSON string.
pub fn to_string(world: &World) -> String {
    serde_json::to_string(&Checkpoint {
        format: FORMAT.into(),
        version: VERSION,
        crate_version: env!("CARGO_PKG_VERSION").into(),
        world,
    })
    .expect("a world of finite numbers always serialises")
}

/// Read a world back from [`to_string`]'s output. `origin` names the source in errors.
pub fn from_str(s: &str, origin: &str) -> Result<World> {
    let c: Checkpoint<World> = serde_json::from_str(s).map_err(|e| Error::Data {
        path: origin.into(),
        message: format!("not a valid checkpoint: {e}"),
    })?;
    if c.format != FORMAT || c.version != VERSION {
        return Err(Error::Data {
            path: origin.into(),
            message: format!(
                "checkpoint format `{}` version {} is not `{FORMAT}` version {VERSION}",
                c.format, c.version
            ),
        });
    }
    Ok(c.world)
}

/// Write a checkpoint file.
pub fn save(world: &World, path: &Path) -> Result<()> {
    std::fs::write(path, to_string(world)).map_err(|e| Error::io(path, e))
}

/// Read a checkpoint file.
pub fn load(path: &Path) -> Result<World> {
    let s = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    from_str(&s, &path.display().to_string())
}
