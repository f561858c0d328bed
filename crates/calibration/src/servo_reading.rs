//! What a compression run under the lateral-strain-rate servo leaves beyond its record
//! ([`ServoReading`]): how closely the servo held its set-point, the energy dissipated after
//! the peak and the kinetic-to-stored energy ratio K/U through the post-peak, from the
//! protocol's [`CompressionResult`]. Not part of the [`RunOutcome`](crate::RunOutcome): that
//! is the ledger's entry, whose postcard layout stays as it is.

use mesodem_protocols::{
    AroundPeak, CompressionResult, PlatenControl, PostPeakEnergy, ServoTracking, break_series,
    no_break_since,
};
use serde::{Deserialize, Serialize};

/// The kinetic-to-stored energy ratio K/U of a compression curve after its peak (-), the
/// quasi-static indicator: K the kinetic energy, U the elastic energy stored in the contacts,
/// at each sample ([`mesodem_protocols::CurvePoint::kinetic_to_stored`], as the peak's
/// [`mesodem_protocols::Peak::kinetic_to_stored`]): a sample with U = 0 counts `f64::MAX` if
/// K > 0, else 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct KineticRatios {
    /// K/U at the peak sample.
    pub at_peak: f64,
    /// Largest K/U over the samples after the peak; `None` when the curve ends at its peak.
    pub max_after_peak: Option<RatioAt>,
    /// Largest K/U over the quiet samples after the peak (no element broken from the
    /// servo's settle-in 3τ before the sample to it: [`no_break_since`], the rule of
    /// [`ServoTracking`]'s quiet windows): the servo's own dynamics, without the fracture
    /// bursts. `None` when no sample
    /// after the peak is quiet, or without a switch to the servo (no τ).
    pub max_quiet_after_peak: Option<f64>,
}

/// A K/U value and the sample it was read at.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RatioAt {
    /// K/U (-).
    pub ratio: f64,
    /// Curve index of the sample.
    pub index: usize,
}

/// What a compression run under [`PlatenControl::LateralStrainRate`] reports beyond its
/// record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ServoReading {
    /// The servo's gains and how closely it held the set-point after the switch (the lateral
    /// strain rate's relative error over windows of one time constant); `None` when the
    /// switch stress was not reached.
    pub tracking: Option<ServoTracking>,
    /// The tracking's quiet windows before and after the peak ([`ServoTracking::around`]):
    /// the set-point held on the ascending branch and on the descending one; `None` when the
    /// switch stress was not reached.
    pub tracking_around_peak: Option<AroundPeak>,
    /// Energies after the peak (J): platen work, stored and kinetic energy changes and the
    /// dissipated D = W − ΔU − ΔK; `None` when the curve ends at its peak.
    pub post_peak_energy: Option<PostPeakEnergy>,
    /// K/U at and after the peak.
    pub kinetic_ratio: KineticRatios,
    /// The run's own series beside its record's curve; `None` in a ledger entry written
    /// before them (`run_reading`).
    #[serde(default)]
    pub series: Option<ServoSeries>,
}

/// A servo compression's series, one value per curve sample of its record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ServoSeries {
    /// Initial platen separation H₀ (m): the axial strain is the platens' approach over H₀.
    pub initial_height: f64,
    /// Time since the start of loading (s).
    pub time: Vec<f64>,
    /// Lateral strain the servo reads, from the medians of the side gauges (widening
    /// positive; -).
    pub lateral_strain: Vec<f64>,
}

impl ServoSeries {
    /// Whether the series has `n` samples (its record's curve length).
    #[must_use]
    pub fn fits(&self, n: usize) -> bool {
        self.time.len() == n && self.lateral_strain.len() == n
    }
}

impl ServoReading {
    /// The reading of `r`; `None` under axial control or without a peak.
    #[must_use]
    pub fn of(r: &CompressionResult) -> Option<Self> {
        if !matches!(r.config.control, PlatenControl::LateralStrainRate(_)) {
            return None;
        }
        let peak = r.measurements.peak?;
        let after = r.curve.get(peak.index + 1..).unwrap_or_default();
        let max_after_peak = after
            .iter()
            .enumerate()
            .map(|(k, c)| RatioAt {
                ratio: c.kinetic_to_stored(),
                index: peak.index + 1 + k,
            })
            .reduce(|a, b| if b.ratio > a.ratio { b } else { a });
        let max_quiet_after_peak = r.servo.as_ref().and_then(|s| {
            let (time, breaks) = break_series(&r.curve);
            (peak.index + 1..r.curve.len())
                .filter(|&k| no_break_since(&time, &breaks, k, k, s.gains.settle_time))
                .map(|k| r.curve[k].kinetic_to_stored())
                .reduce(f64::max)
        });
        Some(Self {
            tracking: r.servo.clone(),
            tracking_around_peak: r.servo.as_ref().map(|s| s.around(peak.index)),
            post_peak_energy: r.post_peak_energy,
            kinetic_ratio: KineticRatios {
                at_peak: peak.kinetic_to_stored,
                max_after_peak,
                max_quiet_after_peak,
            },
            series: Some(ServoSeries {
                initial_height: r.initial_height,
                time: r.curve.iter().map(|c| c.time).collect(),
                lateral_strain: r.samples.iter().map(|x| x.lateral_strain_median).collect(),
            }),
        })
    }
}
