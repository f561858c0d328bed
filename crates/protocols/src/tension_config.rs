//! The direct tension test's configuration ([`TensionConfig`], Yang et al. 2026, §4.3.4):
//! grip speed and ramp, grips, measurement section, edge gauges, stop rule, modulus window and
//! crack-opening gauge, with the paper's values as defaults where it gives them. How they are
//! checked and run is `crate::tension`'s.

use serde::{Deserialize, Serialize};

use crate::RunConfig;

/// Configuration of the direct tension test; defaults are the paper's values where it gives
/// them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TensionConfig {
    /// Speed of each grip away from the centre (m/s; paper 10 mm/s).
    pub grip_velocity: f64,
    /// Duration of the smooth start of the grips (s, ≥ 0; a half-cosine ramp from rest to
    /// full speed). Default 4e-5 s, about four P-wave transits of the 40 mm prism (c ≈ 4 km/s).
    pub ramp_time: f64,
    /// Height fraction of each grip (paper 0.05).
    pub grip_fraction: f64,
    /// Height fraction of the central measurement section (default 1/3; not given by the
    /// paper).
    pub section_fraction: f64,
    /// Half-thickness of the edge gauges, in mean particle radii (default 1: the particles
    /// whose centres lie within one mean radius of the section's edge lines).
    pub edge_gauge_radii: f64,
    /// Stop when the stress falls below this fraction of the peak after the peak (default 0.5;
    /// the paper says only "after the peak").
    pub post_peak_fraction: f64,
    /// Optional strain limit (-) that also ends the test.
    pub max_strain: Option<f64>,
    /// Secant-modulus window as fractions of the peak stress (default 10 % and 40 %).
    pub modulus_window: [f64; 2],
    /// Distance between the crack-opening gauge lines, as a fraction of the width (default
    /// 0.5), centred on the most damaged section ([`crate::crack_opening`]).
    pub crack_gauge_length: f64,
    /// Integration and bookkeeping.
    pub run: RunConfig,
}

impl Default for TensionConfig {
    fn default() -> Self {
        Self {
            grip_velocity: 10e-3,
            ramp_time: 4e-5,
            grip_fraction: 0.05,
            section_fraction: 1.0 / 3.0,
            edge_gauge_radii: 1.0,
            post_peak_fraction: 0.5,
            max_strain: None,
            modulus_window: [0.1, 0.4],
            crack_gauge_length: 0.5,
            run: RunConfig::default(),
        }
    }
}
