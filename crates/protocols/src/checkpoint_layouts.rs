//! The protocols' samples in the checkpoint layouts this build reads: the present one
//! ([`crate::CHECKPOINT_FORMAT`] = 3) and layout 2, whose compression sample had no median
//! lateral strain (module [`crate::checkpoint`] for the file layout).
//!
//! Postcard is not self-describing: a struct with one field less does not decode as the
//! struct with it (the fields of every later sample shift). A layout-2 checkpoint is therefore
//! decoded with each sample type's layout-2 form ([`SavedSample::Format2`]) and then brought
//! to the present one ([`SavedSample::from_format2`]). A run for which that is not the same
//! run refuses the layout ([`crate::CheckpointError::Superseded`]: a compression under the
//! lateral-strain servo).

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::{
    BiaxialSample, BrazilianSample, CompressionSample, FlexureSample, TensionSample, Tensor2,
};

/// A protocol's sample as a checkpoint holds it, with its form in layout 2.
pub trait SavedSample: Serialize + DeserializeOwned {
    /// The sample as a layout-2 checkpoint holds it.
    type Format2: DeserializeOwned;
    /// The layout-2 sample in the present layout.
    fn from_format2(old: Self::Format2) -> Self;
}

/// Samples whose layout did not change from 2 to 3.
macro_rules! unchanged_since_format2 {
    ($($t:ty),*) => {$(
        impl SavedSample for $t {
            type Format2 = Self;
            fn from_format2(old: Self) -> Self {
                old
            }
        }
    )*};
}

unchanged_since_format2!(BiaxialSample, BrazilianSample, FlexureSample, TensionSample);

/// The compression sample of layout 2: [`CompressionSample`] without
/// `lateral_strain_median`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct CompressionSampleFormat2 {
    /// Lateral strain from the side gauges' mean displacements (-).
    pub lateral_strain: f64,
    /// y components of the forces on the `[bottom, top]` platens (N).
    pub platen_forces: [f64; 2],
    /// Average stress tensor of the measurement region (Pa).
    pub region_stress: Tensor2,
    /// Displacement-gradient strain of the measurement region.
    pub region_strain: Tensor2,
}

impl From<CompressionSample> for CompressionSampleFormat2 {
    fn from(s: CompressionSample) -> Self {
        Self {
            lateral_strain: s.lateral_strain,
            platen_forces: s.platen_forces,
            region_stress: s.region_stress,
            region_strain: s.region_strain,
        }
    }
}

impl SavedSample for CompressionSample {
    type Format2 = CompressionSampleFormat2;

    /// The median lateral strain of a layout-2 sample is its mean lateral strain: the past
    /// gauges' member positions are not in the checkpoint. Only runs that do not read the
    /// median resume from such samples (axial control: the median is only reported); a
    /// layout-2 checkpoint of a servo-controlled run, whose servo read the mean where the
    /// present one reads the median, is refused before its samples are used
    /// ([`crate::CheckpointError::Superseded`]).
    fn from_format2(old: CompressionSampleFormat2) -> Self {
        Self {
            lateral_strain: old.lateral_strain,
            lateral_strain_median: old.lateral_strain,
            platen_forces: old.platen_forces,
            region_stress: old.region_stress,
            region_strain: old.region_strain,
        }
    }
}
