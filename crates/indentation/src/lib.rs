#![doc = include_str!("../README.md")]
// `!(x > 0.0)` is the NaN-rejecting form of a positivity check, used on purpose throughout.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod area_function;
mod brent;
pub mod corrections;
pub mod curve;
pub mod elastic;
pub mod elastic_scaling;
pub mod error;
pub mod friction;
pub mod gaussian_mixture;
pub mod grid_analysis;
pub mod grid_statistics;
pub mod hardness_scaling;
pub mod homogenisation;
pub mod inversion;
pub mod oliver_pharr;
pub mod plots;
pub mod power_law_fit;
pub mod quality;
pub mod reader;
pub mod segment;
pub mod segmentation;
pub mod synthetic;
pub mod units;

pub use area_function::{AreaFunction, CalibratedSeries, IdealBerkovich};
pub use curve::{IndentationCurve, PEAK_TOLERANCE};
pub use error::{IndentationError, Result};
pub use gaussian_mixture::{
    ComponentCount, GaussianMixtureFit, GaussianMixtureParams, GaussianMixturePhase,
    fit_gaussian_mixture,
};
pub use oliver_pharr::{
    IndenterElasticity, OliverPharrParams, OliverPharrResult, StiffnessAt, ThermalDrift,
    Uncertainty, oliver_pharr,
};
pub use reader::{ReaderParams, read_curve_bytes, read_curve_file, read_curve_str};
pub use segment::{Segment, SegmentKind, SegmentSource};
