//! The crate's one error type.
//!
//! Every failure a user can cause or meet names what went wrong precisely:
//! a scenario error names the file, the field and the accepted range; an
//! instability names the step, the time and what went non-physical.

use std::path::PathBuf;

/// Errors of backfill-creep.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A scenario (or other input file) field is missing, unknown or out of range.
    #[error("{file}: field `{field}`: {message}")]
    Scenario {
        /// The file the field came from (or `<built-in>`).
        file: String,
        /// Dotted path of the field, e.g. `balls[3].radius_m`.
        field: String,
        /// What is wrong and what is accepted.
        message: String,
    },
    /// A command-line argument or an API argument is out of range.
    #[error("invalid argument `{name}`: {message}")]
    Argument {
        /// The argument's name.
        name: String,
        /// What is wrong and what is accepted.
        message: String,
    },
    /// The simulation became non-physical (non-finite state or runaway energy).
    #[error("unstable at step {step} (t = {time:e} s): {what}")]
    Instability {
        /// The step at which the instability was detected.
        step: u64,
        /// DEM time at that step, seconds.
        time: f64,
        /// What went wrong and a hint.
        what: String,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A data file could not be parsed or holds invalid data.
    #[error("{path}: {message}")]
    Data {
        /// The file (or `<stdin>`).
        path: String,
        /// What is wrong.
        message: String,
    },
    /// A run stopped on request (`--stop-after`) after writing a checkpoint; running
    /// the same command again resumes it.
    #[error(
        "stopped at PSC time {psc_time_s:e} s after {wall_s:.0} s of wall time; checkpoint \
         written to {checkpoint}: run the same command again to resume"
    )]
    Interrupted {
        /// The checkpoint file.
        checkpoint: PathBuf,
        /// PSC time reached, s.
        psc_time_s: f64,
        /// Wall time of the run so far (all sittings), s.
        wall_s: f64,
    },
    /// A study stopped on request (`--stop-after`): its unfinished cases resume (each
    /// from its checkpoint) when the same command runs again.
    #[error(
        "{count} case(s) not finished at --stop-after (paused with a checkpoint or not \
         started): {names}; run the same command again to resume"
    )]
    StudyPaused {
        /// How many cases.
        count: usize,
        /// Their names.
        names: String,
    },
}

impl Error {
    /// A scenario field error.
    pub fn scenario(file: &str, field: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Scenario {
            file: file.to_string(),
            field: field.into(),
            message: message.into(),
        }
    }

    /// An argument error.
    pub fn argument(name: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Argument {
            name: name.into(),
            message: message.into(),
        }
    }

    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}

/// Result with the crate's error type.
pub type Result<T> = std::result::Result<T, Error>;
