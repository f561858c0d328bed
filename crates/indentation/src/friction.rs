//! Drucker–Prager friction coefficient α ↔ Mohr–Coulomb friction angle φ.
//!
//! Criterion σ_d + α σ_m − c_s ≤ 0 with σ_d = √J2 (Drucker & Prager 1952; assumed; UNCONFIRMED
//! for Cariou 2008). The matches below are DERIVED in `docs/indentation.md §"Friction angle"`.
//! The paper reports its "friction angle (α)" in degrees without saying which match it used,
//! so the convention is an explicit choice and is recorded in every inversion output.

use crate::error::{IndentationError, Result};
use serde::{Deserialize, Serialize};

/// Which Drucker–Prager/Mohr–Coulomb match converts α to φ.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum FrictionConvention {
    /// Outer cone (compression meridian): α = 2√3 sinφ/(3 − sinφ), c_s = 2√3 c cosφ/(3 − sinφ).
    CompressionMeridian,
    /// Inner cone (tension meridian): α = 2√3 sinφ/(3 + sinφ), c_s = 2√3 c cosφ/(3 + sinφ).
    TensionMeridian,
    /// Plane strain, associated flow: α = √3 sinφ/√(3 + sin²φ), c_s = √3 c cosφ/√(3 + sin²φ).
    PlaneStrain,
    /// Naive reading α = tanφ, c_s = c.
    Tangent,
}

const S3: f64 = 1.732_050_807_568_877_2;

impl FrictionConvention {
    /// α from φ (radians, 0 ≤ φ < π/2).
    pub fn alpha_from_angle(self, phi: f64) -> f64 {
        let s = phi.sin();
        match self {
            Self::CompressionMeridian => 2.0 * S3 * s / (3.0 - s),
            Self::TensionMeridian => 2.0 * S3 * s / (3.0 + s),
            Self::PlaneStrain => S3 * s / (3.0 + s * s).sqrt(),
            Self::Tangent => phi.tan(),
        }
    }

    /// Largest α that has a Mohr–Coulomb angle (√3, √3/2, √3/2, ∞).
    pub fn alpha_limit(self) -> f64 {
        match self {
            Self::CompressionMeridian => S3,
            Self::TensionMeridian | Self::PlaneStrain => S3 / 2.0,
            Self::Tangent => f64::INFINITY,
        }
    }

    /// φ (radians) from α ≥ 0; an error when α has no angle in this convention.
    pub fn angle_from_alpha(self, alpha: f64) -> Result<f64> {
        if !(alpha.is_finite() && alpha >= 0.0 && alpha < self.alpha_limit()) {
            return Err(IndentationError::AlphaWithoutAngle {
                alpha,
                limit: self.alpha_limit(),
            });
        }
        let s = match self {
            Self::CompressionMeridian => 3.0 * alpha / (2.0 * S3 + alpha),
            Self::TensionMeridian => 3.0 * alpha / (2.0 * S3 - alpha),
            Self::PlaneStrain => (3.0 * alpha * alpha / (3.0 - alpha * alpha)).sqrt(),
            Self::Tangent => return Ok(alpha.atan()),
        };
        Ok(s.min(1.0).asin())
    }

    /// Drucker–Prager cohesion c_s from the Mohr–Coulomb cohesion c at angle φ (radians).
    pub fn dp_cohesion(self, c: f64, phi: f64) -> f64 {
        let (s, co) = phi.sin_cos();
        match self {
            Self::CompressionMeridian => 2.0 * S3 * c * co / (3.0 - s),
            Self::TensionMeridian => 2.0 * S3 * c * co / (3.0 + s),
            Self::PlaneStrain => S3 * c * co / (3.0 + s * s).sqrt(),
            Self::Tangent => c,
        }
    }

    /// Mohr–Coulomb cohesion c from the Drucker–Prager c_s at angle φ (radians).
    pub fn mc_cohesion(self, c_s: f64, phi: f64) -> f64 {
        c_s / self.dp_cohesion(1.0, phi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The numbers of `docs/indentation.md §"Friction angle"` for the paper's angles 24.39°
    /// and 11.35°.
    #[test]
    fn paper_angles() {
        let d = |x: f64| x.to_radians();
        let c = [
            (FrictionConvention::CompressionMeridian, 0.553, 0.243),
            (FrictionConvention::TensionMeridian, 0.419, 0.213),
            (FrictionConvention::PlaneStrain, 0.402, 0.196),
            (FrictionConvention::Tangent, 0.453, 0.201),
        ];
        for (conv, a1, a2) in c {
            assert!(
                (conv.alpha_from_angle(d(24.39)) - a1).abs() < 5e-4,
                "{conv:?}"
            );
            assert!(
                (conv.alpha_from_angle(d(11.35)) - a2).abs() < 5e-4,
                "{conv:?}"
            );
            let back = conv
                .angle_from_alpha(conv.alpha_from_angle(d(24.39)))
                .unwrap();
            assert!((back - d(24.39)).abs() < 1e-12);
            assert!(
                (conv.mc_cohesion(conv.dp_cohesion(170e6, d(24.39)), d(24.39)) / 170e6 - 1.0).abs()
                    < 1e-14
            );
        }
        assert!(
            FrictionConvention::PlaneStrain
                .angle_from_alpha(0.9)
                .is_err()
        );
    }
}
