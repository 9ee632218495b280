//! The `creep-law` subcommand.

use crate::error::Result;

/// `backfill-creep creep-law ...`
#[derive(Debug, clap::Subcommand)]
pub enum CreepLawCommand {
    /// Evaluate a creep law (not yet implemented).
    Eval,
}

/// Run a `creep-law` subcommand.
pub fn run(cmd: CreepLawCommand) -> Result<()> {
    match cmd {
        CreepLawCommand::Eval => Err(crate::error::Error::argument(
            "creep-law",
            "not implemented yet",
        )),
    }
}
