//! The uniaxial compression test's configuration ([`CompressionConfig`], Yang et al. 2026,
//! §4.3.3): platen speed and ramp, stop rule, modulus window, measurement region, side gauges,
//! platen overhang and control, with the paper's values as defaults. How they are checked and
//! run is `crate::compression`'s.

use serde::{Deserialize, Serialize};

use crate::RunConfig;
use crate::servo_control::PlatenControl;

/// Configuration of the compression test; defaults are the paper's values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CompressionConfig {
    /// Speed of each platen toward the centre (m/s; paper 10 mm/s).
    pub platen_velocity: f64,
    /// Stop when the stress falls below this fraction of the peak after the peak (paper 0.7;
    /// under [`PlatenControl::LateralStrainRate`] its own fraction applies).
    pub post_peak_fraction: f64,
    /// Duration of the smooth start of the platens (s, ≥ 0; a half-cosine ramp from rest to
    /// full speed). Default 4e-5 s, about four P-wave transits of the 40 mm prism (c ≈ 4 km/s).
    pub ramp_time: f64,
    /// Optional axial-strain limit (-) that also ends the test (elastic-only runs).
    pub max_strain: Option<f64>,
    /// Secant-modulus window as fractions of the peak stress (default 10 % and 40 %).
    pub modulus_window: [f64; 2],
    /// Central measurement region as fractions of the outline (width, height); default
    /// (1.0, 0.6): the whole width, away from the platens.
    pub region: [f64; 2],
    /// Height fraction (centred) of the side gauges for the lateral strain (default 0.5).
    pub side_gauge_height: f64,
    /// Platen overhang beyond each side, as a fraction of the width (default 0.5).
    pub platen_overhang: f64,
    /// How the platens are driven (default [`PlatenControl::Axial`], the constant speed;
    /// [`PlatenControl::LateralStrainRate`] for the post-peak, [`crate::servo_control`]).
    pub control: PlatenControl,
    /// Integration and bookkeeping.
    pub run: RunConfig,
}

impl Default for CompressionConfig {
    fn default() -> Self {
        Self {
            platen_velocity: 10e-3,
            ramp_time: 4e-5,
            post_peak_fraction: 0.7,
            max_strain: None,
            modulus_window: [0.1, 0.4],
            region: [1.0, 0.6],
            side_gauge_height: 0.5,
            platen_overhang: 0.5,
            control: PlatenControl::Axial,
            run: RunConfig::default(),
        }
    }
}
