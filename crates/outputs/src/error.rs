//! Errors of the outputs: a file that cannot be written, or a run replayed for its VTK series
//! that failed or came out differently.

use mesodem_calibration::CalibrationError;

/// What can go wrong when a pipeline's outputs are written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OutputError {
    /// An output could not be written.
    #[error("cannot write {path}: {message}")]
    Write {
        /// The file.
        path: String,
        /// The reason.
        message: String,
    },
    /// A run replayed for its series failed ([`crate::write_series`]).
    #[error(transparent)]
    Calibration(#[from] CalibrationError),
}

/// Result alias of the crate.
pub type Result<T, E = OutputError> = std::result::Result<T, E>;

impl OutputError {
    /// [`Self::Write`]: `path` could not be written, for `message`.
    pub fn write(path: &std::path::Path, message: impl std::fmt::Display) -> Self {
        Self::Write {
            path: path.display().to_string(),
            message: message.to_string(),
        }
    }
}
