//! Homogenised strength of a porous Drucker–Prager solid (linear-comparison / modified-secant
//! homogenisation; Barthélémy & Dormieux 2003; Maghous, Dormieux & Barthélémy 2009; Cariou,
//! Ulm & Dormieux 2008). Derivation in `docs/indentation.md §"Strength criteria"`.
//!
//! With σ_d = √J2, solid cohesion c_s, friction α and packing density η the criterion is
//!
//!   Σ_d²/G̃ + Σ_m²/K̃ ≤ η (c_s − α Σ_m/η)²,   c_s − α Σ_m/η ≥ 0,
//!
//! where G̃(η), K̃(η) are the shear and bulk moduli of the porous medium, normalised by the
//! shear modulus of an incompressible solid, in the chosen scheme:
//!
//! - self-consistent (granular, η_0 = 1/2): G̃ = 3(2η − 1)/(2 + η), K̃ = 4ηG̃/(3(1 − η));
//! - Mori–Tanaka (matrix–pore, η_0 = 0): G̃ = 3η/(5 − 2η), K̃ = 4η/(3(1 − η)).
//!
//! Σ_m/η is the mean stress averaged over the solid (the pores carry none). The domain is an
//! ellipsoid when 1/K̃ > α²/η and one sheet of a hyperboloid (open in compression) otherwise;
//! in both cases it is the second-order cone
//!   (√η c_s − (α/√η) Σ_m, Σ_d-components/√G̃, Σ_m/√K̃) ∈ SOC(5).
//! At η = 1 it is Drucker–Prager; at α = 0 it is the modified-secant criterion of a porous
//! von Mises solid (for MT the classical (1 + 2φ/3)Σ_d² + (3φ/4)Σ_m² ≤ (1 − φ)²c², φ = 1 − η).

use crate::criterion::{AffineCone, StrengthCriterion, sqrt_j2_rows};
use crate::error::Result;
use mesodem_core::{Interval, InvalidValue};

/// Morphology of the porous solid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Morphology {
    /// Self-consistent (granular) scheme (Hill 1965), percolation threshold η_0 = 1/2.
    SelfConsistent,
    /// Mori–Tanaka (solid matrix with pores; Mori & Tanaka 1973), η_0 = 0.
    MoriTanaka,
}

impl Morphology {
    /// Percolation threshold η_0.
    pub fn percolation_threshold(self) -> f64 {
        match self {
            Self::SelfConsistent => 0.5,
            Self::MoriTanaka => 0.0,
        }
    }

    /// (G̃, K̃): moduli of the porous medium over the shear modulus of an incompressible solid.
    /// K̃ is infinite at η = 1.
    pub fn normalised_moduli(self, eta: f64) -> (f64, f64) {
        let g = match self {
            Self::SelfConsistent => 3.0 * (2.0 * eta - 1.0) / (2.0 + eta),
            Self::MoriTanaka => 3.0 * eta / (5.0 - 2.0 * eta),
        };
        let k = match self {
            Self::SelfConsistent => 4.0 * eta * g / (3.0 * (1.0 - eta)),
            Self::MoriTanaka => 4.0 * eta / (3.0 * (1.0 - eta)),
        };
        (g, k)
    }
}

/// The porous Drucker–Prager criterion of the module doc (Barthélémy & Dormieux 2003; Maghous,
/// Dormieux & Barthélémy 2009).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PorousDruckerPrager {
    /// Solid cohesion c_s, Pa.
    pub cohesion: f64,
    /// Solid friction coefficient α.
    pub alpha: f64,
    /// Packing density η (solid volume fraction).
    pub eta: f64,
    /// Homogenisation scheme.
    pub morphology: Morphology,
}

