//! The protocols' samples: the protocol-specific values of one curve point (platen forces,
//! gauges, region tensors), which a result lists and a checkpoint carries. Plain serde structs.

use serde::{Deserialize, Serialize};

use crate::average_stress::Tensor2;

/// Compression-specific values of one curve point.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct CompressionSample {
    /// Lateral strain from the side gauges, positive when the specimen widens (-).
    pub lateral_strain: f64,
    /// The same from the medians of the side gauges' displacements, which a particle ejected
    /// from the specimen does not move: what the lateral-strain servo reads (-).
    pub lateral_strain_median: f64,
    /// y components of the forces the particles exert on the `[bottom, top]` platens (N).
    pub platen_forces: [f64; 2],
    /// Average stress tensor of the measurement region (Pa, tension positive).
    pub region_stress: Tensor2,
    /// Displacement-gradient strain of the measurement region (symmetric part, tension
    /// positive).
    pub region_strain: Tensor2,
}

/// Tension-specific values of one curve point.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TensionSample {
    /// Load-based stress from the grip reactions, ½(R_top − R_bottom)/(W·t) (Pa).
    pub grip_stress: f64,
    /// Average stress tensor of the central section (Pa, tension positive).
    pub section_stress: Tensor2,
    /// Displacement-gradient strain of the central section's particles (tension positive).
    pub section_strain: Tensor2,
    /// Mean y displacement of each layer between the grips, bottom to top (m;
    /// [`crate::crack_opening`]).
    pub layer_displacement: Vec<f64>,
}

/// Flexure-specific values of one curve point.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct FlexureSample {
    /// Total punch force P (N), positive pressing down on the beam.
    pub load: f64,
    /// Downward displacement of the mid-span gauge (m).
    pub deflection: f64,
    /// Mid-span deflection relative to the bottom particles above the supports (m).
    pub relative_deflection: f64,
    /// Upward reactions of the `[left, right]` supports on the beam (N).
    pub support_reactions: [f64; 2],
}

/// Brazilian-test values of one curve point.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct BrazilianSample {
    /// Platen load P = ½(F_top − F_bottom) (N, compression positive).
    pub load: f64,
    /// Platen approach δ (m).
    pub displacement: f64,
    /// y components of the forces the particles exert on the `[bottom, top]` platens (N).
    pub platen_forces: [f64; 2],
    /// Equivalent half-angle α_eq of the loaded arc at the `[bottom, top]` platens (rad; 0
    /// without contact; see [`crate::brazilian`]).
    pub contact_arc: [f64; 2],
    /// Average stress tensor of the central square (Pa, tension positive).
    pub centre_stress: Tensor2,
}

/// Biaxial-test values of one curve point.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct BiaxialSample {
    /// Axial stress σ₁ on the platens (Pa, compression positive).
    pub axial_stress: f64,
    /// Confining stress σ₃,m: the mean of the side walls' stresses (Pa).
    pub confining_stress: f64,
    /// Stresses on the `[left, right]` side walls (Pa).
    pub wall_stresses: [f64; 2],
    /// Lateral strain (W − W₀)/W₀, positive when the specimen widens (-).
    pub lateral_strain: f64,
    /// Platen separation H (m).
    pub height: f64,
    /// Side-wall separation W (m).
    pub width: f64,
}
