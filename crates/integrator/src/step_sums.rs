//! What one integrator step sums over the particles: the kinetic energies, the work of the
//! damping, reaction and body forces, and the unbalanced force (`docs/theory.md §"Central
//! difference"`, the energy ledger of [`crate::energy_ledger`]).

use mesodem_core::Real;
use serde::{Deserialize, Serialize};

use crate::{StepEnergy, WorkSums};

/// Sums over one step, for the energy ledger, the balanced ratio and the divergence guard.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct StepSums {
    /// Synchronous kinetic energy ½Σ(m v₋·v₊ + I ω₋ω₊) (J), see [`crate::energy_ledger`].
    pub kinetic_sync: Real,
    /// Half-step kinetic energy ½Σ(m|v₊|² + Iω₊²) (J), always ≥ 0.
    pub kinetic_half: Real,
    /// Work terms of the local-damping forces.
    pub damping: WorkSums,
    /// Work terms of the constraint reactions.
    pub reaction: WorkSums,
    /// Work terms of the body force.
    pub body: WorkSums,
    /// Σ|F_unbalanced| over particles without constrained DOFs (N), F including m·g.
    pub unbalanced: Real,
    /// Number of particles without constrained DOFs.
    pub free: usize,
}

impl StepSums {
    /// The ledger entry of this step, given the contact terms and extra boundary work (walls,
    /// applied loads) computed by the caller.
    #[must_use]
    pub fn energy(
        &self,
        stored: Real,
        friction: Real,
        breakage: Real,
        boundary: WorkSums,
    ) -> StepEnergy {
        StepEnergy {
            kinetic: self.kinetic_sync,
            stored,
            boundary: self.reaction + boundary,
            body: self.body,
            damping: self.damping,
            friction,
            breakage,
        }
    }

    /// Mean unbalanced-force magnitude over free particles (N), 0 when none is free.
    #[must_use]
    pub fn mean_unbalanced(&self) -> Real {
        if self.free > 0 {
            self.unbalanced / self.free as Real
        } else {
            0.0
        }
    }
}
