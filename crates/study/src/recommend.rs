//! Choosing the defaults: the cheapest swept value within the error limits.

use mesodem_protocols::{Protocol, StopReason};
use serde::{Deserialize, Serialize};

use crate::{Knob, KnobValues, SweepResults, SweepRow};

/// Error limits of a recommended setting.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Tolerance {
    /// Limit of each headline error (peak stress, strain at peak, modulus; default 2 %).
    pub headline: f64,
    /// Limit of the peak-stress error of the loading velocity (default 1 %).
    pub velocity_peak_stress: f64,
    /// Errors below this are not resolved by the study (default 0): each limit becomes
    /// max(limit, noise_floor). Set it from [`SweepResults::noise_floor`] to ask which knob
    /// values change the result by more than the run-to-run sensitivity of the specimen.
    pub noise_floor: f64,
}

impl Default for Tolerance {
    fn default() -> Self {
        Self {
            headline: 0.02,
            velocity_peak_stress: 0.01,
            noise_floor: 0.0,
        }
    }
}

/// The recommended value of one knob of one protocol.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Recommendation {
    /// Protocol.
    pub protocol: Protocol,
    /// Knob.
    pub knob: Knob,
    /// The cheapest admissible value (the reference value when no swept value is admissible).
    pub value: f64,
    /// Its particle-steps over the reference's.
    pub work_ratio: f64,
    /// Its headline error (0 for the reference).
    pub headline_error: f64,
    /// Its peak-stress error.
    pub peak_stress_error: f64,
}

/// For every knob swept in `results`: the cheapest value (fewest particle-steps, the reference
/// included) whose three headline errors are all ≤ `tol.headline`, and whose peak-stress error
/// is ≤ `tol.velocity_peak_stress` for the loading velocity. Runs that hit the step cap are not
/// admissible.
#[must_use]
pub fn recommend(results: &SweepResults, tol: Tolerance) -> Vec<Recommendation> {
    let Some(reference) = results.rows.first() else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for knob in Knob::ALL {
        let swept: Vec<&SweepRow> = results
            .rows
            .iter()
            .filter(|r| r.knob == Some(knob))
            .collect();
        if swept.is_empty() {
            continue;
        }
        let ok = |r: &SweepRow| {
            let headline = tol.headline.max(tol.noise_floor);
            let limit = if knob == Knob::LoadingVelocity {
                tol.velocity_peak_stress.max(tol.noise_floor)
            } else {
                headline
            };
            r.stop != StopReason::MaxSteps
                && r.headline_error().is_some_and(|e| e <= headline)
                && r.peak_stress_error.is_some_and(|e| e <= limit)
        };
        let best = swept
            .into_iter()
            .filter(|r| ok(r))
            .chain(std::iter::once(reference))
            .min_by(|a, b| a.particle_steps.total_cmp(&b.particle_steps))
            .unwrap_or(reference);
        out.push(Recommendation {
            protocol: results.protocol,
            knob,
            value: best.setting.value(knob),
            work_ratio: best.particle_steps / reference.particle_steps.max(1.0),
            headline_error: best.headline_error().unwrap_or(0.0),
            peak_stress_error: best.peak_stress_error.unwrap_or(0.0),
        });
    }
    out
}

/// `base` with each of `knobs` set to its recommended value in `recs` (knobs without a
/// recommendation keep their value in `base`).
#[must_use]
pub fn combine(base: KnobValues, recs: &[Recommendation], knobs: &[Knob]) -> KnobValues {
    knobs.iter().fold(base, |s, &k| {
        recs.iter()
            .find(|r| r.knob == k)
            .map_or(s, |r| s.with(k, r.value))
    })
}
