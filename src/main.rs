//! The backfill-creep command line: parse, call the library, report.
#![forbid(unsafe_code)]

use backfill_creep::io::input::{checkpoint, creep_scenario, scenario};
use backfill_creep::io::output::specimen::summary_text;
use backfill_creep::io::output::ucs::write_ucs;
use backfill_creep::io::peers::lammps;
use backfill_creep::procedure::simulate::simulate;
use backfill_creep::procedure::specimen;
use backfill_creep::procedure::ucs::run_ucs;
use backfill_creep::results::ucs::UcsSettings;
use backfill_creep::specimen::material_file;
use backfill_creep::specimen::spec::{
    HomogeneousMaterial, Resolution, RockModel, SpecimenSpec, SpecimenType, Spellings,
};
use backfill_creep::{Result, creep_law};
use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use clap::{Parser, Subcommand};
use std::ffi::OsStr;
use std::marker::PhantomData;
use std::path::{Path, PathBuf};
use std::str::FromStr;

#[derive(Parser)]
#[command(
    name = "backfill-creep",
    version = concat!(
        env!("CARGO_PKG_VERSION"),
        " (source ",
        env!("BACKFILL_CREEP_SOURCE_HASH"),
        ")"
    ),
    about
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario file: writes balls.csv, contacts.csv, energy.csv, summary.json.
    Simulate(SimulateArgs),
    /// Build a Type-I or Type-II specimen: writes specimen.json (for later commands),
    /// report.json and specimen.vtu.
    Specimen(SpecimenArgs),
    /// Unconfined compression at a constant strain rate: writes ucs.csv and ucs.json.
    Ucs(UcsArgs),
    /// The creep experiment: specimen, UCS, instantaneous load, PSC creep to failure.
    /// Writes history.csv, rocks.csv, cracks.csv, VTU snapshots (creep.pvd), SVG plots
    /// and summary.json.
    Creep(CreepArgs),
    /// PSC time-scale calibration: the β₂ at which the specimen fails at a stress in a
    /// target PSC time (pilot pair, a 5-value grid x seeds, a fit of ln t_f on β₂, and a
    /// verification at the found β₂). Writes trials.csv, calibration.json, calibration.svg.
    CalibratePsc(CalibratePscArgs),
    /// Static calibration: the micro-parameters of one material (cement-tailings matrix
    /// or rock) that give a target UCS and Young's modulus (and optionally Poisson's
    /// ratio) in UCS tests of homogeneous specimens, by Broyden iterations on scale
    /// factors over the base material. Writes material.toml, calibration.json,
    /// trials.csv, calibration.svg.
    CalibrateStatic(CalibrateStaticArgs),
    /// A lab creep curve against creep runs: the shape of strain over the instantaneous
    /// strain against t/t_f, reported and not fitted. Writes curve_comparison.json and
    /// curve.svg.
    CompareCurve(CompareCurveArgs),
    /// Creep laws: evaluate and fit Nishihara eq (2) and the non-stationary eq (7).
    #[command(subcommand)]
    CreepLaw(creep_law::cli::CreepLawCommand),
    /// Export a model for another code.
    #[command(subcommand)]
    Export(ExportCommand),
    /// A reproduction study: a matrix of creep cases (type x joint angle x seed x stress
    /// fraction x resolution) run in parallel across cases, resumable; writes
    /// DIR/cases/<case>/, study.csv and study.json. Also `study plan`, `study collect`,
    /// `study power`, `study report`.
    #[command(args_conflicts_with_subcommands = true)]
    Study {
        /// Study TOML (see examples/study_*.toml).
        study: Option<PathBuf>,
        /// Output folder.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Cases run at once (default: the number of cores).
        #[arg(long)]
        jobs: Option<usize>,
        /// Wall time between status lines (on stderr: each running case's phase, stage,
        /// PSC time, DEM step, axial strain and cracks): seconds, or with a unit (s, min
        /// or m, h, d).
        #[arg(long, default_value = "10min", value_parser = parse_wall_time)]
        status_every: f64,
        #[command(flatten)]
        sitting: SittingArgs,
        #[command(subcommand)]
        action: Option<StudyCommand>,
    },
}

// `simulate`: a scenario run, resumed or from a specimen file.
#[derive(clap::Args)]
struct SimulateArgs {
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
    /// Start from a specimen file written by `specimen`; the scenario then gives
    /// only the run length and the outputs.
    #[arg(long, conflicts_with = "resume")]
    specimen: Option<PathBuf>,
}

// `specimen`: a preset specimen built into a folder.
#[derive(clap::Args)]
struct SpecimenArgs {
    /// Specimen type.
    #[arg(long = "type", value_parser = spelled::<SpecimenType>())]
    specimen_type: SpecimenType,
    /// Resolution preset.
    #[arg(long, value_parser = spelled::<Resolution>(), default_value = "default")]
    resolution: Resolution,
    /// Seed of genesis.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Rock model.
    #[arg(long, value_parser = spelled::<RockModel>())]
    rock_model: Option<RockModel>,
    /// Material files (written by calibrate-static), comma separated: each fills its
    /// slot (cement or phyllite) of the preset.
    #[arg(long, value_delimiter = ',')]
    materials: Vec<PathBuf>,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
}

