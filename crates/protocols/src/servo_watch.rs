//! Whether the lateral-strain servo still holds its set-point (module
//! [`crate::servo_control`], "Losing the set-point").
//!
//! The servo's tracking record measures the lateral strain rate over windows of one time constant τ
//! (consecutive samples joined until they span τ) from the switch plus the settle-in 3τ, and
//! calls a window quiet when no element broke from 3τ before it to its end
//! ([`crate::ServoTracking`]). A servo that holds its set-point keeps the rate of a quiet window
//! within 10 % of r* (the tolerance; the quick prism's quiet windows before the peak
//! stay within 3 %). The watch counts the quiet windows in a row that miss it by more; a
//! window with a break, or one within the tolerance, starts the count again. After
//! [`LOST_WINDOWS`] = 10 in a row, ten of the servo's own correction times on a branch where
//! nothing breaks, the loop is cycling or stuck rather than following (a control-loop monitor
//! counts a loop's failures in the same way: Hägglund 1995, Control Eng Pract 3:1543), and the
//! run stops ([`crate::StopReason::LateralControlLost`]).
//!
//! What it ends is a fractured prism's residual load path (the quick prism, seed 4, μ = 0,
//! docs/validation.md): after the collapse is arrested at 35 % of the peak nothing breaks for
//! 12 ms, the side gauges' lateral strain moves in antiphase with the platens
//! (Δε_l/Δε_a = −8 over the cycle), and the platens cycle between ±v₀ with a period of 60 µs
//! without advancing the lateral strain at r* (quiet windows: rms error 11, against 0.003
//! before the peak). The cycle is the speed clamp's, not the loop gain's: τ doubled three
//! times (with the anti-windup range) left it as it was.

/// Relative error of a window's lateral strain rate beyond which it misses the set-point.
const RATE_TOLERANCE: f64 = 0.1;
/// Quiet windows in a row that miss the set-point before the watch calls the loop lost.
pub(crate) const LOST_WINDOWS: usize = 10;
/// Settle-in after the switch, in time constants (e⁻³ ≈ 5 %).
const SETTLE: f64 = 3.0;

/// The watch's state: the open window's start (time, lateral strain), the time of the last
/// sample with a new break, the quiet misses in a row. A function of the samples.
#[derive(Debug, Clone, Default)]
pub(crate) struct ControlWatch {
    window: Option<(f64, f64)>,
    last_break: Option<f64>,
    broken: u64,
    misses: usize,
}

impl ControlWatch {
    /// Observes the sample at time `t` from the switch (s) with lateral strain `lateral` and
    /// `broken` elements, under the time constant `tau` (s) and the set-point `set_point`
    /// (1/s); `true` when [`LOST_WINDOWS`] quiet windows of `tau` in a row have missed the
    /// set-point by more than 10 %, from the settle-in 3τ after the switch on.
    pub fn observe(&mut self, tau: f64, set_point: f64, t: f64, lateral: f64, broken: u64) -> bool {
        if broken > self.broken {
            self.broken = broken;
            self.last_break = Some(t);
        }
        if t < SETTLE * tau {
            return false;
        }
        let Some((t0, x0)) = self.window else {
            self.window = Some((t, lateral));
            return false;
        };
        if t - t0 < tau {
            return false;
        }
        self.window = Some((t, lateral));
        let quiet = self.last_break.is_none_or(|b| b < t0 - SETTLE * tau);
        let error = ((lateral - x0) / (t - t0) / set_point - 1.0).abs();
        if quiet && error > RATE_TOLERANCE {
            self.misses += 1;
        } else {
            self.misses = 0;
        }
        self.misses >= LOST_WINDOWS
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// r* = 0.5 /s, τ = 3.5e-5 s (settle-in 1.05e-4 s), samples every 1e-5 s: feeds `n` samples from sample `from`, the lateral strain at `rate`, a break at the
    /// samples in `breaks`; the sample at which the watch first says lost.
    fn feed(
        w: &mut ControlWatch,
        from: usize,
        n: usize,
        rate: f64,
        breaks: &[usize],
    ) -> Option<usize> {
        let mut lost = None;
        for k in from..from + n {
            let t = 1e-5 * k as f64;
            let b = breaks.iter().filter(|&&i| i <= k).count() as u64;
            if w.observe(3.5e-5, 0.5, t, rate * t, b) && lost.is_none() {
                lost = Some(k);
            }
        }
        lost
    }

    #[test]
    fn a_held_rate_is_never_lost() {
        let mut w = ControlWatch::default();
        assert_eq!(feed(&mut w, 0, 2000, 0.5 * 1.09, &[]), None);
    }

    #[test]
    fn ten_quiet_windows_off_the_set_point_are_lost() {
        // windows of 4 samples (the first sample 3.5e-5 s after the start) from the settle-in
        // (sample 11): the 10th window that misses ends at sample 11 + 4·10
        for rate in [0.5 * 1.11, 0.5 * 0.89, 0.0, -0.5] {
            let mut w = ControlWatch::default();
            assert_eq!(feed(&mut w, 0, 200, rate, &[]), Some(51), "{rate}");
        }
    }

    #[test]
    fn breaks_start_the_count_again() {
        // a break at sample 40: a window is quiet from its start 3τ after the break (sample
        // 51 on), and ten quiet windows from there end at sample 91
        let mut w = ControlWatch::default();
        assert_eq!(feed(&mut w, 0, 400, 0.0, &[40]), Some(91));
    }
}
