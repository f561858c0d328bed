//! Stable time step from the particles' contact stiffness sums (Itasca PFC "Timestep
//! Determination"; `docs/theory.md §"Stable time step"`).

use mesodem_core::checks::in_closed;
use mesodem_core::{Particles, Real};
use serde::{Deserialize, Serialize};

use crate::IntegratorError;

/// Stiffness a particle feels from all its contacts.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct DofStiffness {
    /// Translational stiffness k (N/m); a scene sums max(K_n, K_s) over contacts, an upper bound
    /// of the largest eigenvalue of the particle's 2×2 translational stiffness.
    pub translational: Real,
    /// Rotational stiffness k_rot (N·m/rad); a scene sums K_rot + K_s·|branch|² over contacts.
    pub rotational: Real,
}

/// Parameters of the stiffness time-step rule.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TimeStepParams {
    /// Safety factor s ∈ (0, 1] (default 0.8, as recalled of older PFC versions, UNCONFIRMED).
    pub safety: Real,
}

impl Default for TimeStepParams {
    fn default() -> Self {
        Self { safety: 0.8 }
    }
}

impl TimeStepParams {
    /// Validated parameters.
    pub fn new(safety: Real) -> Result<Self, IntegratorError> {
        Ok(Self {
            safety: in_closed("time-step safety factor", safety, Real::MIN_POSITIVE, 1.0)?,
        })
    }
}

/// Δt = s · min_b min(√(m_b/k_b), √(I_b/k_rot,b)) over particles with a non-zero stiffness
/// (Itasca PFC "Timestep Determination", the stiffness constraint, UNCONFIRMED exact form;
/// `docs/theory.md §"Stable time step"`). For one spring k between two bodies of mass m the
/// exact central-difference limit is 2√(m_eff/k) = √2·√(m/k), so s = 1 keeps a margin of √2.
///
/// O(N). Errors: [`IntegratorError::LengthMismatch`], [`IntegratorError::NoStiffness`].
pub fn stable_time_step(
    p: &Particles,
    stiffness: &[DofStiffness],
    params: &TimeStepParams,
) -> Result<Real, IntegratorError> {
    if stiffness.len() != p.len() {
        return Err(IntegratorError::LengthMismatch {
            name: "stiffness",
            len: stiffness.len(),
            expected: p.len(),
        });
    }
    let mut best = Real::INFINITY;
    for (i, k) in stiffness.iter().enumerate() {
        if k.translational > 0.0 {
            best = best.min((p.mass[i] / k.translational).sqrt());
        }
        if k.rotational > 0.0 {
            best = best.min((p.inertia[i] / k.rotational).sqrt());
        }
    }
    if best.is_finite() {
        Ok(params.safety * best)
    } else {
        Err(IntegratorError::NoStiffness)
    }
}
