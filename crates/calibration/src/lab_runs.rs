//! The lab tests' runs on another rig than the pipeline's own (issue 28, point 5): direct
//! tension continued into the softening branch, for its fracture energy G_F, and compression
//! under the lateral-strain-rate servo into the post-peak ([`LabRig`]). Each is a DEM run at
//! the calibrated strengths whose figures lie beyond its [`RunOutcome`] (the crack opening
//! needs every sample's layer profile, the servo's reading its curve's energies), so its
//! reading ([`RunReading`]) is made with it and kept with it ([`LabOutcome`], the entry
//! [`RunStore::lab_run`](crate::RunStore::lab_run) keeps under the run's key, which names the
//! rig: [`RunKey::with_lab_rig`](crate::RunKey::with_lab_rig)).

use mesodem_protocols::{FractureEnergy, StopReason, TensionResult};
use serde::{Deserialize, Serialize};

use crate::lab_rig::LabRig;
use crate::run_record::{RunOutcome, RunRecord};
use crate::servo_reading::ServoReading;

/// What a tension run reports beyond its record: the crack opening's gauge and the fracture
/// energy of its softening branch (`mesodem_protocols::crack_opening`).
///
/// In the fictitious crack model (Hillerborg, Modéer & Petersson 1976, Cem Concr Res 6:773)
/// the fracture energy is the area under the stress–crack-opening curve,
/// G_F = ∫σ dw (J/m²), here from the peak to the last sample by the trapezoidal rule
/// ([`FractureEnergy`]); a run stopped at a fraction f of the peak gives a lower bound.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SofteningReading {
    /// The run's stop fraction of the peak after the peak (-).
    pub post_peak_fraction: f64,
    /// Gauge length L_g across the crack (m); `None` without a crack opening (no modulus
    /// window).
    pub gauge_length: Option<f64>,
    /// G_F with the opening at the peak and at the end and the final stress over the peak;
    /// `None` when the curve ends at its peak or has no crack opening.
    pub fracture_energy: Option<FractureEnergy>,
}

impl SofteningReading {
    /// The reading of `r`.
    #[must_use]
    pub fn of(r: &TensionResult) -> Self {
        let opening = r.crack_opening.as_ref();
        Self {
            post_peak_fraction: r.config.post_peak_fraction,
            gauge_length: opening.map(|c| c.gauge_length),
            fracture_energy: opening.and_then(|c| c.fracture_energy),
        }
    }
}

/// What a run reports beyond its [`RunOutcome`]: the servo's reading of a compression run
/// under lateral-strain-rate control, or the softening reading of a tension run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum RunReading {
    /// A compression run under [`PlatenControl::LateralStrainRate`](mesodem_protocols::PlatenControl::LateralStrainRate) (boxed: the tracking's
    /// gains and errors are most of the enum's size).
    Servo(Box<ServoReading>),
    /// A tension run.
    Softening(SofteningReading),
}

impl RunReading {
    /// The lab rig whose run gives this kind of reading.
    #[must_use]
    pub fn rig(&self) -> LabRig {
        match self {
            Self::Servo(_) => LabRig::ServoCompression,
            Self::Softening(_) => LabRig::Softening,
        }
    }
}

/// A lab run as a store keeps it: the outcome and its reading.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LabOutcome {
    /// The run.
    pub outcome: RunOutcome,
    /// What it reports beyond the outcome.
    pub reading: RunReading,
}

impl LabOutcome {
    /// Checks an entry read back from a store against the run it must be (`rig` at
    /// `strengths`): the outcome's own checks ([`RunOutcome::validate`]) and a reading of the
    /// rig's kind.
    pub fn validate(&self, rig: LabRig, strengths: &crate::Strengths) -> Result<(), String> {
        self.outcome.validate(rig.protocol(), strengths)?;
        if self.reading.rig() != rig {
            return Err(format!(
                "the entry holds a {:?} reading, expected the {rig:?} run's",
                self.reading.rig()
            ));
        }
        Ok(())
    }

    /// The summary's softening run; `None` for another rig's outcome.
    #[must_use]
    pub fn softening(self) -> Option<SofteningRun> {
        match self.reading {
            RunReading::Softening(reading) => Some(SofteningRun {
                record: self.outcome.record,
                reading,
            }),
            RunReading::Servo(_) => None,
        }
    }

    /// The summary's servo compression run; `None` for another rig's outcome.
    #[must_use]
    pub fn servo(self) -> Option<ServoRun> {
        match self.reading {
            RunReading::Servo(reading) => {
                let record = self.outcome.record;
                Some(ServoRun {
                    post_peak: ServoPostPeak::of(&record),
                    record,
                    reading: *reading,
                })
            }
            RunReading::Softening(_) => None,
        }
    }
}

/// The lab tests' tension run into the softening branch ([`LabRig::Softening`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SofteningRun {
    /// The run's record (its curve down to [`LAB_SOFTENING_FRACTION`](crate::LAB_SOFTENING_FRACTION) of the peak).
    pub record: RunRecord,
    /// Its crack opening and fracture energy.
    pub reading: SofteningReading,
}

/// The lab tests' compression run under the servo ([`LabRig::ServoCompression`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ServoRun {
    /// The run's record.
    pub record: RunRecord,
    /// How far into the post-peak it went.
    pub post_peak: ServoPostPeak,
    /// The servo's set-point tracking, the energy dissipated after the peak and K/U.
    pub reading: ServoReading,
}

/// How far a compression run went past its peak, from its record's curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ServoPostPeak {
    /// Whether the run ended on its post-peak stop ([`StopReason::PostPeakDrop`]: the stress
    /// fell below the servo's stop fraction of the peak after the peak), the softening branch
    /// followed to its end; `false` for a run that ended otherwise (lateral control lost, a
    /// strain limit).
    pub reached: bool,
    /// The lowest stress after the peak over the peak stress (-); `None` when the curve ends
    /// at its peak.
    pub lowest_stress_fraction: Option<f64>,
}

impl ServoPostPeak {
    /// The figures of `record`: the peak is the curve's first sample at the record's peak
    /// stress.
    #[must_use]
    pub fn of(record: &RunRecord) -> Self {
        let peak = record.peak_stress;
        let at = record
            .curve
            .iter()
            .position(|p| p[1].to_bits() == peak.to_bits());
        let lowest_stress_fraction = at
            .and_then(|k| record.curve.get(k + 1..))
            .and_then(|after| after.iter().map(|p| p[1]).reduce(f64::min))
            .filter(|_| peak > 0.0)
            .map(|low| low / peak);
        Self {
            reached: record.stop == StopReason::PostPeakDrop,
            lowest_stress_fraction,
        }
    }
}
