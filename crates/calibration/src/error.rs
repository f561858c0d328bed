//! Errors of the calibration crate: the science's own (invalid values, numerics, a stage
//! without its input, a DEM run without its stop rule) and those of the crates it runs on
//! (indentation, packing, protocols, contact). Reading and writing files, MPI and the command
//! line are `mesodem-runner`'s (`RunnerError`), writing the outputs `mesodem-outputs`'s.

use mesodem_indentation::IndentationError;
use mesodem_packing::PackingError;
use mesodem_protocols::ProtocolError;

/// What can go wrong in the calibration pipeline (module doc).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CalibrationError {
    /// A target, preset or stage value lies outside its admissible set (NaN and ±∞ included).
    #[error(transparent)]
    Invalid(#[from] mesodem_core::InvalidValue),
    /// A text field that must not be empty (a preset's name) is empty.
    #[error("`{field}` is empty: a non-empty name is needed")]
    EmptyName {
        /// Field name.
        field: &'static str,
    },
    /// Two targets contradict each other (e.g. a flexural strength at or above the compressive
    /// strength, or a failure-strain interval with its ends reversed).
    #[error("inconsistent targets: {field} = {value} must be below {other} = {limit}")]
    InconsistentTargets {
        /// The quantity that must be smaller.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The quantity that bounds it.
        other: &'static str,
        /// The bound.
        limit: f64,
    },
    /// The interval given to a bracketing root finder does not bracket the target.
    #[error(
        "the interval [{lower}, {upper}] does not bracket the target {target}: responses {response_lower} and {response_upper}"
    )]
    NotBracketed {
        /// Lower end of the interval (parameter, SI).
        lower: f64,
        /// Upper end of the interval.
        upper: f64,
        /// Target response.
        target: f64,
        /// Response at the lower end.
        response_lower: f64,
        /// Response at the upper end.
        response_upper: f64,
    },
    /// The response evaluated at a parameter was NaN or infinite.
    #[error("the response at parameter {parameter} is not finite ({value})")]
    NonFiniteResponse {
        /// The parameter.
        parameter: f64,
        /// The response.
        value: f64,
    },
    /// The root finder stopped without meeting its tolerance.
    #[error("the root finder stopped after {iterations} iterations without meeting its tolerance")]
    NotConverged {
        /// Iterations run.
        iterations: u64,
    },
    /// The indentation data gave no usable (c, φ) pair.
    #[error("the indentation inversion gave no admissible (c, phi) pair: {reason}")]
    EmptyFamily {
        /// Why.
        reason: String,
    },
    /// Too few indents to invert.
    #[error("{found} indents given; the inversion needs at least {required}")]
    TooFewIndents {
        /// Indents given.
        found: usize,
        /// Indents required.
        required: usize,
    },
    /// A stage needs the result of an earlier stage that is missing or empty.
    #[error("stage `{stage}` needs {what}")]
    MissingInput {
        /// The stage.
        stage: &'static str,
        /// What it needs.
        what: &'static str,
    },
    /// A protocol run (flexure, compression, tension) stopped at its step cap.
    #[error("{protocol} run stopped at its step cap of {max_steps} steps before its stop rule")]
    RunNotFinished {
        /// Which protocol.
        protocol: &'static str,
        /// The cap.
        max_steps: u64,
    },
    /// The static elastic solve of a bonded network failed (singular or non-physical).
    #[error("static elastic solve of {dofs} unknowns failed: {message}")]
    ElasticSolve {
        /// Unknowns of the system.
        dofs: usize,
        /// What went wrong.
        message: String,
    },
    /// A protocol run recorded no curve point, so it has no peak.
    #[error("{protocol} run recorded no peak")]
    NoPeak {
        /// Which protocol.
        protocol: &'static str,
    },
    /// A part of the pipeline that does not work on decomposed runs yet (issue 30,
    /// `--ranks-per-run`; [`crate::RunRanks`]): watched runs (VTK frames), trajectory reuse,
    /// the lab tests, or a pipeline whose settings and runs disagree on decomposition.
    #[error("{what} cannot be combined with decomposed runs (--ranks-per-run) yet")]
    NotDecomposable {
        /// What.
        what: &'static str,
    },
    /// A run store ([`crate::RunStore`]: the ledger of `mesodem-runner`) failed: a
    /// damaged entry, a changed input, a file it cannot write. The store's own error, which
    /// its caller can take back out (`downcast` on the box).
    #[error(transparent)]
    Store(Box<dyn std::error::Error + Send + Sync>),
    /// The indentation crate failed.
    #[error(transparent)]
    Indentation(#[from] IndentationError),
    /// Specimen genesis failed.
    #[error(transparent)]
    Packing(#[from] PackingError),
    /// A protocol failed.
    #[error(transparent)]
    Protocol(#[from] ProtocolError),
    /// The contact law refused its parameters.
    #[error(transparent)]
    Contact(#[from] mesodem_contact::ContactError),
}

/// Result alias of the crate.
pub type Result<T, E = CalibrationError> = std::result::Result<T, E>;
