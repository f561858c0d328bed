//! The crate's error type: every failure on user input is one of these variants.

use crate::segment::{Segment, SegmentSource};
use mesodem_core::InvalidValue;

/// Everything that can go wrong in `mesodem-indentation`.
///
/// Reader errors name the line (1-based) and column; parameter errors name the value and the
/// limit it broke; analysis failures (a curve that cannot be fitted) name the reason so that a
/// grid report can record it per indent.
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IndentationError {
    /// A file or folder could not be read or written.
    #[error("I/O error on {path}: {message}")]
    Io {
        /// The path involved.
        path: String,
        /// The operating-system message.
        message: String,
    },
    /// The input holds no text at all (or only blank lines).
    #[error("the input is empty")]
    Empty,
    /// No line could be recognised as a header naming a depth and a load column.
    #[error("no header row naming a depth and a load column in the first {lines_scanned} lines")]
    NoHeader {
        /// How many non-blank lines were inspected.
        lines_scanned: usize,
    },
    /// The header lacks a column for the named quantity.
    #[error("no {quantity} column in header")]
    MissingColumn {
        /// "depth", "load" or "time".
        quantity: &'static str,
    },
    /// A column's unit is not one the reader knows.
    #[error("column '{column}': unknown unit '{unit}'")]
    UnknownUnit {
        /// The header text of the column.
        column: String,
        /// The unit text found.
        unit: String,
    },
    /// A column's unit is of the wrong dimension (for example a depth in volts).
    #[error("column '{column}': unit '{unit}' is not a {expected} unit")]
    WrongUnit {
        /// The header text of the column.
        column: String,
        /// The unit text found.
        unit: String,
        /// The dimension the column needs ("length", "force", "time").
        expected: &'static str,
    },
    /// A column carries no unit and none was assumed.
    #[error("column '{column}' has no unit in brackets or parentheses")]
    MissingUnit {
        /// The header text of the column.
        column: String,
    },
    /// A data field is not a number.
    #[error("line {line}, column {column}: '{text}' is not a number")]
    BadNumber {
        /// 1-based line number.
        line: usize,
        /// 1-based column number.
        column: usize,
        /// The offending text (truncated to 40 characters).
        text: String,
    },
    /// A data field is NaN or infinite.
    #[error("line {line}, column {column}: value is not finite")]
    NonFinite {
        /// 1-based line number.
        line: usize,
        /// 1-based column number.
        column: usize,
    },
    /// A data row has fewer fields than the header needs (for example a truncated last line).
    #[error("line {line}: {found} fields, {expected} needed")]
    MissingField {
        /// 1-based line number.
        line: usize,
        /// Fields needed (index of the last used column + 1).
        expected: usize,
        /// Fields found.
        found: usize,
    },
    /// Too few points for the requested operation.
    #[error("{what}: {found} points, at least {required} needed")]
    TooFewPoints {
        /// What needed the points.
        what: &'static str,
        /// Points available.
        found: usize,
        /// Points required.
        required: usize,
    },
    /// The channels of a curve have different lengths.
    #[error("channel lengths differ: depth {depth}, load {load}, time {time}")]
    ChannelLengthMismatch {
        /// Depth samples.
        depth: usize,
        /// Load samples.
        load: usize,
        /// Time samples (0 when absent).
        time: usize,
    },
    /// A parameter lies outside its admissible set (NaN and ±∞ included).
    #[error(transparent)]
    Invalid(#[from] InvalidValue),
    /// A segment given with a curve is empty, out of order (it starts before the previous one
    /// ends) or reaches past the last point.
    #[error(
        "segment bounds {start}..{end} must be ordered, non-empty and inside the curve \
         ({points} points; the previous segment ends at {previous_end})"
    )]
    SegmentBounds {
        /// First point of the segment.
        start: usize,
        /// One past its last point.
        end: usize,
        /// Where the previous segment ends (0 for the first).
        previous_end: usize,
        /// Points of the curve.
        points: usize,
    },
    /// A required segment (loading, unloading, drift hold) is missing.
    #[error("no {segment} segment in the curve")]
    MissingSegment {
        /// The segment kind.
        segment: &'static str,
    },
    /// The curve has no unloading segment with enough points in the fit window, so
    /// Oliver–Pharr cannot run. The message lists the segments found, with their lengths,
    /// and what would fix it.
    #[error(
        "{}no usable unloading segment: {}; segments found ({}): {}; to fix: {}",
        file_prefix(.file),
        unloading_problem(*.unloading_points, *.window_points, *.required, *.fit_window),
        .segment_source.name(),
        segment_list(.segments),
        unloading_fix(*.segment_source, .segments, *.unloading_points, *.fit_window)
    )]
    NoUsableUnloading {
        /// The file (set by the caller that knows it, [`IndentationError::in_file`]).
        file: Option<String>,
        /// Every segment of the curve.
        segments: Vec<Segment>,
        /// Where the segments came from.
        segment_source: SegmentSource,
        /// Points of the unloading segment used (0: there is none).
        unloading_points: usize,
        /// Points of that segment inside the fit window.
        window_points: usize,
        /// Least number of window points the fit needs.
        required: usize,
        /// The fit window, as fractions of P_max.
        fit_window: (f64, f64),
    },
    /// The curve needs a time channel for the requested operation.
    #[error("a time channel is needed for {what}")]
    MissingTime {
        /// The operation.
        what: &'static str,
    },
    /// The maximum load is not positive.
    #[error("maximum load {p_max} N is not positive")]
    NonPositiveLoad {
        /// The maximum load found.
        p_max: f64,
    },
    /// An iterative solver did not converge.
    #[error("{what} did not converge in {iterations} iterations")]
    NoConvergence {
        /// What was being solved.
        what: &'static str,
        /// Iterations used.
        iterations: usize,
    },
    /// The unloading exponent m is outside (1, 2].
    #[error("unloading exponent m = {m} is outside (1, 2]")]
    ExponentOutOfRange {
        /// The fitted exponent.
        m: f64,
    },
    /// The fitted final depth is not below the maximum depth.
    #[error("fitted final depth h_f = {h_f} m is not below h_max = {h_max} m")]
    FinalDepthNotBelowMax {
        /// Fitted final depth (m).
        h_f: f64,
        /// Maximum depth (m).
        h_max: f64,
    },
    /// The contact depth came out non-positive.
    #[error("contact depth h_c = {h_c} m is not positive")]
    NonPositiveContactDepth {
        /// The contact depth (m).
        h_c: f64,
    },
    /// The reduced modulus is too stiff for the indenter: 1/E_r − (1 − ν_i²)/E_i ≤ 0.
    #[error("reduced modulus {reduced_modulus} Pa is not below the indenter's {indenter_limit} Pa")]
    ModulusAboveIndenter {
        /// The reduced modulus (Pa).
        reduced_modulus: f64,
        /// E_i/(1 − ν_i²) (Pa).
        indenter_limit: f64,
    },
    /// A friction coefficient has no Mohr–Coulomb counterpart in the chosen convention.
    #[error("friction coefficient alpha = {alpha} has no Mohr-Coulomb angle (limit {limit})")]
    AlphaWithoutAngle {
        /// The Drucker–Prager coefficient.
        alpha: f64,
        /// The largest α that has an angle in the convention.
        limit: f64,
    },
    /// A hardness-scaling coefficient table could not be parsed or is inconsistent.
    #[error("coefficient table: {message}")]
    CoefficientTable {
        /// What is wrong.
        message: String,
    },
    /// An indentation value given to the inversion is not positive and finite.
    #[error("indent {index}: {quantity} = {value} is not positive and finite")]
    InvalidIndentValue {
        /// Index of the indent.
        index: usize,
        /// "M" or "H".
        quantity: &'static str,
        /// The value.
        value: f64,
    },
    /// The (M, H) cloud does not vary along one axis, so no Gaussian mixture can be fitted.
    #[error(
        "the (M, H) cloud has no spread in {quantity}: std {std} is not above the round-off \
         level {resolution}"
    )]
    DegenerateCloud {
        /// "M" or "H".
        quantity: &'static str,
        /// The population standard deviation found (Pa).
        std: f64,
        /// N·ε·|mean| (Pa), the smallest spread distinguishable from round-off.
        resolution: f64,
    },
    /// A Gaussian-mixture phase lost all its points during expectation–maximisation.
    #[error(
        "Gaussian-mixture phase {component} has no points left at EM iteration {iteration}; \
         fit fewer phases"
    )]
    EmptyGaussianComponent {
        /// Index of the phase (in the fit's internal order).
        component: usize,
        /// EM iteration (0: the k-means start).
        iteration: usize,
    },
    /// A plot or report could not be produced.
    #[error("output: {message}")]
    Output {
        /// What went wrong.
        message: String,
    },
}