// `ucs`: unconfined compression of a specimen file or of one built first.
#[derive(clap::Args)]
struct UcsArgs {
    /// A specimen file written by `specimen`.
    #[arg(long, conflicts_with_all = ["specimen_type", "material"])]
    specimen: Option<PathBuf>,
    /// Build a Type-I or Type-II specimen first.
    #[arg(long = "type", value_parser = spelled::<SpecimenType>(), conflicts_with = "material")]
    specimen_type: Option<SpecimenType>,
    /// Build a homogeneous specimen of one material first.
    #[arg(long, value_parser = spelled::<HomogeneousMaterial>())]
    material: Option<HomogeneousMaterial>,
    /// Resolution preset (with --type or --material).
    #[arg(long, value_parser = spelled::<Resolution>(), default_value = "default")]
    resolution: Resolution,
    /// Seed of genesis (with --type or --material).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Material files (written by calibrate-static), comma separated, with --type or
    /// --material: each fills its slot (cement or phyllite) of the preset.
    #[arg(long, value_delimiter = ',', conflicts_with = "specimen")]
    materials: Vec<PathBuf>,
    /// Axial strain rate, 1/s.
    #[arg(long)]
    strain_rate: Option<f64>,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
}

// `creep`: the creep experiment of a scenario (or prints the built-in one).
#[derive(clap::Args)]
struct CreepArgs {
    /// Specimen type (overrides the scenario's).
    #[arg(long = "type", value_parser = spelled::<SpecimenType>())]
    specimen_type: Option<SpecimenType>,
    /// Scenario TOML (default: the built-in one, see --print-default-scenario).
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// Resolution preset (overrides the scenario's).
    #[arg(long, value_parser = spelled::<Resolution>())]
    resolution: Option<Resolution>,
    /// Seed of genesis (overrides the scenario's).
    #[arg(long)]
    seed: Option<u64>,
    /// Output folder (default: out/creep-[graded-]type-<T>-<resolution>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print the built-in default scenario (with --graded: the graded preset) and exit.
    #[arg(long)]
    print_default_scenario: bool,
    /// Graded creep: the built-in preset with stages at 0.5, 0.6, 0.7 UCS for 8 h of
    /// PSC time each, then 0.8 until failure (examples/creep_graded.toml); eq (7) is
    /// fitted jointly over the stages, identifying sigma_f.
    #[arg(long, conflicts_with = "scenario")]
    graded: bool,
    #[command(flatten)]
    sitting: SittingArgs,
}

// `calibrate-psc`: the PSC time-scale calibration.
#[derive(clap::Args)]
struct CalibratePscArgs {
    /// Specimen type (overrides the scenario's).
    #[arg(long = "type", value_parser = spelled::<SpecimenType>())]
    specimen_type: Option<SpecimenType>,
    /// Creep stress as a fraction of each specimen's UCS, in (0, 1) [default: 0.8].
    #[arg(long, conflicts_with = "lab")]
    stress_fraction: Option<f64>,
    /// Target time to failure in PSC time: seconds, or with a unit (s, min, h, d, yr)
    /// [default: 1d].
    #[arg(long, value_parser = backfill_creep::procedure::calibrate::parse_duration, conflicts_with = "lab")]
    target_time: Option<f64>,
    /// A laboratory creep record (CSV: time_to_failure_s with stress_fraction, or with
    /// stress_pa and ucs_pa; one row per test). The grid runs at its middle stress
    /// fraction and the lab line's time there; with two fractions or more the grid runs
    /// at every lab fraction, β₁ is fitted besides β₂ (least squares of the lab times
    /// on the grid lines) and every lab fraction is verified. Finished trials are
    /// stored in the output folder, so a calibration run again there resumes.
    #[arg(long)]
    lab: Option<PathBuf>,
    /// A lab creep curve (CSV: time_s from the creep start, axial_strain, optional
    /// stress_fraction; the last row the failure) to compare, by shape, with the lab
    /// verification's runs at its fraction (the middle lab fraction if it names none):
    /// lab_curve.svg and calibration.json `lab.curve`. Not fitted.
    #[arg(long, requires = "lab")]
    lab_curve: Option<PathBuf>,
    /// Base scenario TOML (default: the built-in one); its stages are replaced.
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// Resolution preset (overrides the scenario's).
    #[arg(long, value_parser = spelled::<Resolution>())]
    resolution: Option<Resolution>,
    /// Number of seeds (1..N).
    #[arg(long, default_value_t = 3)]
    seeds: u64,
    /// The β₂ grid, comma separated (default: from a pilot pair).
    #[arg(long, value_delimiter = ',')]
    beta2: Option<Vec<f64>>,
    /// Trials run in parallel (default: the number of cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Skip the verification at the calibrated β₂.
    #[arg(long)]
    no_verify: bool,
    /// Also run the other specimen type at the calibrated β₂.
    #[arg(long)]
    other_type: bool,
    /// Output folder (default: out/calibrate-psc-type-<T>-<resolution>).
    #[arg(long)]
    out: Option<PathBuf>,
}

// `compare-curve`: a lab creep curve against creep runs' folders.
#[derive(clap::Args)]
struct CompareCurveArgs {
    /// The lab creep curve (CSV: time_s from the creep start, axial_strain; the last row
    /// the failure).
    lab_curve: PathBuf,
    /// Creep run folders (history.csv and summary.json: a `creep` run, a study case, a
    /// calibration trial).
    #[arg(required = true)]
    runs: Vec<PathBuf>,
    /// Output folder [default: out/compare-curve].
    #[arg(long)]
    out: Option<PathBuf>,
}

