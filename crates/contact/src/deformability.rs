//! The deformability method: contact stiffness from an effective modulus E* and a stiffness
//! ratio κ* (Potyondy & Cundall 2004; Itasca PFC `deformability emod kratio`), with the series
//! combination for contacts between particles of different phases (Yang et al. 2026, §4.2).

use mesodem_core::checks::{in_open, in_range, positive};
use mesodem_core::{Phase, Real};
use serde::{Deserialize, Serialize};

use crate::error::ContactError;
use crate::{ContactKinematics, SecondBody};

/// Effective contact modulus E* (Pa) and normal-to-shear stiffness ratio κ* of one phase.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ElasticProps {
    /// Effective modulus E* (Pa).
    pub modulus: Real,
    /// Stiffness ratio κ* = k_n/k_s (-).
    pub stiffness_ratio: Real,
}

impl ElasticProps {
    /// Validated properties: E* > 0 and κ* > 0.
    pub fn new(modulus: Real, stiffness_ratio: Real) -> Result<Self, ContactError> {
        let p = Self {
            modulus,
            stiffness_ratio,
        };
        p.validate()?;
        Ok(p)
    }

    /// Checks E* > 0 and κ* > 0, both finite.
    pub fn validate(&self) -> Result<(), ContactError> {
        positive("modulus", self.modulus)?;
        positive("stiffness_ratio", self.stiffness_ratio)?;
        Ok(())
    }
}

/// One value per [`Phase`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PhaseTable<T> {
    /// Value for cement paste.
    pub paste: T,
    /// Value for aggregate.
    pub aggregate: T,
}

impl<T: Copy> PhaseTable<T> {
    /// The same value for both phases.
    pub fn uniform(value: T) -> Self {
        Self {
            paste: value,
            aggregate: value,
        }
    }

    /// The value of `phase`.
    #[inline]
    pub fn get(&self, phase: Phase) -> T {
        match phase {
            Phase::Paste => self.paste,
            Phase::Aggregate => self.aggregate,
        }
    }
}

impl PhaseTable<ElasticProps> {
    /// Validates both entries.
    pub fn validate(&self) -> Result<(), ContactError> {
        self.paste.validate()?;
        self.aggregate.validate()
    }
}

/// Interface stiffnesses per unit area `(k_n, k_s)` in Pa/m.
///
/// Each body is a spring of length R_b and modulus E*_b in series:
/// k_n = 1/(R₁/E*₁ + R₂/E*₂), k_s = 1/(R₁κ*₁/E*₁ + R₂κ*₂/E*₂). For equal phases this is
/// PFC's k_n = E*/(R₁ + R₂), k_s = k_n/κ*; against a wall the length is R₁ alone
/// (Potyondy & Cundall 2004; Itasca PFC `deformability emod kratio`; the length rule INFERRED
/// from Itasca's two-grain test, `docs/theory.md §"Deformability method"`; the series form
/// CHOSEN after Yang et al. 2026, §4.2).
#[inline]
#[must_use]
pub fn stiffness_per_area(
    kin: &ContactKinematics,
    props: &PhaseTable<ElasticProps>,
) -> (Real, Real) {
    let p1 = props.get(kin.phase1);
    let (cn, cs) = (
        kin.radius1 / p1.modulus,
        kin.radius1 * p1.stiffness_ratio / p1.modulus,
    );
    let (cn, cs) = match kin.second {
        SecondBody::Disk => {
            let p2 = props.get(kin.phase2);
            (
                cn + kin.radius2 / p2.modulus,
                cs + kin.radius2 * p2.stiffness_ratio / p2.modulus,
            )
        }
        SecondBody::Wall => (cn, cs),
    };
    (1.0 / cn, 1.0 / cs)
}

/// First estimate of (E*, κ*) from a target 2-D modulus E and Poisson ratio ν.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DeformabilityEstimate {
    /// Effective modulus E* (Pa).
    pub modulus: Real,
    /// Stiffness ratio κ*.
    pub stiffness_ratio: Real,
    /// Contact density ρ = 2C(1 − n)/π used.
    pub contact_density: Real,
}

