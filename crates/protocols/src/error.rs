//! Errors of the protocols crate.

use mesodem_core::InvalidValue;
use mesodem_packing::PackingError;
use mesodem_scene::SceneError;

/// What can go wrong when a virtual laboratory test is configured or run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ProtocolError {
    /// A configuration field lies outside its admissible set (NaN and ±∞ included); the name is
    /// the dotted field name, as in the TOML file (`run.damping`).
    #[error(transparent)]
    Invalid(#[from] InvalidValue),
    /// A configuration field that must not be empty is empty.
    #[error("config field `{field}` is empty: a file path is needed")]
    EmptyPath {
        /// Dotted field name, as in the TOML file (`run.checkpoint.path`).
        field: &'static str,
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
    /// The lateral-strain servo of a compression test cannot derive its gains from the axial
    /// branch before its switch ([`crate::servo_control`]).
    #[error(
        "servo control: the {what} over the axial branch (samples {from} to {to}, from half the switch stress to the switch) is {value}, not positive and finite; sample more often or set the switch stress higher"
    )]
    ServoSetup {
        /// The quantity.
        what: &'static str,
        /// Its value.
        value: f64,
        /// First sample of the window.
        from: usize,
        /// Last sample of the window (the switch).
        to: usize,
    },
    /// The samples of a servo-controlled compression test are too far apart to resolve the
    /// specimen's first axial mode, which the servo's gauge filter must span with at least
    /// three samples ([`crate::servo_control`]).
    #[error(
        "servo control: samples every {interval} s do not resolve the specimen's first axial mode (period {mode_period} s); sample at least twice per period (lower run.sample_every)"
    )]
    ServoSampling {
        /// The sampling interval, `run.sample_every` time steps (s).
        interval: f64,
        /// The first axial mode's period T₁ = 2H₀/c (s).
        mode_period: f64,
    },
    /// The confinement stage of a biaxial test did not bring every wall to σ₃ within its
    /// tolerance, balanced, within its step cap ([`crate::BiaxialConfig`]).
    #[error(
        "biaxial confinement: after {steps} steps (confinement_max_steps) the walls read up to {error} × σ3 = {target} Pa off the target at balanced ratio {ratio}; raise confinement_max_steps or loosen confinement_tolerance / confinement_balance"
    )]
    NotConfined {
        /// Steps run.
        steps: u64,
        /// The confining stress σ₃ (Pa).
        target: f64,
        /// Largest |σ − σ₃|/σ₃ over the four walls at the end (-).
        error: f64,
        /// Balanced ratio at the end.
        ratio: f64,
    },
    /// The scene failed to build or diverged.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// The specimen is malformed (its own validation, or its genesis, failed).
    #[error(transparent)]
    Packing(#[from] PackingError),
    /// A trajectory store was used for a run it cannot serve.
    #[error(transparent)]
    Reuse(#[from] crate::reuse_error::ReuseError),
}