impl IndentationError {
    /// Names the file an error came from, on the variants that carry one
    /// ([`IndentationError::NoUsableUnloading`]); other errors are returned unchanged.
    #[must_use]
    pub fn in_file(mut self, name: &str) -> Self {
        if let IndentationError::NoUsableUnloading { file, .. } = &mut self {
            *file = Some(name.to_string());
        }
        self
    }
}

fn file_prefix(file: &Option<String>) -> String {
    file.as_ref().map_or_else(String::new, |f| format!("{f}: "))
}

fn segment_list(segments: &[Segment]) -> String {
    if segments.is_empty() {
        return "none".to_string();
    }
    let shown: Vec<String> = segments.iter().take(12).map(Segment::to_string).collect();
    match segments.len() {
        n if n > 12 => format!("{} segments: {}, …", n, shown.join(", ")),
        _ => shown.join(", "),
    }
}

fn unloading_problem(
    unloading_points: usize,
    window_points: usize,
    required: usize,
    (lo, hi): (f64, f64),
) -> String {
    if unloading_points == 0 {
        "the curve has no unloading segment".to_string()
    } else {
        format!(
            "the unloading from the peak has {unloading_points} points, {window_points} of \
             them in the fit window [{lo}, {hi}]·P_max, at least {required} needed"
        )
    }
}

fn unloading_fix(
    source: SegmentSource,
    segments: &[Segment],
    unloading_points: usize,
    (lo, _): (f64, f64),
) -> String {
    let many_tiny = segments.len() > 8 && segments.iter().filter(|s| s.len() <= 2).count() > 4;
    match (unloading_points, source) {
        (_, SegmentSource::FileLabels) if many_tiny => "the segment column changes on almost \
             every row; check that it holds the segment label (e.g. 'Unload From Peak Segment \
             Type') and not a row counter, or remove the column so that segments are detected \
             from the data"
            .to_string(),
        (0, SegmentSource::FileLabels) => "no segment label names an unloading (a label \
             containing 'unload'); rename it, or remove the segment column so that segments are \
             detected from the data"
            .to_string(),
        (0, SegmentSource::Detected) => "the load never falls after its peak; check that the \
             file holds the unloading part and that the load column is the load on sample"
            .to_string(),
        _ => format!(
            "widen the fit window (e.g. --fit-window {},0.98) or export the unloading with more \
             points",
            (lo / 2.0).max(0.05)
        ),
    }
}

/// Shorthand for `Result<T, IndentationError>`.
pub type Result<T> = std::result::Result<T, IndentationError>;
