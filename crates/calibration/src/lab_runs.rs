//! The lab tests' runs on another rig than the pipeline's own (issue 28, point 5): direct
//! tension continued into the softening branch, for its fracture energy G_F, and compression
//! under the lateral-strain-rate servo into the post-peak ([`LabRig`]). Each is a DEM run at
//! the calibrated strengths whose figures lie beyond its [`RunOutcome`] (the crack opening
//! needs every sample's layer profile, the servo's reading its curve's energies), so its
//! reading ([`RunReading`]) is made with it and kept with it ([`LabOutcome`], the entry
//! [`RunStore::lab_run`](crate::RunStore::lab_run) keeps under the run's key, which names the
//! rig: [`RunKey::with_lab_rig`](crate::RunKey::with_lab_rig)).

use mesodem_protocols::StopReason;
use serde::{Deserialize, Serialize};

use crate::lab_rig::LabRig;
use crate::run_reading::{RunReading, SofteningReading};
use crate::run_record::{RunOutcome, RunRecord};
use crate::servo_reading::ServoReading;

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
    /// `strengths`): the outcome's own checks ([`RunOutcome::validate`]), a reading of the
    /// rig's kind, and its series (if any) one value per curve sample.
    pub fn validate(&self, rig: LabRig, strengths: &crate::Strengths) -> Result<(), String> {
        self.outcome.validate(rig.protocol(), strengths)?;
        if self.reading.rig() != rig {
            return Err(format!(
                "the entry holds a {:?} reading, expected the {rig:?} run's",
                self.reading.rig()
            ));
        }
        let n = self.outcome.record.curve.len();
        let fits = match &self.reading {
            RunReading::Softening(s) => s.opening.is_empty() || s.fits(n),
            RunReading::Servo(s) => s.series.as_ref().is_none_or(|x| x.fits(n)),
        };
        if !fits {
            return Err(format!(
                "the reading's series do not have the curve's {n} samples"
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

/// The lab tests' runs with their final configurations (the VTK files of
/// `paper --lab-tests`), each the run of its record in [`MixtureSummary`](crate::MixtureSummary).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LabRunOutcomes {
    /// The Brazilian splitting run.
    pub splitting: RunOutcome,
    /// The biaxial runs, one per confining stress.
    pub confined: Vec<RunOutcome>,
    /// The tension into the softening branch.
    pub softening: RunOutcome,
    /// The compression under the servo.
    pub servo_compression: RunOutcome,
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
