//! Which virtual test: the one name of the protocols, shared by the work–precision study and
//! the calibration's runs.

use serde::{Deserialize, Serialize};

use crate::{BiaxialConfig, BrazilianConfig, CompressionConfig, FlexureConfig, TensionConfig};

/// The virtual test (Yang et al. 2026, §4.3.2–4.3.4; the Brazilian test is not in the paper).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Protocol {
    /// Four-point flexure ([`crate::run_flexure`], §4.3.2).
    Flexure,
    /// Uniaxial compression ([`crate::run_compression`], §4.3.3).
    Compression,
    /// Direct tension ([`crate::run_tension`], §4.3.4).
    Tension,
    /// Brazilian splitting ([`crate::run_brazilian`]; not a calibration stage).
    Brazilian,
    /// Confined (biaxial) compression ([`crate::run_biaxial`]; not a calibration stage).
    Biaxial,
}

impl Protocol {
    /// Lower-case name (CSV, file names).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Protocol::Flexure => "flexure",
            Protocol::Compression => "compression",
            Protocol::Tension => "tension",
            Protocol::Brazilian => "brazilian",
            Protocol::Biaxial => "biaxial",
        }
    }

    /// The paper's loading velocity of the protocol (m/s): punches 5 mm/s, platens and grips
    /// 10 mm/s (Yang et al. 2026, §4.3.2–4.3.4); the Brazilian and biaxial platens take the
    /// compression platens' 10 mm/s.
    #[must_use]
    pub fn paper_velocity(self) -> f64 {
        match self {
            Protocol::Flexure => FlexureConfig::default().punch_velocity,
            Protocol::Compression => CompressionConfig::default().platen_velocity,
            Protocol::Tension => TensionConfig::default().grip_velocity,
            Protocol::Brazilian => BrazilianConfig::default().platen_velocity,
            Protocol::Biaxial => BiaxialConfig::default().platen_velocity,
        }
    }
}
