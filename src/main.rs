//! The backfill-creep command line: parse, call the library, report.
#![forbid(unsafe_code)]

use backfill_creep::io::{checkpoint, scenario};
use backfill_creep::procedure::simulate::simulate;
use backfill_creep::{Result, creep_law};
use clap::{Parser, Subcommand};
use std::path::PathBuf;

#[derive(Parser)]
#[command(name = "backfill-creep", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario file: writes balls.csv, contacts.csv, energy.csv, summary.json.
    Simulate {
        /// Scenario TOML (see examples/).
        scenario: PathBuf,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// Resume from this checkpoint; the scenario then gives only the run length
        /// and the outputs.
        #[arg(long)]
        resume: Option<PathBuf>,
        /// Write a checkpoint of the final state here.
        #[arg(long)]
        checkpoint: Option<PathBuf>,
    },
    /// Creep laws: evaluate and fit Nishihara eq (2) and the non-stationary eq (7).
    #[command(subcommand)]
    CreepLaw(creep_law::cli::CreepLawCommand),
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Simulate {
            scenario,
            out,
            resume,
            checkpoint: ckpt,
        } => {
            let sc = scenario::load(&scenario)?;
            let mut world = match resume {
                Some(p) => checkpoint::load(&p)?,
                None => sc.world,
            };
            let result = simulate(&mut world, &sc.run, &out);
            if let Some(p) = ckpt {
                // Keep the last good state only: a failed run's state is not resumable.
                if result.is_ok() {
                    checkpoint::save(&world, &p)?;
                }
            }
            let s = result?;
            eprintln!(
                "simulate: {} steps, t = {:e} s, {} balls, energy balance error {:.3e} \
                 (relative), {:.2} s wall time; outputs in {}",
                s.steps,
                s.time_s,
                s.balls,
                s.energy.balance_error_relative,
                s.wall_time_s,
                out.display()
            );
            Ok(())
        }
        Command::CreepLaw(cmd) => creep_law::cli::run(cmd),
    }
}

fn main() {
    if let Err(e) = run(Cli::parse()) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