// `calibrate-static`: micro-parameters of one material from lab UCS and modulus.
#[derive(clap::Args)]
struct CalibrateStaticArgs {
    /// The material calibrated (its slot: the cement-tailings matrix or the rock).
    #[arg(long, value_parser = spelled::<HomogeneousMaterial>())]
    material: HomogeneousMaterial,
    /// Target unconfined compressive strength: Pa, or with a unit (kPa, MPa, GPa).
    #[arg(long, value_parser = backfill_creep::procedure::calibrate_static::parse_pressure)]
    ucs: f64,
    /// Target Young's modulus: Pa, or with a unit (kPa, MPa, GPa).
    #[arg(long, value_parser = backfill_creep::procedure::calibrate_static::parse_pressure)]
    modulus: f64,
    /// Target Poisson's ratio (default: kn/ks stays the base material's).
    #[arg(long)]
    poisson: Option<f64>,
    /// Base scenario TOML: its [specimen] gives the resolution, the base materials
    /// (material files, overrides) and the geometry; its [ucs] the test (default: the
    /// built-in one).
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// Resolution preset (overrides the scenario's).
    #[arg(long, value_parser = spelled::<Resolution>())]
    resolution: Option<Resolution>,
    /// Number of seeds (1..N) of the iteration.
    #[arg(long, default_value_t = 3)]
    seeds: u64,
    /// The held-out seed (default N + 1; 0: none).
    #[arg(long)]
    held_out_seed: Option<u64>,
    /// Relative tolerance on the UCS and E.
    #[arg(long, default_value_t = 0.02)]
    tolerance: f64,
    /// Absolute tolerance on Poisson's ratio.
    #[arg(long, default_value_t = 0.01)]
    poisson_tolerance: f64,
    /// Iterations (evaluations over the seeds) at most.
    #[arg(long, default_value_t = 8)]
    max_iterations: u32,
    /// Trials run in parallel (default: the number of cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Output folder (default: out/calibrate-static-<material>-<resolution>).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// When a creep run checkpoints and stops (changes no result).
#[derive(clap::Args, Clone, Copy, Debug)]
struct SittingArgs {
    /// Wall time between checkpoints of a creep run (written at a creep equilibrium to
    /// checkpoint.json in the run's folder; the next run of the same scenario into the
    /// same folder resumes from it bit for bit): seconds, or with a unit (s, min or m, h, d).
    #[arg(long, default_value = "10min", value_parser = parse_wall_time)]
    checkpoint_every: f64,
    /// Stop at the first creep equilibrium after this much wall time, with a
    /// checkpoint, and exit with status 75; run the same command again to resume
    /// (e.g. a cluster job's time limit less a margin). Genesis, the UCS, loading and the
    /// post-failure stage are not interrupted.
    #[arg(long, value_parser = parse_wall_time)]
    stop_after: Option<f64>,
    /// Resume a checkpoint written by another build of backfill-creep (by default it is
    /// ignored and the run starts afresh: a run continued by other code matches neither
    /// build's uninterrupted run). Use it only when the physics is unchanged;
    /// summary.json's `builds` then lists both.
    #[arg(long)]
    resume_other_build: bool,
}

/// The value parser of a [`Spellings`] type: its names and aliases, each name with its
/// description, as clap's `ValueEnum` derive listed them (in `--help` and in the error
/// for a value that is none of them), parsed through the type's [`FromStr`].
#[derive(Clone)]
struct Spelled<T>(PhantomData<T>);

/// [`Spelled`] for `T`.
fn spelled<T>() -> Spelled<T> {
    Spelled(PhantomData)
}

impl<T: Spellings> Spelled<T> {
    /// Every value of `T` as clap lists it.
    fn possible() -> impl Iterator<Item = PossibleValue> {
        T::SPELLINGS.iter().map(|s| {
            PossibleValue::new(s.name)
                .help(s.help)
                .aliases(s.aliases.iter().copied())
        })
    }
}

impl<T> TypedValueParser for Spelled<T>
where
    T: Spellings + FromStr + Clone + Send + Sync,
{
    type Value = T;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &OsStr,
    ) -> std::result::Result<T, clap::Error> {
        // Text that is not UTF-8 is reported lossily as a value that is none of them,
        // as `ValueEnum` did.
        let text = PossibleValuesParser::new(Self::possible()).parse_ref(
            cmd,
            arg,
            OsStr::new(value.to_string_lossy().as_ref()),
        )?;
        Ok(text
            .parse()
            .unwrap_or_else(|_| unreachable!("`{text}` is a listed spelling")))
    }

    fn possible_values(&self) -> Option<Box<dyn Iterator<Item = PossibleValue> + '_>> {
        Some(Box::new(Self::possible()))
    }
}

/// A wall time: a duration ([`backfill_creep::procedure::calibrate::parse_duration`])
/// of at most 1e9 s (about 32 years; a std `Duration` past an `Instant` overflows long
/// before f64 does).
fn parse_wall_time(text: &str) -> std::result::Result<f64, String> {
    let s = backfill_creep::procedure::calibrate::parse_duration(text)?;
    if s > 1e9 {
        return Err(format!(
            "`{text}` is out of range; accepted: a wall time in (0, 1e9 s]"
        ));
    }
    Ok(s)
}

