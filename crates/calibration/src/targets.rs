//! Experimental targets of a calibration (Yang et al. 2026, §3.1; the concretes' ν, §4.3.1).
//!
//! All values SI: strengths and moduli in Pa, strains as fractions (0.003 = 0.30 %).

use mesodem_core::checks::{in_open, positive};
use serde::{Deserialize, Serialize};

use crate::error::{CalibrationError, Result};

/// What the calibrated model must reproduce, measured on the concrete.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Targets {
    /// Flexural strength of the four-point beams (Pa; paper ≈ 8 / 10 MPa).
    pub flexural_strength: f64,
    /// Compressive strength of the cylinders (Pa; paper 140 / 155 MPa).
    pub compressive_strength: f64,
    /// Elastic modulus in compression (Pa; paper 43.10 / 47.53 GPa).
    pub elastic_modulus: f64,
    /// Interval of the compressive failure strain, `[low, high]` as fractions
    /// (paper 0.30–0.45 %: `[0.0030, 0.0045]`).
    pub failure_strain: [f64; 2],
    /// Poisson ratio of the concrete (paper §4.3.1, from the compression tests: 0.22), the
    /// deformability stage's second target.
    #[serde(default = "concrete_poisson")]
    pub poisson_ratio: f64,
}

/// The paper's Poisson ratio of both concretes (§4.3.1).
#[must_use]
pub fn concrete_poisson() -> f64 {
    0.22
}

/// The compressive failure strain of both of the paper's concretes (§3.1: 0.30–0.45 %).
pub const PAPER_FAILURE_STRAIN: [f64; 2] = [0.0030, 0.0045];

impl Targets {
    /// One of the paper's concretes: its flexural strength, compressive strength and modulus
    /// (Pa), with the failure strain ([`PAPER_FAILURE_STRAIN`]) and Poisson ratio
    /// ([`concrete_poisson`]) that the paper gives for both.
    #[must_use]
    pub fn paper(flexural_strength: f64, compressive_strength: f64, elastic_modulus: f64) -> Self {
        Self {
            flexural_strength,
            compressive_strength,
            elastic_modulus,
            failure_strain: PAPER_FAILURE_STRAIN,
            poisson_ratio: concrete_poisson(),
        }
    }

    /// Refuses inconsistent targets: every value finite and > 0; failure strains in (0, 1)
    /// with low ≤ high; flexural strength below the compressive strength; and the strain
    /// σ_c/E a linear-elastic material would need to reach the compressive strength not above
    /// the upper failure strain (a secant modulus at the peak cannot exceed the initial one).
    pub fn validate(&self) -> Result<()> {
        positive("targets.flexural_strength", self.flexural_strength)?;
        positive("targets.compressive_strength", self.compressive_strength)?;
        positive("targets.elastic_modulus", self.elastic_modulus)?;
        in_open("targets.poisson_ratio", self.poisson_ratio, -1.0, 0.5)?;
        let [lo, hi] = self.failure_strain;
        for (field, v) in [
            ("targets.failure_strain[0]", lo),
            ("targets.failure_strain[1]", hi),
        ] {
            in_open(field, v, 0.0, 1.0)?;
        }
        // (field, value, other, limit, consistent), in the order above
        let elastic_strain = self.compressive_strength / self.elastic_modulus;
        for (field, value, other, limit, consistent) in [
            (
                "targets.failure_strain[0]",
                lo,
                "targets.failure_strain[1]",
                hi,
                lo <= hi,
            ),
            (
                "targets.flexural_strength",
                self.flexural_strength,
                "targets.compressive_strength",
                self.compressive_strength,
                self.flexural_strength < self.compressive_strength,
            ),
            (
                "compressive_strength / elastic_modulus",
                elastic_strain,
                "targets.failure_strain[1]",
                hi,
                elastic_strain <= hi,
            ),
        ] {
            if !consistent {
                return Err(CalibrationError::InconsistentTargets {
                    field,
                    value,
                    other,
                    limit,
                });
            }
        }
        Ok(())
    }

    /// The middle of the failure-strain interval.
    #[must_use]
    pub fn failure_strain_mid(&self) -> f64 {
        0.5 * (self.failure_strain[0] + self.failure_strain[1])
    }
}

/// The signed relative error (value − reference)/reference (the study's unsigned one is
/// `absolute_relative_error`); `None` when the reference is zero or either value is not finite.
#[must_use]
pub fn signed_relative_error(value: f64, reference: f64) -> Option<f64> {
    let e = (value - reference) / reference;
    (e.is_finite() && reference.abs() > 0.0).then_some(e)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ok() -> Targets {
        Targets {
            flexural_strength: 8e6,
            compressive_strength: 140e6,
            elastic_modulus: 43.1e9,
            failure_strain: [0.003, 0.0045],
            poisson_ratio: 0.22,
        }
    }

    #[test]
    fn paper_targets_pass() {
        ok().validate().unwrap();
        assert!((ok().failure_strain_mid() - 0.00375).abs() < 1e-15);
    }

    #[test]
    fn each_inconsistency_has_its_typed_error() {
        // a value outside its admissible set: `Invalid`, naming the field
        for (t, name) in [
            (
                Targets {
                    flexural_strength: f64::NAN,
                    ..ok()
                },
                "targets.flexural_strength",
            ),
            (
                Targets {
                    compressive_strength: -1.0,
                    ..ok()
                },
                "targets.compressive_strength",
            ),
            (
                Targets {
                    failure_strain: [0.003, 1.5],
                    ..ok()
                },
                "targets.failure_strain[1]",
            ),
        ] {
            assert!(
                matches!(
                    t.validate(),
                    Err(CalibrationError::Invalid(mesodem_core::InvalidValue { name: n, .. }))
                        if n == name
                ),
                "{t:?}"
            );
        }
        // two targets that contradict each other: `InconsistentTargets`, naming the first
        for (t, field) in [
            (
                Targets {
                    flexural_strength: 150e6,
                    ..ok()
                },
                "targets.flexural_strength",
            ),
            (
                Targets {
                    failure_strain: [0.0045, 0.003],
                    ..ok()
                },
                "targets.failure_strain[0]",
            ),
            (
                Targets {
                    elastic_modulus: 10e9,
                    ..ok()
                },
                "compressive_strength / elastic_modulus",
            ),
        ] {
            assert!(
                matches!(
                    t.validate(),
                    Err(CalibrationError::InconsistentTargets { field: f, .. }) if f == field
                ),
                "{t:?}"
            );
        }
    }

    #[test]
    fn relative_error_is_signed_and_guarded() {
        assert!((signed_relative_error(110.0, 100.0).unwrap() - 0.1).abs() < 1e-15);
        assert!(signed_relative_error(1.0, 0.0).is_none());
    }
}
