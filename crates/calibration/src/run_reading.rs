//! What a lab run reports beyond its [`RunOutcome`](crate::RunOutcome) ([`RunReading`]), and
//! how the ledger's postcard entries (which have no field names) store it
//! (`ReadingWire`): variants 0 and 1 are the readings as written before their per-sample
//! series ([`ServoReading::series`], [`SofteningReading::opening`]), read back with the series
//! empty; a reading is written as variant 2 or 3, with them. Old ledgers still read, and
//! their lab runs are not made again.

use mesodem_protocols::{AroundPeak, FractureEnergy, PostPeakEnergy, ServoTracking, TensionResult};
use serde::{Deserialize, Serialize};

use crate::lab_rig::LabRig;
use crate::servo_reading::{KineticRatios, ServoReading};

/// What a tension run reports beyond its record: the crack opening's gauge and the fracture
/// energy of its softening branch (`mesodem_protocols::crack_opening`).
///
/// In the fictitious crack model (Hillerborg, Modéer & Petersson 1976, Cem Concr Res 6:773)
/// the fracture energy is the area under the stress–crack-opening curve,
/// G_F = ∫σ dw (J/m²), here from the peak to the last sample by the trapezoidal rule
/// ([`FractureEnergy`]); a run stopped at a fraction f of the peak gives a lower bound.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SofteningReading {
    /// The run's stop fraction of the peak after the peak (-).
    pub post_peak_fraction: f64,
    /// Gauge length L_g across the crack (m); `None` without a crack opening (no modulus
    /// window).
    pub gauge_length: Option<f64>,
    /// G_F with the opening at the peak and at the end and the final stress over the peak;
    /// `None` when the curve ends at its peak or has no crack opening.
    pub fracture_energy: Option<FractureEnergy>,
    /// Crack opening w per curve sample of the record (m); empty without a crack opening,
    /// or in a ledger entry written before it (module doc).
    #[serde(default)]
    pub opening: Vec<f64>,
}

impl SofteningReading {
    /// Whether the crack opening has `n` samples (its record's curve length).
    #[must_use]
    pub fn fits(&self, n: usize) -> bool {
        self.opening.len() == n
    }

    /// The reading of `r`.
    #[must_use]
    pub fn of(r: &TensionResult) -> Self {
        let opening = r.crack_opening.as_ref();
        Self {
            post_peak_fraction: r.config.post_peak_fraction,
            gauge_length: opening.map(|c| c.gauge_length),
            fracture_energy: opening.and_then(|c| c.fracture_energy),
            opening: opening.map(|c| c.opening.clone()).unwrap_or_default(),
        }
    }
}

/// What a run reports beyond its [`RunOutcome`](crate::RunOutcome): the servo's reading of a compression run
/// under lateral-strain-rate control, or the softening reading of a tension run. Stored in
/// a form of its own (module doc), so that entries written before the per-sample series still
/// read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "ReadingWire", into = "ReadingWire")]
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

/// The stored form of a [`RunReading`] (module doc).
#[derive(Serialize, Deserialize)]
enum ReadingWire {
    /// A servo reading without its series (read only).
    ServoBare(Box<ServoBare>),
    /// A softening reading without its opening (read only).
    SofteningBare(SofteningBare),
    /// A servo reading.
    Servo(Box<ServoReading>),
    /// A softening reading.
    Softening(SofteningReading),
}

/// [`ServoReading`] as written before its series.
#[derive(Serialize, Deserialize)]
struct ServoBare {
    tracking: Option<ServoTracking>,
    tracking_around_peak: Option<AroundPeak>,
    post_peak_energy: Option<PostPeakEnergy>,
    kinetic_ratio: KineticRatios,
}

/// [`SofteningReading`] as written before its opening.
#[derive(Serialize, Deserialize)]
struct SofteningBare {
    post_peak_fraction: f64,
    gauge_length: Option<f64>,
    fracture_energy: Option<FractureEnergy>,
}

