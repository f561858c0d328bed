//! Cundall local (non-viscous) damping (Cundall 1987; `docs/theory.md §"Local damping"`).

use mesodem_core::checks::in_range;
use mesodem_core::{Real, Vec2};
use serde::{Deserialize, Serialize};

use crate::IntegratorError;

/// Local damping coefficient α ∈ [0, 1): per degree of freedom i,
/// `F_i ← F_i − α·|F_i|·sign(v_i)` (Cundall 1987; PFC ball `damp`; YADE `cundallDamp2nd`).
///
/// The velocity in the sign is the estimate of the on-step velocity
/// `v(t) ≈ v(t−½Δt) + ½Δt·F(t)/m` (YADE's second-order variant `cundallDamp2nd`), so a body at rest
/// under a constant force is not damped on its first step and the sign is centred in time.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct LocalDamping {
    alpha: Real,
}

impl LocalDamping {
    /// No damping.
    pub const NONE: Self = Self { alpha: 0.0 };

    /// Damping with coefficient `alpha` ∈ [0, 1) (0.1 in Yang et al. 2026, 0.7 in fistPkg).
    pub fn new(alpha: Real) -> Result<Self, IntegratorError> {
        let alpha = in_range("local damping alpha", alpha, 0.0, 1.0)?;
        Ok(Self { alpha })
    }

    /// The coefficient α.
    #[must_use]
    pub fn alpha(&self) -> Real {
        self.alpha
    }

    /// `true` when α > 0.
    #[must_use]
    pub fn is_active(&self) -> bool {
        self.alpha > 0.0
    }
}

/// Damped value of one force component: `f − α·|f|·sign(v)`, with sign(0) = 0 (Cundall 1987).
#[inline]
#[must_use]
pub fn damp_component(f: Real, v: Real, alpha: Real) -> Real {
    let s = if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    };
    f - alpha * f.abs() * s
}

/// Damped in-plane force, each component separately (the scheme is not objective, as in PFC
/// and LAMMPS `fix damping/cundall`).
#[inline]
#[must_use]
pub fn damp_vector(f: Vec2, v: Vec2, alpha: Real) -> Vec2 {
    Vec2::new(
        damp_component(f.x, v.x, alpha),
        damp_component(f.y, v.y, alpha),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn damping_opposes_velocity_and_scales_with_force() {
        assert!((damp_component(10.0, 1.0, 0.1) - 9.0).abs() < 1e-15);
        assert!((damp_component(10.0, -1.0, 0.1) - 11.0).abs() < 1e-15);
        assert!((damp_component(-10.0, 1.0, 0.1) + 11.0).abs() < 1e-15);
        assert_eq!(damp_component(10.0, 0.0, 0.7).to_bits(), 10.0f64.to_bits());
        assert!(LocalDamping::new(1.0).is_err());
        assert!(LocalDamping::new(-0.1).is_err());
        assert!(LocalDamping::new(f64::NAN).is_err());
        assert!(LocalDamping::new(0.7).is_ok());
    }
}