impl SittingArgs {
    fn control(&self) -> backfill_creep::procedure::creep::RunControl {
        let now = std::time::Instant::now();
        backfill_creep::procedure::creep::RunControl {
            checkpoint_every: Some(std::time::Duration::from_secs_f64(self.checkpoint_every)),
            deadline: self
                .stop_after
                .map(|s| now + std::time::Duration::from_secs_f64(s)),
            stop_after_corrosion_steps: None,
            accept_other_build: self.resume_other_build,
            status: None,
        }
    }
}

#[derive(Subcommand)]
enum StudyCommand {
    /// Write one creep scenario per case, a job list (jobs.tsv) and a Slurm array script
    /// (slurm.sh) into DIR.
    Plan {
        /// Study TOML.
        study: PathBuf,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
    },
    /// Aggregate the finished cases of DIR into study.csv and study.json.
    Collect {
        /// Study folder (written by `study` or `study plan`).
        dir: PathBuf,
    },
    /// Print the runs per type F1-F3 need for 80 % power at the effects the study in
    /// DIR observed (its study.toml and study.csv; nothing is rewritten), and the
    /// equivalence bounds of the measures not resolved: the report's section "Power and
    /// equivalence", in markdown, on stdout.
    Power {
        /// Study folder (or a committed record such as validation/study-paper).
        dir: PathBuf,
    },
    /// Write REPRODUCTION.md with its figures (in reproduction-figures/ beside it).
    Report {
        /// Study folder.
        dir: PathBuf,
        /// Report path (default DIR/REPRODUCTION.md).
        #[arg(long)]
        report: Option<PathBuf>,
    },
}

#[derive(Subcommand)]
enum ExportCommand {
    /// Write a LAMMPS data file and input script (data.lammps, in.lammps) into DIR:
    /// balls, linear contacts, intact parallel bonds (bpm/rotational), planar walls
    /// (moving ones as platens at constant velocity). See VALIDATION.md for what the
    /// export keeps and drops.
    Lammps(LammpsArgs),
}

// `export lammps`: the model, the run and the output options.
#[derive(clap::Args)]
struct LammpsArgs {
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
    /// Specimens: axial strain rate of the UCS loading, 1/s (each platen at ε̇ H/2).
    #[arg(long, default_value_t = 0.1)]
    strain_rate: f64,
    /// Specimens: run until this axial strain (overrides --steps).
    #[arg(long)]
    max_strain: Option<f64>,
}

/// Where the exported model comes from: a scenario, a specimen file, or a specimen
/// built from a preset.
#[derive(clap::Args)]
struct ExportSource {
    /// A scenario TOML (its initial state).
    #[arg(long, conflicts_with_all = ["specimen", "specimen_type"])]
    scenario: Option<PathBuf>,
    /// A specimen file written by `specimen` (exported with a UCS loading).
    #[arg(long, conflicts_with = "specimen_type")]
    specimen: Option<PathBuf>,
    /// Build a Type-I or Type-II specimen (exported with a UCS loading).
    #[arg(long = "type", value_parser = spelled::<SpecimenType>())]
    specimen_type: Option<SpecimenType>,
    /// Resolution preset (with --type).
    #[arg(long, value_parser = spelled::<Resolution>(), default_value = "default")]
    resolution: Resolution,
    /// Seed of genesis (with --type).
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

enum Exported {
    World(Box<backfill_creep::World>),
    Specimen(Box<backfill_creep::specimen::genesis::Specimen>),
}

impl ExportSource {
    fn load(&self) -> Result<Exported> {
        match (&self.scenario, &self.specimen, self.specimen_type) {
            (Some(p), _, _) => Ok(Exported::World(Box::new(scenario::load(p)?.world))),
            (None, Some(f), _) => Ok(Exported::Specimen(Box::new(
                backfill_creep::specimen::genesis::load(f)?,
            ))),
            (None, None, Some(t)) => {
                let mut spec = SpecimenSpec::preset(t, self.resolution);
                spec.seed = self.seed;
                Ok(Exported::Specimen(Box::new(
                    backfill_creep::specimen::genesis::build(&spec)?,
                )))
            }
            (None, None, None) => Err(backfill_creep::Error::argument(
                "source",
                "give one of --scenario FILE, --specimen FILE or --type I|II",
            )),
        }
    }
}

/// One command: dispatch to its function.
fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Simulate(args) => cmd_simulate(args),
        Command::Specimen(args) => cmd_specimen(args),
        Command::Ucs(args) => cmd_ucs(args),
        Command::CalibratePsc(args) => cmd_calibrate_psc(args),
        Command::CalibrateStatic(args) => cmd_calibrate_static(args),
        Command::CompareCurve(args) => cmd_compare_curve(args),
        Command::Creep(args) => cmd_creep(args),
        Command::CreepLaw(cmd) => creep_law::cli::run(cmd),
        Command::Study {
            study: file,
            out,
            jobs,
            status_every,
            sitting,
            action,
        } => cmd_study(file, out, jobs, status_every, sitting, action),
        Command::Export(ExportCommand::Lammps(args)) => cmd_export_lammps(args),
    }
}

