//! The `creep-law` subcommand: `eval` prints CSV `t,strain,strain_rate`; `fit` prints JSON.

use crate::creep_law::fit::{self, Curve, FitOptions, Weights};
use crate::creep_law::graded;
use crate::creep_law::history::{StressHistory, check_times};
use crate::creep_law::models::{Model, Params};
use crate::error::{Error, Result};
use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use std::path::PathBuf;

/// `backfill-creep creep-law ...`
#[derive(Debug, clap::Subcommand)]
pub enum CreepLawCommand {
    /// Evaluate a creep law: prints CSV `t,strain,strain_rate` (17 significant digits).
    Eval {
        /// The model.
        #[arg(long, value_parser = model_parser())]
        model: Model,
        /// A parameter, NAME=VALUE (repeat for every parameter of the model).
        #[arg(long = "param", value_name = "NAME=VALUE")]
        params: Vec<String>,
        /// Constant stress applied at t = 0.
        #[arg(long, allow_hyphen_values = true, conflicts_with = "stages")]
        stress: Option<String>,
        /// Graded loading: S1@T1,S2@T2,... (stress S_i from time T_i on; T1 = 0).
        #[arg(long)]
        stages: Option<String>,
        /// Times T1,T2,... (strictly increasing, non-negative).
        #[arg(long, allow_hyphen_values = true)]
        times: String,
    },
    /// Fit a creep law to data: prints a JSON report.
    Fit {
        /// CSV file with columns `t` and `strain` (and optionally `stress`).
        data: PathBuf,
        /// The model.
        #[arg(long, value_parser = model_parser())]
        model: Model,
        /// Constant stress of the record (not needed, and ignored, when the file has a `stress`
        /// column: its rows are grouped by stress level into curves).
        #[arg(long, allow_hyphen_values = true, conflicts_with = "stages")]
        stress: Option<String>,
        /// A held parameter, NAME=VALUE (repeatable).
        #[arg(long = "fix", value_name = "NAME=VALUE")]
        fix: Vec<String>,
        /// Residual weighting.
        #[arg(long, value_parser = weights_parser(), default_value = Weights::Relative.name())]
        weights: Weights,
        /// Fit one graded record: S1@T1,S2@T2,...
        #[arg(long)]
        stages: Option<String>,
    },
}

/// A value parser accepting exactly the names of `values` (listed with their `help` lines in
/// `--help` and in the error for any other value), each converted with `T`'s
/// [`std::str::FromStr`].
fn named<T>(
    values: &[T],
    name: fn(T) -> &'static str,
    help: fn(T) -> &'static str,
) -> impl TypedValueParser<Value = T>
where
    T: Copy + std::str::FromStr + Send + Sync + 'static,
    T::Err: Into<Box<dyn std::error::Error + Send + Sync + 'static>>,
{
    PossibleValuesParser::new(
        values
            .iter()
            .map(|&v| PossibleValue::new(name(v)).help(help(v))),
    )
    .try_map(|s| s.parse::<T>())
}

/// `--model`: the names of [`Model::name`].
fn model_parser() -> impl TypedValueParser<Value = Model> {
    named(&Model::ALL, Model::name, model_help)
}

/// `--weights`: the names of [`Weights::name`].
fn weights_parser() -> impl TypedValueParser<Value = Weights> {
    named(&Weights::ALL, Weights::name, weights_help)
}

/// One line on each model for `--help`.
fn model_help(model: Model) -> &'static str {
    match model {
        Model::Eq2 => "Stationary Nishihara model, eq (2)",
        Model::Eq7 => {
            "Eq (7) with the `t^alpha` of eq (4) restored in the third term (consistent form; \
             default)"
        }
        Model::Eq7Printed => {
            "Eq (7) exactly as printed: third exponent `-E3 t / (eta30 alpha)`. For comparison \
             only"
        }
        Model::Eq7Ode => {
            "Both non-stationary elements solved from their differential equations (Kelvin \
             element per eq (3)-(4); viscoplastic element from `de/dt = <s - s_f>/eta4(t)`, eq \
             (5))"
        }
    }
}

/// One line on each weighting for `--help`.
fn weights_help(weights: Weights) -> &'static str {
    match weights {
        Weights::Relative => "`w_i = 1/|y_i|`: relative residuals",
        Weights::Absolute => "`w_i = 1`: absolute residuals",
        Weights::Interval => {
            "`w_i^2` = the time the point stands for (half the interval to each neighbour, the \
             trapezoid rule), normalised to mean 1; a point at `t = 0` gets 1. chi2 is then the \
             time integral of the squared residual (over the mean interval), however the curve is \
             sampled. See [`interval_weights_squared`]"
        }
    }
}

fn number(name: &str, s: &str) -> Result<f64> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| Error::argument(name, format!("`{s}` is not a number")))?;
    if !v.is_finite() {
        return Err(Error::argument(name, format!("must be finite, got `{s}`")));
    }
    Ok(v)
}

fn pairs(flag: &str, items: &[String]) -> Result<Vec<(String, f64)>> {
    items
        .iter()
        .map(|it| {
            let (n, v) = it
                .split_once('=')
                .ok_or_else(|| Error::argument(flag, format!("expected NAME=VALUE, got `{it}`")))?;
            let n = n.trim();
            Ok((n.to_string(), number(n, v)?))
        })
        .collect()
}

fn parse_stages(s: &str) -> Result<StressHistory> {
    let mut v = Vec::new();
    for item in s.split(',') {
        let (a, b) = item
            .split_once('@')
            .ok_or_else(|| Error::argument("stages", format!("expected S@T, got `{item}`")))?;
        v.push((number("stages", a)?, number("stages", b)?));
    }
    StressHistory::staged(&v)
}

