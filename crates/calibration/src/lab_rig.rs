//! The lab tests' rigs (issue 28, point 5): each a change of the pipeline's own rig
//! ([`RigConfigs`]) — direct tension continued into the softening branch, and compression under
//! the lateral-strain-rate servo — named in the run's key
//! ([`RunKey::with_lab_rig`](crate::RunKey::with_lab_rig)).

use mesodem_protocols::{LateralControl, PlatenControl, Protocol};
use serde::{Deserialize, Serialize};

use crate::rig_configs::RigConfigs;

/// Stop fraction of the softening run: the tension test goes on until the stress after the
/// peak falls below 5 % of the peak (the pipeline's prediction stops at 50 %,
/// [`mesodem_protocols::TensionConfig::post_peak_fraction`]), so that G_F misses at most
/// 0.05·σ_t times the rest of the opening (module doc of [`mesodem_protocols::fracture_energy`]).
pub const LAB_SOFTENING_FRACTION: f64 = 0.05;

/// A lab test's rig, as a change of the pipeline's rig ([`LabRig::rig`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum LabRig {
    /// Direct tension on the pipeline's tension rig, continued into the softening branch
    /// down to [`LAB_SOFTENING_FRACTION`] of the peak.
    Softening,
    /// Compression on the pipeline's compression rig with the platens under the
    /// lateral-strain-rate servo after 30 MPa ([`LateralControl::default`]: gains derived
    /// from the specimen, crack-arrest kicks, stop at 30 % of the peak after the peak;
    /// `mesodem_protocols::servo_control`).
    ServoCompression,
}

impl LabRig {
    /// The protocol the rig runs.
    #[must_use]
    pub fn protocol(self) -> Protocol {
        match self {
            Self::Softening => Protocol::Tension,
            Self::ServoCompression => Protocol::Compression,
        }
    }

    /// `base` with this rig: the tension's stop fraction at [`LAB_SOFTENING_FRACTION`], or
    /// the compression platens under [`PlatenControl::LateralStrainRate`]; every other setting
    /// is `base`'s.
    #[must_use]
    pub fn rig(self, base: &RigConfigs) -> RigConfigs {
        let mut s = base.clone();
        match self {
            Self::Softening => s.tension.post_peak_fraction = LAB_SOFTENING_FRACTION,
            Self::ServoCompression => {
                s.compression.control = PlatenControl::LateralStrainRate(LateralControl::default());
            }
        }
        s
    }

    /// The rig's name in a run's file stem ([`RunKey::stem`](crate::RunKey::stem)).
    #[must_use]
    pub fn tag(self) -> &'static str {
        match self {
            Self::Softening => "softening",
            Self::ServoCompression => "servo",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each rig changes only its own setting of the pipeline's rig.
    #[test]
    fn each_lab_rig_changes_its_one_setting() {
        let base = RigConfigs::paper(crate::SpecimenScale::Quick, 0.1, 0.0);
        let soft = LabRig::Softening.rig(&base);
        assert_eq!(
            soft.tension.post_peak_fraction.to_bits(),
            LAB_SOFTENING_FRACTION.to_bits()
        );
        let mut back = soft.clone();
        back.tension.post_peak_fraction = base.tension.post_peak_fraction;
        assert_eq!(back, base);
        let servo = LabRig::ServoCompression.rig(&base);
        assert!(matches!(
            servo.compression.control,
            PlatenControl::LateralStrainRate(_)
        ));
        let mut back = servo;
        back.compression.control = base.compression.control;
        assert_eq!(back, base);
        assert_eq!(LabRig::Softening.protocol(), Protocol::Tension);
        assert_eq!(LabRig::ServoCompression.protocol(), Protocol::Compression);
    }
}