impl From<ReadingWire> for RunReading {
    fn from(w: ReadingWire) -> Self {
        match w {
            ReadingWire::ServoBare(b) => Self::Servo(Box::new(ServoReading {
                tracking: b.tracking,
                tracking_around_peak: b.tracking_around_peak,
                post_peak_energy: b.post_peak_energy,
                kinetic_ratio: b.kinetic_ratio,
                series: None,
            })),
            ReadingWire::SofteningBare(b) => Self::Softening(SofteningReading {
                post_peak_fraction: b.post_peak_fraction,
                gauge_length: b.gauge_length,
                fracture_energy: b.fracture_energy,
                opening: Vec::new(),
            }),
            ReadingWire::Servo(s) => Self::Servo(s),
            ReadingWire::Softening(s) => Self::Softening(s),
        }
    }
}

impl From<RunReading> for ReadingWire {
    fn from(r: RunReading) -> Self {
        match r {
            RunReading::Servo(s) => Self::Servo(s),
            RunReading::Softening(s) => Self::Softening(s),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::servo_reading::{RatioAt, ServoSeries};

    /// The two variants of the reading as it was derived before the series.
    #[derive(Serialize)]
    enum OldReading {
        Servo(Box<ServoBare>),
        Softening(SofteningBare),
    }

    fn energy() -> FractureEnergy {
        FractureEnergy {
            value: 101.5,
            opening_at_peak: 1e-9,
            final_opening: 3e-5,
            final_stress_fraction: 0.04,
        }
    }

    fn ratios() -> KineticRatios {
        KineticRatios {
            at_peak: 1e-4,
            max_after_peak: Some(RatioAt {
                ratio: 0.2,
                index: 7,
            }),
            max_quiet_after_peak: None,
        }
    }

    /// An entry written before the series reads back with them empty; a reading with them
    /// goes through postcard bit for bit.
    #[test]
    fn old_readings_still_read_and_new_ones_round_trip() {
        let old = OldReading::Softening(SofteningBare {
            post_peak_fraction: 0.05,
            gauge_length: Some(0.02),
            fracture_energy: Some(energy()),
        });
        let back: RunReading = postcard::from_bytes(&postcard::to_stdvec(&old).unwrap()).unwrap();
        let want = SofteningReading {
            post_peak_fraction: 0.05,
            gauge_length: Some(0.02),
            fracture_energy: Some(energy()),
            opening: Vec::new(),
        };
        assert_eq!(back, RunReading::Softening(want.clone()));
        let old = OldReading::Servo(Box::new(ServoBare {
            tracking: None,
            tracking_around_peak: None,
            post_peak_energy: None,
            kinetic_ratio: ratios(),
        }));
        let back: RunReading = postcard::from_bytes(&postcard::to_stdvec(&old).unwrap()).unwrap();
        let RunReading::Servo(s) = back else {
            panic!("a servo reading")
        };
        assert!(s.series.is_none() && s.kinetic_ratio == ratios());

        let servo = RunReading::Servo(Box::new(ServoReading {
            tracking: None,
            tracking_around_peak: None,
            post_peak_energy: None,
            kinetic_ratio: ratios(),
            series: Some(ServoSeries {
                initial_height: 0.1,
                time: vec![0.0, 1e-6, 2.5e-6],
                lateral_strain: vec![0.0, -1e-7, 3e-5],
            }),
        }));
        let soft = RunReading::Softening(SofteningReading {
            opening: vec![0.0, 1e-9, 2e-6],
            ..want
        });
        for r in [servo, soft] {
            let bytes = postcard::to_stdvec(&r).unwrap();
            let back: RunReading = postcard::from_bytes(&bytes).unwrap();
            assert_eq!(back, r);
            assert_eq!(postcard::to_stdvec(&back).unwrap(), bytes);
        }
    }
}
