//! Errors of the runner: what the science can refuse ([`CalibrationError`]), what a
//! ledger folder can refuse ([`LedgerError`]), outputs that cannot be written
//! ([`OutputError`]), and the runner's own: input files, the command line's thread count,
//! runs spread over ranks.

use mesodem_calibration::CalibrationError;
use mesodem_outputs::OutputError;

use crate::ledger::refusal::LedgerError;

/// What can go wrong when pipelines are run, resumed, spread over ranks and written out.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunnerError {
    /// The science refused a value or failed ([`CalibrationError`]). A failure of a
    /// ledger that reached the science through its store ([`CalibrationError::Store`]) is
    /// not here but in its own variant: [`From<CalibrationError>`] takes it back out.
    #[error(transparent)]
    Calibration(CalibrationError),
    /// A ledger folder cannot be used (nothing to resume, another format, changed inputs, a
    /// damaged entry).
    #[error(transparent)]
    Ledger(#[from] LedgerError),
    /// An output could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// An input file could not be read or parsed.
    #[error("cannot read {path}: {message}")]
    Input {
        /// The file.
        path: String,
        /// The reason.
        message: String,
    },
    /// The thread count is not admissible.
    #[error("--threads {value}: at least 1 worker thread is needed")]
    Threads {
        /// The count given.
        value: usize,
    },
    /// The ranks per decomposed run are not admissible: none, or not a divisor of the ranks
    /// the job was started with.
    #[error(
        "--ranks-per-run {ranks_per_run}: the {ranks} rank(s) started must be a positive multiple of it"
    )]
    RanksPerRun {
        /// The ranks per run given.
        ranks_per_run: usize,
        /// The ranks the job has.
        ranks: usize,
    },
    /// One run of a set spread over ranks failed (`distribution`); the others finished.
    #[error("run `{run}` failed on rank {rank}: {message}")]
    RunFailed {
        /// The run (mixture and genesis seed).
        run: String,
        /// The rank that ran it.
        rank: usize,
        /// Its error.
        message: String,
    },
    /// Ranks could not exchange their results (an undecodable or inconsistent message).
    #[error("rank {rank}: {message}")]
    Distribution {
        /// The rank concerned.
        rank: usize,
        /// What went wrong.
        message: String,
    },
}

/// Result alias of the crate.
pub type Result<T, E = RunnerError> = std::result::Result<T, E>;

impl From<CalibrationError> for RunnerError {
    /// The science's error, with a runner error that went through a run store (the
    /// ledger's, [`CalibrationError::Store`]) taken back out.
    fn from(e: CalibrationError) -> Self {
        match e {
            CalibrationError::Store(inner) => match inner.downcast::<RunnerError>() {
                Ok(r) => *r,
                Err(other) => Self::Calibration(CalibrationError::Store(other)),
            },
            e => Self::Calibration(e),
        }
    }
}

/// The errors of the crates below the calibration, as the calibration's.
macro_rules! through_calibration {
    ($($t:ty),*) => {$(
        impl From<$t> for RunnerError {
            fn from(e: $t) -> Self {
                Self::Calibration(e.into())
            }
        }
    )*};
}

through_calibration!(
    mesodem_core::InvalidValue,
    mesodem_indentation::IndentationError,
    mesodem_packing::PackingError,
    mesodem_protocols::ProtocolError
);

impl RunnerError {
    /// [`Self::Input`]: `path` (a file, or where a text came from) could not be read or
    /// parsed, for `message`.
    pub fn input(path: impl std::fmt::Display, message: impl std::fmt::Display) -> Self {
        Self::Input {
            path: path.to_string(),
            message: message.to_string(),
        }
    }

    /// [`OutputError::Write`]: `path` could not be written, for `message`.
    pub fn output(path: &std::path::Path, message: impl std::fmt::Display) -> Self {
        Self::Output(OutputError::write(path, message))
    }

    /// This error as the science's, for a run store's method ([`CalibrationError::Store`]
    /// unless it is the science's own): what [`From<CalibrationError>`] undoes.
    #[must_use]
    pub fn into_store_error(self) -> CalibrationError {
        match self {
            Self::Calibration(e) => e,
            other => CalibrationError::Store(Box::new(other)),
        }
    }
}

/// The text of the input file `path`; one that cannot be read is [`RunnerError::Input`]
/// naming it.
pub(crate) fn read_input(path: &std::path::Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|e| RunnerError::input(path.display(), e))
}
