//! The backfill-creep command line: parse, call the library, report.
#![forbid(unsafe_code)]

use backfill_creep::creep_law;
use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "backfill-creep", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Creep laws: evaluate and fit Nishihara eq (2) and the non-stationary eq (7).
    #[command(subcommand)]
    CreepLaw(creep_law::cli::CreepLawCommand),
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::CreepLaw(cmd) => creep_law::cli::run(cmd),
    };
    if let Err(e) = result {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