impl PorousDruckerPrager {
    /// Validates c_s > 0, 0 ≤ α < √3 and η_0 < η ≤ 1.
    pub fn new(cohesion: f64, alpha: f64, eta: f64, morphology: Morphology) -> Result<Self> {
        crate::criterion::DruckerPrager::new(cohesion, alpha)?;
        // (η_0, 1], η_0 = 1/2 self-consistent, 0 Mori–Tanaka
        InvalidValue::check(
            "eta",
            eta,
            Interval::open_closed(morphology.percolation_threshold(), 1.0),
        )?;
        Ok(Self {
            cohesion,
            alpha,
            eta,
            morphology,
        })
    }
}

impl StrengthCriterion for PorousDruckerPrager {
    fn cones(&self) -> Vec<AffineCone> {
        let (g, k) = self.morphology.normalised_moduli(self.eta);
        let se = self.eta.sqrt();
        let a3 = self.alpha / (3.0 * se);
        let mut rows = vec![([-a3, -a3, -a3, 0.0], se * self.cohesion)];
        rows.extend(sqrt_j2_rows(1.0 / g.sqrt()).map(|r| (r, 0.0)));
        if self.eta < 1.0 {
            let m = 1.0 / (3.0 * k.sqrt());
            rows.push(([m, m, m, 0.0], 0.0));
        }
        vec![AffineCone { rows }]
    }
    fn describe(&self) -> String {
        format!(
            "porous Drucker-Prager ({:?}), c_s = {} Pa, alpha = {}, eta = {}",
            self.morphology, self.cohesion, self.alpha, self.eta
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Σ_m, Σ_d on the boundary of the cone for a pure mean or pure shear stress.
    fn strength(cr: &PorousDruckerPrager, dir: [f64; 4]) -> f64 {
        // bisection on the scale t of σ = t·dir
        let ok = |t: f64| {
            cr.cones().iter().all(|k| {
                let u: Vec<f64> = k
                    .rows
                    .iter()
                    .map(|(g, h)| g.iter().zip(dir).map(|(a, b)| a * b * t).sum::<f64>() + h)
                    .collect();
                u[0] >= u[1..].iter().map(|x| x * x).sum::<f64>().sqrt()
            })
        };
        let (mut lo, mut hi) = (0.0, 1e3);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if ok(mid) { lo = mid } else { hi = mid }
        }
        lo
    }

    /// MT at α = 0 is the classical porous von Mises ellipse; η = 1 is Drucker–Prager.
    #[test]
    fn limits_of_the_porous_criterion() {
        let phi: f64 = 0.3;
        let mt = PorousDruckerPrager::new(1.0, 0.0, 1.0 - phi, Morphology::MoriTanaka).unwrap();
        // pure shear σ_rz: Σ_d = t, (1 + 2φ/3) t² = (1 − φ)²
        let t = strength(&mt, [0.0, 0.0, 0.0, 1.0]);
        assert!((t - (1.0 - phi) / (1.0 + 2.0 * phi / 3.0).sqrt()).abs() < 1e-9);
        // isotropic tension: (3φ/4) Σ_m² = (1 − φ)²
        let t = strength(&mt, [1.0, 1.0, 1.0, 0.0]);
        assert!((t - (1.0 - phi) / (0.75 * phi).sqrt()).abs() < 1e-9);
        // dense: DP tensile apex c/α and shear strength c
        let dp = PorousDruckerPrager::new(2.0, 0.4, 1.0, Morphology::SelfConsistent).unwrap();
        assert!((strength(&dp, [1.0, 1.0, 1.0, 0.0]) - 5.0).abs() < 1e-9);
        assert!((strength(&dp, [0.0, 0.0, 0.0, 1.0]) - 2.0).abs() < 1e-9);
        // SCS shear strength ∝ √(2η − 1) near η_0 = 1/2
        let s = |e: f64| {
            strength(
                &PorousDruckerPrager::new(1.0, 0.0, e, Morphology::SelfConsistent).unwrap(),
                [0.0, 0.0, 0.0, 1.0],
            )
        };
        assert!((s(0.5 + 4e-6) / s(0.5 + 1e-6) - 2.0).abs() < 1e-4);
        assert!(PorousDruckerPrager::new(1.0, 0.0, 0.5, Morphology::SelfConsistent).is_err());
    }
}
