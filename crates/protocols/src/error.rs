//! Errors of the protocols crate.

use mesodem_scene::SceneError;

/// What can go wrong when a virtual laboratory test is configured or run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ProtocolError {
    /// A configuration field lies outside its admissible range.
    #[error("config field `{field}` = {value} is outside the admissible range {range}")]
    InvalidConfig {
        /// Dotted field name, as in the TOML file (`run.damping`).
        field: &'static str,
        /// Offending value.
        value: f64,
        /// Admissible range, in interval notation.
        range: &'static str,
    },
    /// A TOML configuration could not be parsed.
    #[error("cannot parse the TOML configuration: {message}")]
    Toml {
        /// The parser's message (names the line and the key).
        message: String,
    },
    /// A configuration file could not be read.
    #[error("cannot read {path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// The specimen cannot be tested (empty, invalid outline, inconsistent contacts).
    #[error("invalid specimen: {message}")]
    InvalidSpecimen {
        /// What is wrong.
        message: String,
    },
    /// A gauge or measurement region selected no particle (or no contact).
    #[error("gauge `{gauge}` is empty: no particle or contact lies in it")]
    EmptyGauge {
        /// Name of the gauge.
        gauge: &'static str,
    },
    /// A measured quantity became NaN or infinite.
    #[error("measured {quantity} is not finite ({value}) at step {step}")]
    NonFinite {
        /// The quantity.
        quantity: &'static str,
        /// Its value.
        value: f64,
        /// Step of the measurement.
        step: u64,
    },
    /// The test hit its step cap before its stop rule (only from
    /// [`Measurements::require_finished`](crate::Measurements::require_finished)).
    #[error("the test stopped at its step cap of {max_steps} steps before its stop rule")]
    NotFinished {
        /// The cap.
        max_steps: u64,
    },
    /// A checkpoint cannot be used (corrupt, of another run, inconsistent).
    #[error("checkpoint {path}: {source}")]
    Checkpoint {
        /// The checkpoint file.
        path: String,
        /// What is wrong with it.
        source: crate::CheckpointError,
    },
    /// The scene failed to build or diverged.
    #[error(transparent)]
    Scene(#[from] SceneError),
}

/// Checks `lo ≤ value ≤ hi` (finite), naming the field and `range` otherwise.
pub(crate) fn in_range(
    field: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    range: &'static str,
) -> Result<f64, ProtocolError> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(value)
    } else {
        Err(ProtocolError::InvalidConfig {
            field,
            value,
            range,
        })
    }
}

/// Checks `value` finite and > 0.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<f64, ProtocolError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ProtocolError::InvalidConfig {
            field,
            value,
            range: "(0, ∞)",
        })
    }
}

/// Checks an open unit interval (0, 1).
pub(crate) fn fraction(field: &'static str, value: f64) -> Result<f64, ProtocolError> {
    if value.is_finite() && value > 0.0 && value < 1.0 {
        Ok(value)
    } else {
        Err(ProtocolError::InvalidConfig {
            field,
            value,
            range: "(0, 1)",
        })
    }
}