fn history(stress: Option<&str>, stages: Option<&str>) -> Result<Option<StressHistory>> {
    match (stress, stages) {
        (Some(s), None) => Ok(Some(StressHistory::constant(number("stress", s)?)?)),
        (None, Some(st)) => Ok(Some(parse_stages(st)?)),
        (None, None) => Ok(None),
        (Some(_), Some(_)) => Err(Error::argument(
            "stress",
            "give either --stress or --stages, not both",
        )),
    }
}

/// A number with 17 significant digits (`inf`, `-inf` where infinite).
pub fn fmt17(x: f64) -> String {
    if x.is_infinite() {
        if x > 0.0 { "inf".into() } else { "-inf".into() }
    } else {
        format!("{x:.16e}")
    }
}

/// Write to stdout; a closed pipe (`| head`) ends output quietly instead of panicking.
fn emit(text: &str) -> Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(Error::io("<stdout>", e)),
    }
}

/// Run a `creep-law` subcommand.
pub fn run(cmd: CreepLawCommand) -> Result<()> {
    match cmd {
        CreepLawCommand::Eval {
            model,
            params,
            stress,
            stages,
            times,
        } => {
            let pv = pairs("param", &params)?;
            let pr: Vec<(&str, f64)> = pv.iter().map(|(n, v)| (n.as_str(), *v)).collect();
            let params = Params::from_pairs(model, &pr)?;
            let hist = history(stress.as_deref(), stages.as_deref())?.ok_or_else(|| {
                Error::argument("stress", "give --stress S or --stages S1@T1,...")
            })?;
            let times: Vec<f64> = times
                .split(',')
                .map(|t| number("times", t))
                .collect::<Result<_>>()?;
            let rows = graded::responses(&params, &hist, &times)?;
            let mut out = String::from("t,strain,strain_rate\n");
            for r in rows {
                out.push_str(&format!(
                    "{},{},{}\n",
                    fmt17(r.t),
                    fmt17(r.strain),
                    fmt17(r.strain_rate)
                ));
            }
            emit(&out)
        }
        CreepLawCommand::Fit {
            data,
            model,
            stress,
            fix,
            weights,
            stages,
        } => {
            let hist = history(stress.as_deref(), stages.as_deref())?;
            let curves = read_curves(&data, hist)?;
            let options = FitOptions {
                fixed: pairs("fix", &fix)?,
                weights,
                ..FitOptions::default()
            };
            let report = fit::fit(model, &curves, &options)?;
            let json = serde_json::to_string_pretty(&report)
                .map_err(|e| Error::argument("fit", format!("cannot serialise report: {e}")))?;
            emit(&format!("{json}\n"))
        }
    }
}

/// Read a creep-data CSV: columns `t`, `strain` (required) and `stress` (optional; rows are
/// grouped by stress level into constant-stress curves from t = 0). Without a `stress` column
/// the given `history` applies to all rows.
pub fn read_curves(path: &std::path::Path, history: Option<StressHistory>) -> Result<Vec<Curve>> {
    let shown = path.display().to_string();
    let data_err = |m: String| Error::Data {
        path: shown.clone(),
        message: m,
    };
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(file);
    let headers = rdr
        .headers()
        .map_err(|e| data_err(format!("cannot read the header: {e}")))?
        .clone();
    let col = |name: &str| headers.iter().position(|h| h == name);
    let it = col("t").ok_or_else(|| data_err("no `t` column in the header".into()))?;
    let is = col("strain").ok_or_else(|| data_err("no `strain` column in the header".into()))?;
    let isig = col("stress");
    let mut groups: Vec<(f64, Vec<f64>, Vec<f64>)> = Vec::new();
    for (row, rec) in rdr.records().enumerate() {
        let line = row + 2;
        let rec = rec.map_err(|e| data_err(format!("line {line}: {e}")))?;
        let get = |i: usize, name: &str| -> Result<f64> {
            let s = rec.get(i).unwrap_or("");
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    data_err(format!(
                        "line {line}: column `{name}`: `{s}` is not a finite number"
                    ))
                })
        };
        let t = get(it, "t")?;
        let y = get(is, "strain")?;
        let sig = match isig {
            Some(i) => get(i, "stress")?,
            None => 0.0,
        };
        match groups.iter_mut().find(|g| g.0 == sig) {
            Some(g) => {
                g.1.push(t);
                g.2.push(y);
            }
            None => groups.push((sig, vec![t], vec![y])),
        }
    }
    if groups.is_empty() {
        return Err(data_err("no data rows".into()));
    }
    let mut curves = Vec::new();
    for (sig, times, strains) in groups {
        let hist = match (isig, &history) {
            // the column defines the curves; a --stress given as well is not needed
            (Some(_), None) => StressHistory::constant(sig)?,
            (Some(_), Some(h)) if h.stages().len() == 1 => StressHistory::constant(sig)?,
            (Some(_), Some(_)) => {
                return Err(Error::argument(
                    "stages",
                    "the data file has a `stress` column (constant-stress curves); --stages \
                     fits one graded record from a file without a `stress` column",
                ));
            }
            (None, Some(h)) => h.clone(),
            (None, None) => {
                return Err(Error::argument(
                    "stress",
                    "give --stress S or --stages S1@T1,... (the data file has no `stress` column)",
                ));
            }
        };
        check_times(&times).map_err(|e| data_err(format!("stress {sig}: {e}")))?;
        curves.push(Curve::new(hist, times, strains)?);
    }
    Ok(curves)
}
