//! The backfill-creep command line: parse, call the library, report.
#![forbid(unsafe_code)]

use backfill_creep::io::{checkpoint, lammps, scenario};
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
    /// Export a model for another code.
    #[command(subcommand)]
    Export(ExportCommand),
}

#[derive(Subcommand)]
enum ExportCommand {
    /// Write a LAMMPS data file and input script (data.lammps, in.lammps) into DIR:
    /// balls, linear contacts, intact parallel bonds (bpm/rotational), planar walls
    /// (moving ones as platens at constant velocity). See VALIDATION.md for what the
    /// export keeps and drops.
    Lammps {
        #[command(flatten)]
        source: ExportSource,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// Steps of the LAMMPS run.
        #[arg(long, default_value_t = 10_000)]
        steps: u64,
        /// Time step, s (default: the scenario's, or its automatic step).
        #[arg(long)]
        dt: Option<f64>,
        /// Distinct radii per material kept exact before radius classes are used.
        #[arg(long, default_value_t = 16)]
        max_radius_classes: usize,
        /// Steps between rows of walls.csv.
        #[arg(long, default_value_t = 100)]
        output_every: u64,
        /// Dump every ball each this many steps (0: no dump).
        #[arg(long, default_value_t = 0)]
        dump_every: u64,
        /// One wall fix per wall with the mean ball-wall stiffness instead of one per
        /// wall and atom type (faster in LAMMPS, approximate with radius classes).
        #[arg(long)]
        one_fix_per_wall: bool,
    },
}

/// Where the exported model comes from (one of; more sources to come).
#[derive(clap::Args)]
#[group(required = true, multiple = false)]
struct ExportSource {
    /// A scenario TOML (its initial state).
    #[arg(long)]
    scenario: Option<PathBuf>,
}

impl ExportSource {
    fn world(&self) -> Result<backfill_creep::World> {
        match &self.scenario {
            Some(p) => Ok(scenario::load(p)?.world),
            None => Err(backfill_creep::Error::argument(
                "source",
                "give --scenario FILE",
            )),
        }
    }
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
        Command::Export(ExportCommand::Lammps {
            source,
            out,
            steps,
            dt,
            max_radius_classes,
            output_every,
            dump_every,
            one_fix_per_wall,
        }) => {
            let world = source.world()?;
            let opts = lammps::ExportOptions {
                steps,
                dt,
                max_radius_classes,
                output_every,
                dump_every,
                wall_fix_per_type: !one_fix_per_wall,
            };
            let s = lammps::export(&world, &opts, &out)?;
            eprintln!(
                "export lammps: {} atoms ({} types), {} bonds ({} types), dt = {:e} s, \
                 largest stiffness error from radius classes {:.2e}; wrote {}/data.lammps \
                 and {}/in.lammps",
                s.atoms,
                s.atom_types,
                s.bonds,
                s.bond_types,
                s.dt,
                s.max_stiffness_error,
                out.display(),
                out.display()
            );
            for n in &s.notes {
                eprintln!("  note: {n}");
            }
            Ok(())
        }
    }
}

fn main() {
    if let Err(e) = run(Cli::parse()) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