/// `simulate`: the state (a checkpoint, a specimen file or the scenario's), the run, the
/// final checkpoint if asked, and the summary line.
fn cmd_simulate(args: SimulateArgs) -> Result<()> {
    let SimulateArgs {
        scenario,
        out,
        resume,
        checkpoint: ckpt,
        specimen: from_specimen,
    } = args;
    let (mut world, run) = match (resume, from_specimen) {
        (Some(p), _) => (checkpoint::load(&p)?, scenario::load_run(&scenario)?),
        (None, Some(p)) => (
            backfill_creep::specimen::genesis::load(&p)?.world,
            scenario::load_run(&scenario)?,
        ),
        (None, None) => {
            let sc = scenario::load(&scenario)?;
            (sc.world, sc.run)
        }
    };
    let result = simulate(&mut world, &run, &out);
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

/// `specimen`: the preset with the command line's seed and rock model, built into the
/// output folder.
fn cmd_specimen(args: SpecimenArgs) -> Result<()> {
    let SpecimenArgs {
        specimen_type,
        resolution,
        seed,
        rock_model,
        materials,
        out,
    } = args;
    let mut spec = SpecimenSpec::preset(specimen_type, resolution);
    spec.seed = seed;
    material_file::apply_files(&mut spec, &materials)?;
    if let Some(m) = rock_model {
        spec.rock_model = m;
    }
    let t0 = std::time::Instant::now();
    let s = specimen::make_specimen(&spec, &out)?;
    eprintln!("{}", summary_text(&s));
    eprintln!(
        "specimen: {:.1} s wall time; files in {}",
        t0.elapsed().as_secs_f64(),
        out.display()
    );
    Ok(())
}

/// `ucs`: the specimen (a file, or a preset or homogeneous one built first), the
/// settings, the test, its files and its summary line.
fn cmd_ucs(args: UcsArgs) -> Result<()> {
    let UcsArgs {
        specimen: file,
        specimen_type,
        material,
        resolution,
        seed,
        materials,
        strain_rate,
        out,
    } = args;
    let t0 = std::time::Instant::now();
    let s = match (file, specimen_type, material) {
        (Some(f), _, _) => backfill_creep::specimen::genesis::load(&f)?,
        (None, Some(t), _) => {
            let mut spec = SpecimenSpec::preset(t, resolution);
            spec.seed = seed;
            material_file::apply_files(&mut spec, &materials)?;
            specimen::make_specimen(&spec, &out)?
        }
        (None, None, Some(m)) => {
            let mut spec = SpecimenSpec::preset(SpecimenType::I, resolution);
            material_file::apply_files(&mut spec, &materials)?;
            let mut spec = spec.into_homogeneous(m);
            spec.seed = seed;
            specimen::make_specimen(&spec, &out)?
        }
        (None, None, None) => {
            return Err(backfill_creep::Error::argument(
                "--specimen",
                "give one of --specimen FILE, --type I|II or --material cement|phyllite",
            ));
        }
    };
    let mut settings = UcsSettings::default();
    if let Some(r) = strain_rate {
        settings.strain_rate_per_s = r;
    }
    settings
        .validate("--strain-rate")
        .map_err(|e| backfill_creep::Error::argument("--strain-rate", e.to_string()))?;
    let r = run_ucs(&s, &settings)?;
    write_ucs(&r, &out)?;
    eprintln!(
        "ucs: peak {:.3} MPa at strain {:.3e}, E {:.2} GPa, Poisson {:.3}, cracks {} \
         tension + {} shear, {} steps, {:.1} s; files in {}",
        r.peak_stress_pa / 1e6,
        r.strain_at_peak,
        r.youngs_modulus_pa / 1e9,
        r.poisson_ratio,
        r.cracks_tension,
        r.cracks_shear,
        r.steps,
        t0.elapsed().as_secs_f64(),
        out.display()
    );
    Ok(())
}

/// `compare-curve`: the lab curve, the runs, the comparison's JSON and figure.
fn cmd_compare_curve(args: CompareCurveArgs) -> Result<()> {
    use backfill_creep::procedure::calibrate::curve;
    let lab = curve::load(&args.lab_curve)?;
    let names: Vec<(String, PathBuf)> = args
        .runs
        .iter()
        .map(|d| (d.display().to_string(), d.clone()))
        .collect();
    let runs: Vec<(String, &std::path::Path)> = names
        .iter()
        .map(|(n, d)| (n.clone(), d.as_path()))
        .collect();
    let cmp = curve::compare(&lab, &runs);
    if cmp.simulated.is_empty() {
        return Err(backfill_creep::Error::argument(
            "RUNS",
            format!(
                "no run with a failed creep curve; accepted: creep run folders whose run \
                 failed ({})",
                cmp.note.as_deref().unwrap_or("")
            ),
        ));
    }
    let out = args
        .out
        .unwrap_or_else(|| PathBuf::from("out/compare-curve"));
    backfill_creep::io::output::calibration::write_curve_comparison(&cmp, &out)?;
    for s in &cmp.simulated {
        eprintln!(
            "compare-curve: {}: RMS difference of eps/eps0 over t/t_f {:.4} (at t/t_f 0.5: \
             {:.4}, lab {:.4})",
            s.run, s.rms_difference, s.shape[5], cmp.lab_shape[5]
        );
    }
    if let Some(n) = &cmp.note {
        eprintln!("compare-curve: {n}");
    }
    eprintln!("compare-curve: outputs in {}", out.display());
    Ok(())
}

/// `calibrate-psc`: the base scenario, the checked settings, the calibration, and the
/// line that reports the β₂ found (or why none was).
fn cmd_calibrate_psc(args: CalibratePscArgs) -> Result<()> {
    use backfill_creep::procedure::calibrate;
    let CalibratePscArgs {
        specimen_type,
        stress_fraction,
        target_time,
        scenario: file,
        resolution,
        seeds,
        beta2,
        jobs,
        no_verify,
        other_type,
        lab,
        lab_curve,
        out,
    } = args;
    let (sc, origin) = base_scenario(file.as_deref(), false, specimen_type, resolution, None)?;
    let lab = lab.map(|p| calibrate::lab::load(&p)).transpose()?;
    let lab_curve = lab_curve
        .map(|p| -> Result<_> {
            let c = calibrate::curve::load(&p)?;
            let fr = calibrate::lab::fractions(lab.as_deref().unwrap_or(&[]));
            match c.stress_fraction {
                Some(f) if !fr.contains(&f) => Err(backfill_creep::Error::argument(
                    "--lab-curve",
                    format!(
                        "{}: its stress_fraction {f} is not among the lab record's {fr:?}; \
                         accepted: one of them (the runs compared are the verification's)",
                        p.display()
                    ),
                )),
                _ => Ok(c),
            }
        })
        .transpose()?;
    let (stress_fraction, target_time) = match &lab {
        Some(tests) => calibrate::lab::reference(tests),
        None => (
            stress_fraction.unwrap_or(0.8),
            target_time.unwrap_or(86_400.0),
        ),
    };
    let seed_list = seed_list(seeds)?;
    let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let out = out.unwrap_or_else(|| {
        PathBuf::from(format!(
            "out/calibrate-psc-type-{}-{}",
            sc.specimen.specimen_type.label(),
            format!("{:?}", sc.specimen.resolution).to_lowercase()
        ))
    });
    let set = calibrate::CalibrationSettings {
        base: sc,
        stress_fraction,
        target_time_s: target_time,
        seeds: seed_list,
        beta2_grid: beta2,
        jobs,
        verify: !no_verify,
        other_type,
        lab,
        lab_curve,
    };
    let cal = calibrate::calibrate(&set, &origin, &out)?;
    if let Some(l) = &cal.lab {
        match (&l.fitted, l.beta1_scale_verified) {
            (Some(f), Some(s)) => eprintln!(
                "calibrate-psc --lab: beta2 = {:.2} +- {:.2} and beta1 x {s:.4} (all \
                 materials) put the model's static-fatigue line on the lab's; verified at \
                 beta2 {}: see calibration.json `lab`",
                f.beta2,
                f.beta2_se,
                l.beta2_verified.unwrap_or(f64::NAN)
            ),
            _ => eprintln!(
                "calibrate-psc --lab: {}",
                l.note.as_deref().unwrap_or("see calibration.json `lab`")
            ),
        }
    }
    match (cal.beta2_at_target, cal.beta2_se) {
        (Some(b), Some(se)) => eprintln!(
            "calibrate-psc: beta2 = {b:.2} +- {se:.2} gives t_f = {:.4e} s at {} of the \
             UCS (type {}); outputs in {}",
            cal.target_time_s,
            cal.stress_fraction,
            cal.specimen_type,
            out.display()
        ),
        _ => eprintln!(
            "calibrate-psc: no beta2 found ({}); outputs in {}",
            cal.note.as_deref().unwrap_or("see calibration.json"),
            out.display()
        ),
    }
    Ok(())
}

/// `calibrate-static`: the base description, the checked settings, the calibration, its
/// files, and the line that reports the material found (an error naming the target when
/// it is out of reach).
fn cmd_calibrate_static(args: CalibrateStaticArgs) -> Result<()> {
    use backfill_creep::procedure::calibrate_static::{
        StaticCalibrationSettings, calibrate_static,
    };
    use backfill_creep::results::static_calibration::StaticTargets;
    let a = args;
    let (sc, origin) = base_scenario(a.scenario.as_deref(), false, None, a.resolution, None)?;
    let Some(base) = sc.specimen_spec(&origin)? else {
        return Err(backfill_creep::Error::argument(
            "--scenario",
            "its [specimen] names a specimen file; accepted: a preset (with materials or \
             overrides), whose material is scaled",
        ));
    };
    let seed_list = seed_list(a.seeds)?;
    let jobs = a
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let out = a.out.unwrap_or_else(|| {
        PathBuf::from(format!(
            "out/calibrate-static-{}-{}",
            a.material,
            format!("{:?}", base.resolution).to_lowercase()
        ))
    });
    let set = StaticCalibrationSettings {
        role: a.material,
        base,
        ucs: sc.ucs.clone(),
        targets: StaticTargets {
            ucs_pa: a.ucs,
            youngs_modulus_pa: a.modulus,
            poisson_ratio: a.poisson,
        },
        seeds: seed_list,
        held_out_seed: match a.held_out_seed {
            Some(0) => None,
            Some(s) => Some(s),
            None => Some(a.seeds + 1),
        },
        tolerance: a.tolerance,
        poisson_tolerance: a.poisson_tolerance,
        max_iterations: a.max_iterations,
        jobs,
    };
    let cal = calibrate_static(&set, &origin)?;
    backfill_creep::io::output::static_calibration::write_outputs(&cal, &out)?;
    let last = cal.iterates.last().expect("an iterate");
    eprintln!(
        "calibrate-static: {} after {} iterations: UCS {:.3} MPa ({:+.2} %), E {:.3} GPa \
         ({:+.2} %), Poisson {:.3} (seed sd {:.3}); held-out seed UCS {} E {}; {:.0} s; \
         material file {}",
        if cal.converged {
            "converged"
        } else {
            "NOT converged"
        },
        cal.iterates.len(),
        last.ucs_mean_pa / 1e6,
        100.0 * last.ucs_error,
        last.youngs_modulus_mean_pa / 1e9,
        100.0 * last.modulus_error,
        last.poisson_mean,
        if cal.seeds.len() > 1 {
            last.poisson_sd
        } else {
            0.0
        },
        cal.held_out_ucs_error
            .map_or("-".into(), |e| format!("{:+.2} %", 100.0 * e)),
        cal.held_out_modulus_error
            .map_or("-".into(), |e| format!("{:+.2} %", 100.0 * e)),
        cal.wall_time_s,
        out.join("material.toml").display()
    );
    if !cal.converged {
        return Err(backfill_creep::Error::argument(
            cal.unreached.as_deref().unwrap_or("--max-iterations"),
            format!(
                "{}; outputs in {}",
                cal.note.as_deref().unwrap_or_default(),
                out.display()
            ),
        ));
    }
    Ok(())
}

/// `creep`: the built-in scenario printed, or the scenario run (the one call into
/// `procedure::creep`) and its summary lines ([`print_creep_summary`]).
fn cmd_creep(args: CreepArgs) -> Result<()> {
    let CreepArgs {
        specimen_type,
        scenario: file,
        resolution,
        seed,
        out,
        print_default_scenario,
        graded,
        sitting,
    } = args;
    if print_default_scenario {
        if graded {
            print!("{}", creep_scenario::GRADED_SCENARIO);
        } else {
            print!("{}", creep_scenario::DEFAULT_SCENARIO);
        }
        return Ok(());
    }
    let (sc, origin) = base_scenario(file.as_deref(), graded, specimen_type, resolution, seed)?;
    let out = out.unwrap_or_else(|| {
        PathBuf::from(format!(
            "out/creep-{}type-{}-{}",
            if graded { "graded-" } else { "" },
            sc.specimen.specimen_type.label(),
            format!("{:?}", sc.specimen.resolution).to_lowercase()
        ))
    });
    let run = backfill_creep::procedure::creep::CreepJob::new(&sc, &origin, &out)
        .control(sitting.control())
        .run()?;
    print_creep_summary(&run.summary, &out);
    Ok(())
}

/// The three summary lines of a creep run: the outcome, the wall time by phase and the
/// equilibria, and the kinematics at the end.
fn print_creep_summary(s: &backfill_creep::results::creep::CreepSummary, out: &Path) {
    eprintln!(
        "creep: {}; time to failure {} s (PSC time), stage {}, axial strain {:.4e}, \
         lateral {:.4e}, cracks {} tension + {} shear; monitored rocks: mean lateral \
         {:.4} mm, axial {:.4} mm; {:.1} s wall time; outputs in {}",
        s.status,
        s.failure_time_s.map_or("-".into(), |t| format!("{t:.4e}")),
        s.stage_reached,
        s.axial_strain_at_end,
        s.lateral_strain_at_end,
        s.cracks.0,
        s.cracks.1,
        s.monitored_mean_lateral_m * 1e3,
        s.monitored_mean_axial_m * 1e3,
        s.wall_time_s,
        out.display()
    );
    let p = &s.phase_wall_times_s;
    eprintln!(
        "creep: wall time by phase: specimen {:.1} s, UCS {:.1} s, load {:.1} s, creep \
         {:.1} s, post-failure {:.1} s, fits {:.1} s; {} equilibria, cycles per \
         equilibrium min {} / median {} / max {}",
        p.specimen,
        p.ucs,
        p.load,
        p.creep,
        p.post_failure,
        p.fits,
        s.equilibrium.count,
        s.equilibrium.cycles_min,
        s.equilibrium.cycles_median,
        s.equilibrium.cycles_max
    );
    let k = &s.kinematics_at_end;
    eprintln!(
        "creep: at the end ({}): joint slip {:.4} mm, opening {:.4} mm, dilatancy \
         {:.1} deg: {}; lower-half rocks move out {:.4} mm, lateral surface {:.4} mm",
        k.at,
        k.slip_m * 1e3,
        k.opening_m * 1e3,
        k.dilatancy_angle_deg,
        k.mode,
        k.lower_rocks_radial_m * 1e3,
        k.surface_radial_m * 1e3
    );
}

/// `export lammps`: the model ([`ExportSource::load`]), the export (a specimen's run
/// length from `--max-strain` if given), and the summary with its notes.
fn cmd_export_lammps(args: LammpsArgs) -> Result<()> {
    let LammpsArgs {
        source,
        out,
        steps,
        dt,
        max_radius_classes,
        output_every,
        dump_every,
        one_fix_per_wall,
        strain_rate,
        max_strain,
    } = args;
    let mut opts = lammps::ExportOptions {
        steps,
        dt,
        max_radius_classes,
        output_every,
        dump_every,
        wall_fix_per_type: !one_fix_per_wall,
        header: Vec::new(),
    };
    let s = match source.load()? {
        Exported::World(world) => {
            if max_strain.is_some() {
                return Err(backfill_creep::Error::argument(
                    "--max-strain",
                    "only with a specimen (--specimen or --type)",
                ));
            }
            lammps::export(&world, &opts, &out)?
        }
        Exported::Specimen(sp) => {
            if let Some(e) = max_strain {
                opts.steps = lammps::specimen_steps(&sp, strain_rate, e, dt)?;
            }
            lammps::export_specimen(&sp, strain_rate, &opts, &out)?
        }
    };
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

fn print_verdicts(j: &backfill_creep::study::StudyJson) {
    for f in &j.findings {
        eprintln!(
            "study: {} ({} reading): {}: {}",
            f.id, f.reading, f.claim, f.verdict
        );
    }
}

/// `study` and its actions: run, plan, collect, report.
fn cmd_study(
    file: Option<PathBuf>,
    out: Option<PathBuf>,
    jobs: Option<usize>,
    status_every: f64,
    sitting: SittingArgs,
    action: Option<StudyCommand>,
) -> Result<()> {
    use backfill_creep::study;
    match action {
        None => {
            let (Some(file), Some(out)) = (file, out) else {
                return Err(backfill_creep::Error::argument(
                    "study",
                    "give STUDY.toml --out DIR, or one of plan, collect, report",
                ));
            };
            if jobs == Some(0) {
                return Err(backfill_creep::Error::argument(
                    "--jobs",
                    "0 is out of range; accepted: 1 or more",
                ));
            }
            let j = study::run_study_controlled(
                &file,
                &out,
                jobs,
                &sitting.control(),
                Some(std::time::Duration::from_secs_f64(status_every)),
            )?;
            print_verdicts(&j);
            eprintln!(
                "study: {} of {} cases in {}/study.csv; `backfill-creep study report {}` \
                 writes the report",
                j.rows.len(),
                j.cases_total,
                out.display(),
                out.display()
            );
            Ok(())
        }
        Some(StudyCommand::Plan { study: file, out }) => {
            let s = study::spec::load(&file)?;
            let n = study::plan::plan(&s, &out)?;
            eprintln!(
                "study plan: {n} cases in {dir}/jobs.tsv; on the cluster, from {dir}: \
                 sbatch --array=0-{} slurm.sh; then backfill-creep study collect {dir}",
                n.saturating_sub(1),
                dir = out.display()
            );
            Ok(())
        }
        Some(StudyCommand::Collect { dir }) => {
            let j = study::collect(&dir)?;
            print_verdicts(&j);
            eprintln!(
                "study collect: {} of {} cases finished{}; {}/study.csv",
                j.rows.len(),
                j.cases_total,
                if j.missing.is_empty() {
                    String::new()
                } else {
                    format!(" (not finished: {})", j.missing.join(", "))
                },
                dir.display()
            );
            Ok(())
        }
        Some(StudyCommand::Power { dir }) => {
            print!("{}", study::power::section_of_folder(&dir)?);
            Ok(())
        }
        Some(StudyCommand::Report { dir, report }) => {
            let s = study::load_folder(&dir)?;
            let j = study::aggregate(&s, &dir)?;
            let p = study::report::write_report(&s, &j, &dir, report.as_deref())?;
            print_verdicts(&j);
            eprintln!("study report: {}", p.display());
            Ok(())
        }
    }
}

fn main() {
    if let Err(e) = run(Cli::parse()) {
        match e {
            // Stopped on request with a checkpoint: EX_TEMPFAIL, "try again".
            backfill_creep::Error::Interrupted { .. }
            | backfill_creep::Error::StudyPaused { .. } => {
                eprintln!("stopped: {e}");
                std::process::exit(75);
            }
            _ => {
                eprintln!("error: {e}");
                std::process::exit(1);
            }
        }
    }
}

/// The creep scenario a command starts from: the file, or the built-in default (the
/// graded preset with `graded`), with the command line's type, resolution and seed
/// applied; and its name for error messages.
/// Seeds 1 to `n` of a calibration's `--seeds N` (1 to 1000).
fn seed_list(n: u64) -> Result<Vec<u64>> {
    if n == 0 || n > 1000 {
        return Err(backfill_creep::Error::argument(
            "--seeds",
            format!("{n} is out of range; accepted: 1 to 1000"),
        ));
    }
    Ok((1..=n).collect())
}

fn base_scenario(
    file: Option<&std::path::Path>,
    graded: bool,
    specimen_type: Option<SpecimenType>,
    resolution: Option<Resolution>,
    seed: Option<u64>,
) -> Result<(creep_scenario::CreepScenario, String)> {
    let (mut sc, origin) = match file {
        Some(f) => (creep_scenario::load(f)?, f.display().to_string()),
        None if graded => (
            creep_scenario::CreepScenario::graded_scenario(),
            "<graded scenario>".to_string(),
        ),
        None => (
            creep_scenario::CreepScenario::default_scenario(),
            "<default scenario>".to_string(),
        ),
    };
    if let Some(t) = specimen_type {
        sc.specimen.specimen_type = t;
    }
    if let Some(r) = resolution {
        sc.specimen.resolution = r;
    }
    if let Some(s) = seed {
        sc.specimen.seed = s;
    }
    Ok((sc, origin))
}
