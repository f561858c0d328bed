//! Curve quality control: sudden jumps (pop-ins, pore collapse, cracking) on loading or
//! unloading (Yang et al. 2026, §3.2: about 5 % of the curves were discarded for such jumps;
//! the detector below is CHOSEN, no source gives one).
//!
//! Detector, applied to the depth and the load channel of the loading and the unloading
//! segment (samples below `ignore_below_load_fraction·P_max` are skipped: surface contact):
//! increments d_i = x_(i+1) − x_i; local trend m_i = median of the `window` increments on each
//! side of i (i itself left out); residual r_i = d_i − m_i; robust noise σ = 1.4826·median|r|
//! (the normal-consistent median absolute deviation, Hampel 1974).
//! A jump is |r_i| > max(k·σ, f·scale, ρ·|m_i|), scale = h_max (depth) or P_max (load): it must
//! stand out of the noise, be a visible fraction of the test, and be several local steps wide.

use crate::curve::IndentationCurve;
use crate::error::Result;
use crate::segment::SegmentKind;
use mesodem_core::checks::{at_least, in_open, positive};
use mesodem_core::math::median;
use serde::{Deserialize, Serialize};

/// Settings of [`check_curve`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct QualityParams {
    /// k: jump size in robust standard deviations of the increment residual (default 10).
    pub noise_factor: f64,
    /// f: least jump as a fraction of h_max or P_max (default 0.002).
    pub min_jump_fraction: f64,
    /// ρ: least jump in local steps (default 3).
    pub step_factor: f64,
    /// Samples below this fraction of P_max are not checked (default 0.05).
    pub ignore_below_load_fraction: f64,
    /// Neighbours on each side used for the local trend (default 3).
    pub window: usize,
}

impl Default for QualityParams {
    fn default() -> Self {
        Self {
            noise_factor: 10.0,
            min_jump_fraction: 0.002,
            step_factor: 3.0,
            ignore_below_load_fraction: 0.05,
            window: 3,
        }
    }
}

impl QualityParams {
    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        positive("noise_factor", self.noise_factor)?;
        in_open("min_jump_fraction", self.min_jump_fraction, 0.0, 1.0)?;
        positive("step_factor", self.step_factor)?;
        in_open(
            "ignore_below_load_fraction",
            self.ignore_below_load_fraction,
            -1e-300,
            1.0,
        )?;
        at_least("window", self.window as f64, 1.0)?;
        Ok(())
    }
}

/// Which channel jumped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Channel {
    /// Depth.
    Depth,
    /// Load.
    Load,
}

/// One detected jump.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Jump {
    /// Segment it occurred in.
    pub segment: SegmentKind,
    /// Channel that jumped.
    pub channel: Channel,
    /// Sample index before the jump.
    pub index: usize,
    /// Jump size relative to the local trend (m or N).
    pub size: f64,
    /// Load at the jump (N).
    pub load: f64,
}

impl Jump {
    /// A one-line reason for reports, e.g. `depth jump of 190.0 nm on loading at 3.75 N`.
    pub fn reason(&self) -> String {
        match self.channel {
            Channel::Depth => format!(
                "depth jump of {:.1} nm on {} at {:.4} N",
                self.size * 1e9,
                self.segment.name(),
                self.load
            ),
            Channel::Load => format!(
                "load jump of {:.3} mN on {} at {:.4} N",
                self.size * 1e3,
                self.segment.name(),
                self.load
            ),
        }
    }
}

/// Finds sudden jumps on every loading and unloading segment (all cycles; see the module
/// doc). An empty list means the curve passes.
pub fn check_curve(curve: &IndentationCurve, params: &QualityParams) -> Result<Vec<Jump>> {
    params.validate()?;
    let p_max = curve.load.iter().copied().fold(0.0, f64::max);
    let h_max = curve.depth.iter().copied().fold(0.0, f64::max);
    let mut jumps = Vec::new();
    let checked = curve
        .segments
        .iter()
        .filter(|s| matches!(s.kind, SegmentKind::Loading | SegmentKind::Unloading));
    for &seg in checked {
        let kind = seg.kind;
        let idx: Vec<usize> = (seg.start..seg.end)
            .filter(|&i| curve.load[i] >= params.ignore_below_load_fraction * p_max)
            .collect();
        for (channel, x, scale) in [
            (Channel::Depth, &curve.depth, h_max),
            (Channel::Load, &curve.load, p_max),
        ] {
            let d: Vec<f64> = idx.windows(2).map(|w| x[w[1]] - x[w[0]]).collect();
            if d.len() < 2 * params.window + 1 {
                continue;
            }
            let w = params.window;
            let trend: Vec<f64> = (0..d.len())
                .map(|i| {
                    let mut nb: Vec<f64> = (i.saturating_sub(w)..(i + w + 1).min(d.len()))
                        .filter(|&j| j != i)
                        .map(|j| d[j])
                        .collect();
                    median(&mut nb)
                })
                .collect();
            let r: Vec<f64> = d.iter().zip(&trend).map(|(a, b)| a - b).collect();
            let mut ar: Vec<f64> = r.iter().map(|v| v.abs()).collect();
            let sigma = 1.4826 * median(&mut ar);
            for i in 0..d.len() {
                let thr = (params.noise_factor * sigma)
                    .max(params.min_jump_fraction * scale)
                    .max(params.step_factor * trend[i].abs());
                if r[i].abs() > thr {
                    jumps.push(Jump {
                        segment: kind,
                        channel,
                        index: idx[i],
                        size: r[i],
                        load: curve.load[idx[i]],
                    });
                }
            }
        }
    }
    Ok(jumps)
}
