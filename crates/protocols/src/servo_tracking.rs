//! How closely the lateral-strain-rate servo held its set-point ([`ServoTracking`]): the lateral
//! strain rate over windows of at least one time constant after the settle-in, and its
//! relative error over all windows and over the quiet ones (no break nearby).

use serde::{Deserialize, Serialize};

use crate::measurements::CurvePoint;
use crate::servo_gains::ServoGains;

/// Relative errors of the lateral strain rate over a set of windows.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct RateError {
    /// Windows measured.
    pub windows: usize,
    /// Root-mean-square relative error, (ε̇_l − r*)/r*.
    pub rms: f64,
    /// Largest absolute relative error.
    pub max: f64,
}

impl RateError {
    fn of(errors: impl Iterator<Item = f64>) -> Self {
        let (mut n, mut sum2, mut max) = (0usize, 0.0f64, 0.0f64);
        for e in errors {
            n += 1;
            sum2 += e * e;
            max = max.max(e.abs());
        }
        Self {
            windows: n,
            rms: if n > 0 { (sum2 / n as f64).sqrt() } else { 0.0 },
            max,
        }
    }
}

/// One window of the lateral strain rate after the switch.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RateWindow {
    /// Curve index of the window's first sample.
    pub start: usize,
    /// Curve index of its last sample.
    pub end: usize,
    /// Lateral strain rate over the window, Δε_l/Δt (1/s).
    pub rate: f64,
    /// `true` when no element broke from one settle-in (3τ) before the window to its end.
    pub quiet: bool,
}

/// How closely the servo held its set-point, and its gains.
///
/// The rate is measured over windows of at least one time constant τ (consecutive samples
/// joined until they span τ: the servo does not correct faster), from the switch plus the
/// settle-in 3τ on. Fracture events move the lateral gauges by the specimen's own dynamics, a
/// few microseconds, faster than any platen can act, and the servo needs a few τ to resume
/// the set-point after one (anti-windup, module docs). `quiet` counts only the windows with no
/// break from 3τ before them to their end: the controller's own tracking error.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ServoTracking {
    /// The gains derived at the switch.
    pub gains: ServoGains,
    /// Error over every window after the settle-in.
    pub all: RateError,
    /// Error over the quiet windows (no break from 3τ before the window to its end).
    pub quiet: RateError,
    /// The windows, in order.
    pub windows: Vec<RateWindow>,
    /// Curve indices of the samples that started a crack-arrest kick
    /// ([`crate::servo_control`], "Crack-arrest kicks").
    pub kicks: Vec<usize>,
}

/// The series the quiet rule reads from a curve: each sample's time (s) and cumulative count
/// of broken elements (tension and shear).
#[must_use]
pub fn break_series(curve: &[CurvePoint]) -> (Vec<f64>, Vec<u64>) {
    curve
        .iter()
        .map(|c| (c.time, c.broken_tension + c.broken_shear))
        .unzip()
}

/// The quiet rule of the tracking's windows: no element broke from `settle` (the servo's
/// settle-in 3τ, s) before sample `start` to sample `end`, i.e. the cumulative break count
/// `breaks` at `end` equals the count at the first sample whose `time` is at or after
/// `time[start] − settle`.
#[must_use]
pub fn no_break_since(time: &[f64], breaks: &[u64], start: usize, end: usize, settle: f64) -> bool {
    let from = time
        .iter()
        .position(|&t| t >= time[start] - settle)
        .unwrap_or(start);
    breaks[end] == breaks[from]
}

impl ServoTracking {
    /// The tracking of a curve: `time` (s since loading), `lateral` strain and cumulative
    /// `breaks` per sample.
    pub(crate) fn of(gains: ServoGains, time: &[f64], lateral: &[f64], breaks: &[u64]) -> Self {
        let ts = time[gains.switch_index];
        let start = time
            .iter()
            .position(|&t| t >= ts + gains.settle_time)
            .unwrap_or(time.len());
        let mut windows = Vec::new();
        let mut i = start;
        for j in start + 1..time.len() {
            if time[j] - time[i] >= gains.time_constant {
                let rate = (lateral[j] - lateral[i]) / (time[j] - time[i]);
                windows.push(RateWindow {
                    start: i,
                    end: j,
                    rate,
                    quiet: no_break_since(time, breaks, i, j, gains.settle_time),
                });
                i = j;
            }
        }
        let err = |w: &RateWindow| w.rate / gains.set_point - 1.0;
        Self {
            gains,
            all: RateError::of(windows.iter().map(err)),
            quiet: RateError::of(windows.iter().filter(|w| w.quiet).map(err)),
            windows,
            kicks: Vec::new(),
        }
    }
}

