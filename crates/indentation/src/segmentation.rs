//! Segment detection from the load signal: loading, hold at peak, unloading, thermal-drift hold.
//!
//! Rule (for force- or depth-controlled tests with one peak): the hold is the run of samples
//! whose load is within `hold_tolerance·P_max` of the peak load, from the first to the last such
//! sample; loading precedes it; unloading starts at the sample of greatest depth inside that run
//! (the last one on ties), so `h_max` and `P_max` are read at the start of unloading, after the
//! dwell, even when the first unloading samples are still within the load tolerance. A thermal-drift hold is a tail of at least
//! `min_drift_points` samples whose load stays within `drift_tolerance·P_max` of the final load,
//! provided that final load is at least `min_drift_load_fraction·P_max` (a curve unloaded to
//! zero has no drift hold).

use crate::error::{IndentationError, Result};
use crate::segment::{Segment, SegmentKind};
use mesodem_core::checks::in_open;
use serde::{Deserialize, Serialize};

/// Settings of [`detect_segments`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SegmentationParams {
    /// Fraction of P_max within which the load counts as "at the peak" (default 0.005).
    pub hold_tolerance: f64,
    /// Fraction of P_max within which the tail load counts as constant (default 0.005).
    pub drift_tolerance: f64,
    /// Least number of samples of a drift hold (default 5).
    pub min_drift_points: usize,
    /// Least final load, as a fraction of P_max, of a drift hold (default 0.02).
    pub min_drift_load_fraction: f64,
}

impl Default for SegmentationParams {
    fn default() -> Self {
        Self {
            hold_tolerance: 0.005,
            drift_tolerance: 0.005,
            min_drift_points: 5,
            min_drift_load_fraction: 0.02,
        }
    }
}

impl SegmentationParams {
    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        in_open("hold_tolerance", self.hold_tolerance, 0.0, 0.5)?;
        in_open("drift_tolerance", self.drift_tolerance, 0.0, 0.5)?;
        in_open(
            "min_drift_load_fraction",
            self.min_drift_load_fraction,
            0.0,
            1.0,
        )?;
        Ok(())
    }
}

/// Splits a curve into segments from its load signal (see the module doc for the rule).
pub fn detect_segments(
    depth: &[f64],
    load: &[f64],
    params: &SegmentationParams,
) -> Result<Vec<Segment>> {
    params.validate()?;
    let n = load.len().min(depth.len());
    let load = &load[..n];
    if n < 3 {
        return Err(IndentationError::TooFewPoints {
            what: "segment detection",
            found: n,
            required: 3,
        });
    }
    let p_max = load.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !(p_max > 0.0) {
        return Err(IndentationError::NonPositiveLoad { p_max });
    }
    let thr = (1.0 - params.hold_tolerance) * p_max;
    let hold_start = load.iter().position(|&p| p >= thr).unwrap_or(0);
    let last_at_peak = load.iter().rposition(|&p| p >= thr).unwrap_or(hold_start);
    let mut unload_start = hold_start;
    for i in hold_start..=last_at_peak {
        if depth[i] >= depth[unload_start] {
            unload_start = i;
        }
    }
    let p_end = load[n - 1];
    let mut k = n - 1;
    while k > unload_start + 1 && (load[k - 1] - p_end).abs() <= params.drift_tolerance * p_max {
        k -= 1;
    }
    let drift = n - k >= params.min_drift_points
        && p_end >= params.min_drift_load_fraction * p_max
        && k > unload_start + 1;
    let unload_end = if drift { k } else { n };
    let mut segs = Vec::with_capacity(4);
    if hold_start > 0 {
        segs.push(Segment {
            kind: SegmentKind::Loading,
            start: 0,
            end: hold_start,
        });
    }
    if unload_start > hold_start {
        segs.push(Segment {
            kind: SegmentKind::Hold,
            start: hold_start,
            end: unload_start,
        });
    }
    if unload_end > unload_start + 1 {
        segs.push(Segment {
            kind: SegmentKind::Unloading,
            start: unload_start,
            end: unload_end,
        });
    }
    if drift {
        segs.push(Segment {
            kind: SegmentKind::ThermalDriftHold,
            start: k,
            end: n,
        });
    }
    Ok(segs)
}

/// Maps a vendor segment label to a kind: "drift" → thermal-drift hold, "unload" → unloading,
/// "hold"/"dwell" → hold, "load" → loading (checked in that order, case-insensitive).
pub fn kind_from_label(label: &str) -> Option<SegmentKind> {
    let l = label.to_lowercase();
    if l.contains("drift") {
        Some(SegmentKind::ThermalDriftHold)
    } else if l.contains("unload") {
        Some(SegmentKind::Unloading)
    } else if l.contains("hold") || l.contains("dwell") {
        Some(SegmentKind::Hold)
    } else if l.contains("load") {
        Some(SegmentKind::Loading)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn load_hold_unload_drift() {
        let mut p: Vec<f64> = (0..10).map(|i| f64::from(i) / 10.0).collect();
        p.extend([1.0, 1.0, 1.0]);
        p.extend((1..9).map(|i| 1.0 - f64::from(i) / 10.0));
        p.extend([0.2; 6]);
        let h: Vec<f64> = (0..p.len())
            .map(|i| if i <= 12 { i as f64 } else { 30.0 - i as f64 })
            .collect();
        let s = detect_segments(&h, &p, &SegmentationParams::default()).unwrap();
        let kinds: Vec<_> = s.iter().map(|s| s.kind).collect();
        assert_eq!(
            kinds,
            [
                SegmentKind::Loading,
                SegmentKind::Hold,
                SegmentKind::Unloading,
                SegmentKind::ThermalDriftHold
            ]
        );
        assert_eq!(s[2].start, 12); // last sample at the peak
        assert_eq!(s[3].start, 20);
        assert_eq!(s[3].end, p.len());
    }

    #[test]
    fn labels() {
        assert_eq!(
            kind_from_label("Unload From Peak Segment Type"),
            Some(SegmentKind::Unloading)
        );
        assert_eq!(
            kind_from_label("Thermal Drift Hold Segment"),
            Some(SegmentKind::ThermalDriftHold)
        );
        assert_eq!(
            kind_from_label("Load Segment Type"),
            Some(SegmentKind::Loading)
        );
        assert_eq!(kind_from_label("END"), None);
    }
}