/// **An estimate, not a calibration.** Affine (Voigt, uniform-strain) inversion of an isotropic
/// 2-D disk packing with coordination number `coordination`, porosity `porosity` and radius
/// multiplier λ (Voigt 1889 uniform strain; DERIVED, `docs/theory.md §"Affine elastic estimate"`):
///
/// E_2D = ρ K_n (K_n + K_s)/(3K_n + K_s), ν_2D = (κ − 1)/(3κ + 1), ρ = 2C(1 − n)/π,
/// K_n = λE*, so κ = (1 + ν)/(1 − 3ν) and E* = E(3κ + 1)/(λρ(κ + 1)).
///
/// Real packings are softer than the affine bound; the elastic protocol calibrates E* and κ*.
/// `E` and `ν` are read as 2-D (plane-stress) values; ν must be in (−1, 1/3).
pub fn estimate_deformability(
    modulus: Real,
    poisson: Real,
    coordination: Real,
    porosity: Real,
    radius_multiplier: Real,
) -> Result<DeformabilityEstimate, ContactError> {
    positive("modulus", modulus)?;
    in_open("poisson", poisson, -1.0, 1.0 / 3.0)?;
    positive("coordination", coordination)?;
    in_range("porosity", porosity, 0.0, 1.0)?;
    positive("radius_multiplier", radius_multiplier)?;
    let kappa = (1.0 + poisson) / (1.0 - 3.0 * poisson);
    let rho = 2.0 * coordination * (1.0 - porosity) / std::f64::consts::PI;
    let e_star = modulus * (3.0 * kappa + 1.0) / (radius_multiplier * rho * (kappa + 1.0));
    Ok(DeformabilityEstimate {
        modulus: e_star,
        stiffness_ratio: kappa,
        contact_density: rho,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::DiskState;
    use mesodem_core::Vec2;

    fn kin(r1: f64, r2: f64, p1: Phase, p2: Phase) -> ContactKinematics {
        let d = |x: f64, r: f64, phase| DiskState {
            position: Vec2::new(x, 0.0),
            velocity: Vec2::ZERO,
            spin: 0.0,
            radius: r,
            mass: 1.0,
            phase,
        };
        ContactKinematics::disk_disk(&d(0.0, r1, p1), &d(r1 + r2, r2, p2), 1.0, 1.0)
    }

    #[test]
    fn same_phase_reduces_to_pfc_formula() {
        let props = PhaseTable::uniform(ElasticProps::new(29e9, 2.3).unwrap());
        let (kn, ks) =
            stiffness_per_area(&kin(6.25e-3, 6.25e-3, Phase::Paste, Phase::Paste), &props);
        // Itasca two-grain test: k_n = 2.32e12 Pa/m, k_s = 1.0087e12 Pa/m (fistPkg Test-TwoGrains)
        approx::assert_relative_eq!(kn, 2.32e12, max_relative = 1e-12);
        approx::assert_relative_eq!(ks, 2.32e12 / 2.3, max_relative = 1e-12);
    }

    #[test]
    fn mixed_phases_are_springs_in_series() {
        let props = PhaseTable {
            paste: ElasticProps::new(35e9, 3.0).unwrap(),
            aggregate: ElasticProps::new(70e9, 2.4).unwrap(),
        };
        let k = kin(1e-3, 4e-3, Phase::Paste, Phase::Aggregate);
        let (kn, ks) = stiffness_per_area(&k, &props);
        approx::assert_relative_eq!(kn, 1.0 / (1e-3 / 35e9 + 4e-3 / 70e9), max_relative = 1e-14);
        approx::assert_relative_eq!(
            ks,
            1.0 / (3e-3 / 35e9 + 9.6e-3 / 70e9),
            max_relative = 1e-14
        );
        // symmetric in the two bodies
        let (kn2, ks2) = stiffness_per_area(&k.swapped(), &props);
        approx::assert_relative_eq!(kn, kn2, max_relative = 1e-15);
        approx::assert_relative_eq!(ks, ks2, max_relative = 1e-15);
    }

    #[test]
    fn estimate_inverts_the_affine_formulas() {
        let est = estimate_deformability(35e9, 0.2, 4.0, 0.16, 1.0).unwrap();
        let kn = est.modulus;
        let ks = kn / est.stiffness_ratio;
        let e = est.contact_density * kn * (kn + ks) / (3.0 * kn + ks);
        let nu = (kn - ks) / (3.0 * kn + ks);
        approx::assert_relative_eq!(e, 35e9, max_relative = 1e-12);
        approx::assert_relative_eq!(nu, 0.2, max_relative = 1e-12);
        // docs/theory.md §"Affine elastic estimate": ν = 0.2 needs κ ≈ 3.0
        approx::assert_relative_eq!(est.stiffness_ratio, 3.0, max_relative = 1e-12);
        assert!(matches!(
            estimate_deformability(35e9, 1.0 / 3.0, 4.0, 0.16, 1.0),
            Err(ContactError::Invalid(mesodem_core::InvalidValue {
                name: "poisson",
                ..
            }))
        ));
        assert!(estimate_deformability(f64::NAN, 0.2, 4.0, 0.1, 1.0).is_err());
    }
}
