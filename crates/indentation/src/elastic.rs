//! Isotropic elastic constants and their conversions (`docs/indentation.md §"Homogenisation"`).
//!
//! E = 9KG/(3K + G), ν = (3K − 2G)/(2(3K + G)), K = E/(3(1 − 2ν)), G = E/(2(1 + ν)),
//! indentation modulus M = 4G(3K + G)/(3K + 4G) = E/(1 − ν²) (Yang et al. 2026, Eq. 15).
//! 2-D (in-plane) constants: κ (σ_αα/2 = κ ε_αα) and μ; plane strain κ = K + G/3,
//! plane stress κ = E/(2(1 − ν)); E_2D = 4κμ/(κ + μ), ν_2D = (κ − μ)/(κ + μ).

use crate::error::Result;
use mesodem_core::checks::{in_open, non_negative, positive};
use serde::{Deserialize, Serialize};

/// An isotropic 3-D material by bulk modulus K and shear modulus G (Pa).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Isotropic {
    /// Bulk modulus K (Pa).
    pub bulk: f64,
    /// Shear modulus G (Pa).
    pub shear: f64,
}

impl Isotropic {
    /// From K and G; both finite, K ≥ 0, G ≥ 0 (zero is allowed: pores).
    pub fn new(bulk: f64, shear: f64) -> Result<Self> {
        non_negative("bulk modulus", bulk)?;
        non_negative("shear modulus", shear)?;
        Ok(Self { bulk, shear })
    }

    /// From Young's modulus E > 0 and Poisson's ratio −1 < ν < 1/2.
    pub fn from_young_poisson(young: f64, poisson: f64) -> Result<Self> {
        positive("Young's modulus", young)?;
        in_open("Poisson's ratio", poisson, -1.0, 0.5)?;
        Ok(Self {
            bulk: young / (3.0 * (1.0 - 2.0 * poisson)),
            shear: young / (2.0 * (1.0 + poisson)),
        })
    }

    /// A void (K = G = 0).
    pub const VOID: Self = Self {
        bulk: 0.0,
        shear: 0.0,
    };

    /// Young's modulus E = 9KG/(3K + G).
    pub fn young(&self) -> f64 {
        let d = 3.0 * self.bulk + self.shear;
        if d > 0.0 {
            9.0 * self.bulk * self.shear / d
        } else {
            0.0
        }
    }

    /// Poisson's ratio ν = (3K − 2G)/(2(3K + G)).
    pub fn poisson(&self) -> f64 {
        (3.0 * self.bulk - 2.0 * self.shear) / (2.0 * (3.0 * self.bulk + self.shear))
    }

    /// Indentation modulus M = 4G(3K + G)/(3K + 4G) = E/(1 − ν²).
    pub fn indentation_modulus(&self) -> f64 {
        let d = 3.0 * self.bulk + 4.0 * self.shear;
        if d > 0.0 {
            4.0 * self.shear * (3.0 * self.bulk + self.shear) / d
        } else {
            0.0
        }
    }

    /// In-plane constants under plane strain: κ = K + G/3, μ = G.
    pub fn plane_strain(&self) -> Plane {
        Plane {
            bulk: self.bulk + self.shear / 3.0,
            shear: self.shear,
        }
    }

    /// In-plane constants under plane stress: κ = E/(2(1 − ν)) = 9KG/(2(3K + 4G))·… , μ = G.
    pub fn plane_stress(&self) -> Plane {
        let d = 3.0 * self.bulk + 4.0 * self.shear;
        let kappa = if d > 0.0 {
            9.0 * self.bulk * self.shear / d
        } else {
            0.0
        };
        Plane {
            bulk: kappa,
            shear: self.shear,
        }
    }
}

/// Hill's constraint shear modulus ζ(K, G) = G(9K + 8G)/(6(K + 2G)) (Hill 1965).
pub fn zeta(k: f64, g: f64) -> f64 {
    let d = 6.0 * (k + 2.0 * g);
    if d > 0.0 {
        g * (9.0 * k + 8.0 * g) / d
    } else {
        0.0
    }
}

/// A 2-D isotropic material by in-plane bulk κ and shear μ (Pa).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Plane {
    /// In-plane bulk modulus κ (Pa).
    pub bulk: f64,
    /// In-plane shear modulus μ (Pa).
    pub shear: f64,
}

impl Plane {
    /// 2-D Young's modulus E_2D = 4κμ/(κ + μ) (plane strain: E/(1 − ν²)).
    pub fn young(&self) -> f64 {
        let d = self.bulk + self.shear;
        if d > 0.0 {
            4.0 * self.bulk * self.shear / d
        } else {
            0.0
        }
    }

    /// 2-D Poisson's ratio ν_2D = (κ − μ)/(κ + μ) (plane strain: ν/(1 − ν)).
    pub fn poisson(&self) -> f64 {
        (self.bulk - self.shear) / (self.bulk + self.shear)
    }

    /// Back to 3-D E and ν assuming these are plane-strain constants:
    /// ν = ν_2D/(1 + ν_2D), E = E_2D (1 − ν²).
    pub fn plane_strain_young_poisson(&self) -> (f64, f64) {
        let nu2 = self.poisson();
        let nu = nu2 / (1.0 + nu2);
        (self.young() * (1.0 - nu * nu), nu)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conversions_round_trip() {
        let m = Isotropic::from_young_poisson(32e9, 0.2).unwrap();
        assert!((m.young() / 32e9 - 1.0).abs() < 1e-14);
        assert!((m.poisson() - 0.2).abs() < 1e-14);
        assert!((m.indentation_modulus() / (32e9 / 0.96) - 1.0).abs() < 1e-14);
        let p = m.plane_strain();
        assert!((p.young() / (32e9 / 0.96) - 1.0).abs() < 1e-14);
        assert!((p.poisson() - 0.25).abs() < 1e-14);
        let (e, nu) = p.plane_strain_young_poisson();
        assert!((e / 32e9 - 1.0).abs() < 1e-14 && (nu - 0.2).abs() < 1e-14);
        let s = m.plane_stress();
        assert!((s.young() / 32e9 - 1.0).abs() < 1e-14 && (s.poisson() - 0.2).abs() < 1e-14);
    }
}