/// The windows' error on either side of the compressive peak ([`ServoTracking::around`]).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct AroundPeak {
    /// Quiet windows that end at or before the peak sample.
    pub quiet_before: RateError,
    /// Quiet windows that start at or after the peak sample.
    pub quiet_after: RateError,
    /// Every window that starts at or after the peak sample, fracture bursts included.
    pub all_after: RateError,
}

impl ServoTracking {
    /// The windows' relative error before and after the curve sample `peak`: how the servo
    /// held its set-point on the ascending branch and on the descending one. A window that
    /// holds the peak inside it (start < peak < end) counts on neither side.
    #[must_use]
    pub fn around(&self, peak: usize) -> AroundPeak {
        let err = |w: &RateWindow| w.rate / self.gains.set_point - 1.0;
        let before = || self.windows.iter().filter(|w| w.end <= peak);
        let after = || self.windows.iter().filter(|w| w.start >= peak);
        AroundPeak {
            quiet_before: RateError::of(before().filter(|w| w.quiet).map(err)),
            quiet_after: RateError::of(after().filter(|w| w.quiet).map(err)),
            all_after: RateError::of(after().map(err)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Gains switched at sample 2 with τ = 4 µs (windows of 4 samples from 3τ after the
    /// switch), and 200 sample times 1 µs apart.
    fn gains_and_times() -> (ServoGains, Vec<f64>) {
        let g = ServoGains {
            switch_index: 2,
            ..ServoGains::example(1e-6, 3, 1e-6, 4e-6)
        };
        (g, (0..200).map(|k| 1e-6 * k as f64).collect())
    }

    #[test]
    fn tracking_of_an_exact_ramp_has_no_error() {
        // windows start at the first sample 3τ after the switch and span one τ (4 samples)
        let (g, time) = gains_and_times();
        let lateral: Vec<f64> = time.iter().map(|t| 0.5 * t).collect();
        let mut breaks = vec![0u64; 200];
        let r = ServoTracking::of(g, &time, &lateral, &breaks);
        assert!(r.all.windows > 30 && r.quiet.windows == r.all.windows);
        assert!(r.all.max < 1e-9, "{}", r.all.max);
        let doubled: Vec<f64> = time.iter().map(|t| 1.0 * t).collect();
        let r = ServoTracking::of(g, &time, &doubled, &breaks);
        assert!((r.all.rms - 1.0).abs() < 1e-9);
        // a break at sample 100 takes out the windows that hold it or start within 3τ = 12
        // samples (12 µs) after it
        breaks[100..].fill(1);
        let r = ServoTracking::of(g, &time, &lateral, &breaks);
        let mut loud = 0;
        for w in &r.windows {
            let holds = w.end >= 100 && w.start < 100 + 12;
            assert_eq!(w.quiet, !holds, "{w:?}");
            loud += usize::from(holds);
        }
        assert!(loud >= 3, "{loud}");
    }

    #[test]
    fn the_peak_splits_the_windows_by_their_ends() {
        // a ramp at the set-point up to sample 100, at 1.5 × it after: the windows before
        // the peak have no error, those after it +50 %, and the one across it neither side
        let (g, time) = gains_and_times();
        let lateral: Vec<f64> = time
            .iter()
            .map(|&t| 0.5 * t.min(1e-4) + 0.75 * (t - 1e-4).max(0.0))
            .collect();
        let r = ServoTracking::of(g, &time, &lateral, &[0; 200]);
        let peak = 100;
        let split = r.around(peak);
        let across = r
            .windows
            .iter()
            .filter(|w| w.start < peak && w.end > peak)
            .count();
        let (before, after) = (split.quiet_before, split.quiet_after);
        assert_eq!(before.windows + after.windows + across, r.all.windows);
        assert!(before.windows > 10 && after.windows > 10);
        assert!(before.max < 1e-9, "{before:?}");
        assert!(
            (after.rms - 0.5).abs() < 1e-9 && (after.max - 0.5).abs() < 1e-9,
            "{after:?}"
        );
        assert_eq!(split.all_after, after);
        // a break just after the peak: the windows after it within 3τ (12 samples) are
        // loud and count in all_after only; the ascending branch keeps its windows
        let mut breaks = vec![0u64; 200];
        breaks[peak + 1..].fill(1);
        let loud = ServoTracking::of(g, &time, &lateral, &breaks).around(peak);
        assert_eq!(loud.quiet_before, before);
        assert_eq!(loud.all_after, after);
        assert!(loud.quiet_after.windows < after.windows, "{loud:?}");
    }
}
