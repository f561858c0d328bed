//! Thermal-drift and frame-compliance corrections of the depth channel (Oliver & Pharr 1992;
//! ISO 14577-1; `docs/indentation.md §"Oliver–Pharr"`).
//!
//! - Frame compliance C_f (KLA method, `Examples/Agilent/ISO.txt`):
//!   h_sample = h_raw − C_f·P, equivalently 1/S_sample = 1/S_measured − C_f.
//! - Thermal drift: h_corr(t) = h(t) − ḣ_drift·(t − t_0), with ḣ_drift the least-squares slope
//!   of h(t) over the thermal-drift hold segment and t_0 the first sample time. The first 20 %
//!   of the hold is left out of the regression: it holds the end of the unloading transient
//!   (and any samples the segmentation's load tolerance attached to the hold).

use crate::curve::IndentationCurve;
use crate::error::{IndentationError, Result};
use crate::segment::SegmentKind;
use mesodem_core::{Interval, InvalidValue};

/// Least-squares slope dh/dt over the curve's (last) thermal-drift hold segment (m/s).
pub fn drift_rate_from_hold(depth: &[f64], curve: &IndentationCurve) -> Result<f64> {
    let seg = curve
        .segments_of(SegmentKind::ThermalDriftHold)
        .last()
        .ok_or(IndentationError::MissingSegment {
            segment: SegmentKind::ThermalDriftHold.name(),
        })?;
    let t = curve.time.as_ref().ok_or(IndentationError::MissingTime {
        what: "thermal-drift correction",
    })?;
    let start = seg.start + (seg.end - seg.start) / 5;
    let n = seg.end - start;
    if n < 3 {
        return Err(IndentationError::TooFewPoints {
            what: "thermal-drift hold",
            found: n,
            required: 3,
        });
    }
    let (ts, hs) = (&t[start..seg.end], &depth[start..seg.end]);
    let nf = n as f64;
    let mt = ts.iter().sum::<f64>() / nf;
    let mh = hs.iter().sum::<f64>() / nf;
    let stt: f64 = ts.iter().map(|v| (v - mt) * (v - mt)).sum();
    let sth: f64 = ts.iter().zip(hs).map(|(a, b)| (a - mt) * (b - mh)).sum();
    if stt <= 0.0 {
        // Σ(t − t̄)² > 0: the hold's times are distinct
        return Err(InvalidValue {
            name: "drift hold duration",
            value: stt,
            range: Interval::POSITIVE,
        }
        .into());
    }
    Ok(sth / stt)
}

/// Subtracts the frame deflection C_f·P from every depth sample (C_f in m/N).
pub fn remove_frame_compliance(depth: &mut [f64], load: &[f64], compliance: f64) {
    for (h, p) in depth.iter_mut().zip(load) {
        *h -= compliance * p;
    }
}

/// Subtracts ḣ·(t − t_0) from every depth sample.
pub fn remove_drift(depth: &mut [f64], time: &[f64], rate: f64) {
    let t0 = time.first().copied().unwrap_or(0.0);
    for (h, t) in depth.iter_mut().zip(time) {
        *h -= rate * (t - t0);
    }
}
