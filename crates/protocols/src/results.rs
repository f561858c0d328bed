//! The results of the compression, tension and flexure tests, which their rigs fill in (each
//! rig is shared by the plain and the decomposed run): the curve, the samples, the
//! measurements and the figures the rig derives from them. The Brazilian and biaxial tests,
//! with no rig of their own, keep their results beside their runs.

use serde::{Deserialize, Serialize};

use crate::compression_config::CompressionConfig;
use crate::crack_opening::CrackOpening;
use crate::flexure_config::FlexureConfig;
use crate::measurements::{CurvePoint, Measurements};
use crate::post_peak_energy::PostPeakEnergy;
use crate::samples::{CompressionSample, FlexureSample, TensionSample};
use crate::servo_tracking::ServoTracking;
use crate::stage_figures::Seating;
use crate::tension_config::TensionConfig;

/// Result of a compression test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CompressionResult {
    /// The configuration used.
    pub config: CompressionConfig,
    /// Stress–strain curve (compression positive).
    pub curve: Vec<CurvePoint>,
    /// Compression-specific values, one per curve point.
    pub samples: Vec<CompressionSample>,
    /// Peak, modulus (platen force and separation), cracks, networks, energies.
    pub measurements: Measurements,
    /// Poisson ratio from the side gauges over the modulus window (2-D).
    pub poisson_ratio: Option<f64>,
    /// Modulus from the region's average stress and strain tensors, −Δσ_yy/−Δε_yy over the
    /// same window (Pa).
    pub region_modulus: Option<f64>,
    /// Poisson ratio from the region's strain tensor, Δε_xx/(−Δε_yy).
    pub region_poisson_ratio: Option<f64>,
    /// Initial platen separation H₀ (m).
    pub initial_height: f64,
    /// Width W used for the stress (the specimen outline, m).
    pub width: f64,
    /// Particles in the measurement region and in the two side gauges.
    pub gauge_sizes: [usize; 3],
    /// The lateral-strain servo's gains and set-point error; `None` under axial control or when
    /// the switch stress was not reached.
    pub servo: Option<ServoTracking>,
    /// Energies after the peak (J); `None` when the curve ends at its peak.
    pub post_peak_energy: Option<PostPeakEnergy>,
}

/// Result of a direct tension test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TensionResult {
    /// The configuration used.
    pub config: TensionConfig,
    /// Stress–strain curve (tension positive).
    pub curve: Vec<CurvePoint>,
    /// Tension-specific values, one per curve point.
    pub samples: Vec<TensionSample>,
    /// Peak, modulus (section stress and edge-gauge strain), cracks, networks, energies.
    pub measurements: Measurements,
    /// Poisson ratio of the section, −Δε_xx/Δε_yy over the modulus window (2-D).
    pub poisson_ratio: Option<f64>,
    /// Gauge length: initial distance between the edge gauges (m).
    pub gauge_length: f64,
    /// Particles in the bottom grip, top grip, bottom and top edge gauges.
    pub gauge_sizes: [usize; 4],
    /// Reference heights of the layers of [`TensionSample::layer_displacement`] (m).
    pub layer_heights: Vec<f64>,
    /// Crack opening across the most damaged section and the fracture energy; `None` without
    /// a modulus window (no peak, no rising branch).
    pub crack_opening: Option<CrackOpening>,
}

/// Result of a four-point flexure test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlexureResult {
    /// The configuration used.
    pub config: FlexureConfig,
    /// Flexural stress–equivalent strain curve.
    pub curve: Vec<CurvePoint>,
    /// Load, deflections and reactions, one per curve point.
    pub samples: Vec<FlexureSample>,
    /// Peak (the flexural strength), flexural modulus, cracks, networks, energies.
    pub measurements: Measurements,
    /// Elastic load–deflection slope P/δ over the modulus window (N/m), with δ per
    /// `deflection_reference`.
    pub stiffness: Option<f64>,
    /// Elastic slope P/δ_rel with the deflection relative to the supports (N/m).
    pub relative_stiffness: Option<f64>,
    /// Support span L (m).
    pub span: f64,
    /// Punch spacing s (m).
    pub load_span: f64,
    /// Beam depth d (the outline height, m).
    pub depth: f64,
    /// Seating stage.
    pub seating: Seating,
    /// Particles in the mid-span, left and right support gauges.
    pub gauge_sizes: [usize; 3],
}
