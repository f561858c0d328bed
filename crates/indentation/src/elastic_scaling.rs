//! Elastic scaling Π_M(ν_s, η) = M/m_s of a porous solid with packing density η
//! (Cariou, Ulm & Dormieux 2008; DERIVED, `docs/indentation.md §"Elastic scaling Π_M"`; paper
//! Eqs. 10 and 16).
//!
//! Self-consistent (granular, percolation threshold η_0 = 1/2), with r = K_s/G_s =
//! 2(1 + ν_s)/(3(1 − 2ν_s)) and g = G/G_s:
//!   8g² + [6r + 12 + (3r − 20)η] g − 9r(2η − 1) = 0, g = (−b + √(b² + 288 r (2η − 1)))/16,
//!   K/K_s = 4ηg/(3(1 − η)r + 4g); Π_M = M/m_s with M = 4G(3K + G)/(3K + 4G).
//! At ν_s = 0.2 this is exactly Π_M = 2η − 1 (the paper's form).
//! Mori–Tanaka (matrix–pore, η_0 = 0): K = 4ηG_sK_s/(3(1 − η)K_s + 4G_s),
//! G = ηG_sζ_s/(ζ_s + (1 − η)G_s); at ν_s = 0.2, Π_M = η/(2 − η).

use crate::elastic::zeta;
use serde::{Deserialize, Serialize};

/// Porous micromechanics scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum PorousScheme {
    /// Self-consistent (granular morphology; Hill 1965), η_0 = 1/2.
    SelfConsistent,
    /// Mori–Tanaka (solid matrix with pores; Mori & Tanaka 1973; Benveniste 1987), η_0 = 0.
    MoriTanaka,
}

impl PorousScheme {
    /// Solid percolation threshold η_0.
    pub fn percolation_threshold(self) -> f64 {
        match self {
            PorousScheme::SelfConsistent => 0.5,
            PorousScheme::MoriTanaka => 0.0,
        }
    }
}

fn m_of(k: f64, g: f64) -> f64 {
    let d = 3.0 * k + 4.0 * g;
    if d > 0.0 {
        4.0 * g * (3.0 * k + g) / d
    } else {
        0.0
    }
}

/// (K/G_s, G/G_s) of the porous solid, for solid ν_s in (−1, 1/2) and η in [0, 1].
pub fn porous_moduli(scheme: PorousScheme, nu_s: f64, eta: f64) -> (f64, f64) {
    let r = 2.0 * (1.0 + nu_s) / (3.0 * (1.0 - 2.0 * nu_s));
    let eta = eta.clamp(0.0, 1.0);
    match scheme {
        PorousScheme::SelfConsistent => {
            if eta <= 0.5 {
                return (0.0, 0.0);
            }
            let b = 6.0 * r + 12.0 + (3.0 * r - 20.0) * eta;
            let g = (-b + (b * b + 288.0 * r * (2.0 * eta - 1.0)).sqrt()) / 16.0;
            let k_over_ks = 4.0 * eta * g / (3.0 * (1.0 - eta) * r + 4.0 * g);
            (k_over_ks * r, g)
        }
        PorousScheme::MoriTanaka => {
            let (ks, gs) = (r, 1.0);
            let z = zeta(ks, gs);
            let k = 4.0 * eta * gs * ks / (3.0 * (1.0 - eta) * ks + 4.0 * gs);
            let g = eta * gs * z / (z + (1.0 - eta) * gs);
            (k, g)
        }
    }
}

/// Π_M(ν_s, η) = M/m_s.
pub fn pi_m(scheme: PorousScheme, nu_s: f64, eta: f64) -> f64 {
    let r = 2.0 * (1.0 + nu_s) / (3.0 * (1.0 - 2.0 * nu_s));
    let (k, g) = porous_moduli(scheme, nu_s, eta);
    m_of(k, g) / m_of(r, 1.0)
}
