//! Energy ledger of an explicit run: kinetic and stored energy against boundary work, body-force
//! work and the dissipation by local damping, friction and breakage.
//!
//! ## The discrete balance it closes
//!
//! With leap-frog velocities v(t±½Δt) the exactly balanced kinetic energy is the *synchronous*
//! one, K(t) = ½m·v(t−½Δt)·v(t+½Δt) (+ ½I·ω(t−½Δt)ω(t+½Δt)): from m(v₊ − v₋) = Δt·F(t) follows
//! K(t) − K(t−Δt) = ½(F(t−Δt) + F(t))·(x(t) − x(t−Δt)), the trapezoidal work of every force
//! over the step. A linear spring's ½kδ² changes by exactly minus that work, so K + U is
//! conserved to round-off for linear contacts at any stable Δt. K differs from ½m|v|² by
//! O((ωΔt)²) and can be slightly negative at a turning point.
//!
//! Each force term F(t) contributes Q = ½Δt·F(t)·v₋ and P = ½Δt·F(t)·v₊ (a [`WorkSums`]). The
//! trapezoidal work from the reference step s₀ to step t telescopes to
//! `W = Σ_{s₀..t}(Q + P) − P(t) − Q(s₀)`, so the ledger needs no per-particle history.

use mesodem_core::Real;
use serde::{Deserialize, Serialize};

/// The two half-step power terms of one force over one step (J): Q = ½Δt·F(t)·v(t−½Δt) and
/// P = ½Δt·F(t)·v(t+½Δt).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct WorkSums {
    /// ½Δt·F(t)·v(t−½Δt), summed over bodies and DOFs (J).
    pub q: Real,
    /// ½Δt·F(t)·v(t+½Δt), summed over bodies and DOFs (J).
    pub p: Real,
}

impl WorkSums {
    /// No work.
    pub const ZERO: Self = Self { q: 0.0, p: 0.0 };

    /// Terms of a force `f` on a DOF moving at `v_before` then `v_after` over a step `dt`.
    #[inline]
    #[must_use]
    pub fn of(f: Real, v_before: Real, v_after: Real, dt: Real) -> Self {
        Self {
            q: 0.5 * dt * f * v_before,
            p: 0.5 * dt * f * v_after,
        }
    }
}

impl std::ops::AddAssign for WorkSums {
    #[inline]
    fn add_assign(&mut self, o: Self) {
        self.q += o.q;
        self.p += o.p;
    }
}

impl std::ops::Add for WorkSums {
    type Output = Self;
    #[inline]
    fn add(mut self, o: Self) -> Self {
        self += o;
        self
    }
}

/// Cumulative trapezoidal work of one force family since the reference step.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct WorkTerm {
    sum: Real,
    first_q: Real,
    last_p: Real,
}

impl WorkTerm {
    fn record(&mut self, w: WorkSums, first: bool) {
        if first {
            *self = Self::default();
            self.first_q = w.q;
        }
        self.sum += w.q + w.p;
        self.last_p = w.p;
    }

    /// Work done since the reference step (J).
    #[must_use]
    pub fn value(&self) -> Real {
        self.sum - self.last_p - self.first_q
    }
}

/// Everything the ledger needs from one step.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct StepEnergy {
    /// Synchronous kinetic energy K(t) (J).
    pub kinetic: Real,
    /// Elastic energy stored in all contacts at t (J).
    pub stored: Real,
    /// Work terms of boundary forces: constraint reactions, walls, applied loads.
    pub boundary: WorkSums,
    /// Work terms of body forces (gravity).
    pub body: WorkSums,
    /// Work terms of the local-damping forces (negative work).
    pub damping: WorkSums,
    /// Energy dissipated by contact friction and dashpots during the update to t (J).
    pub friction: Real,
    /// Energy released by breakage during the update to t (J).
    pub breakage: Real,
}

/// Running energy balance of a simulation (all in J).
///
/// `balance_error = (K + U) − (K + U)_ref − W_boundary − W_body + D_damping + D_friction +
/// D_breakage`, zero to round-off for an energy-consistent contact law.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct EnergyLedger {
    steps: u64,
    reference: Real,
    kinetic: Real,
    stored: Real,
    boundary: WorkTerm,
    body: WorkTerm,
    damping: WorkTerm,
    friction: Real,
    breakage: Real,
}

impl EnergyLedger {
    /// An empty ledger; the first recorded step becomes the reference.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Forgets the history; the next recorded step becomes the reference.
    pub fn reset(&mut self) {
        *self = Self::default();
    }

    /// Adds one step.
    pub fn record(&mut self, e: &StepEnergy) {
        let first = self.steps == 0;
        if first {
            self.reference = e.kinetic + e.stored;
            self.friction = 0.0;
            self.breakage = 0.0;
        } else {
            self.friction += e.friction;
            self.breakage += e.breakage;
        }
        self.kinetic = e.kinetic;
        self.stored = e.stored;
        self.boundary.record(e.boundary, first);
        self.body.record(e.body, first);
        self.damping.record(e.damping, first);
        self.steps += 1;
    }

    /// Steps recorded since the reference.
    #[must_use]
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Synchronous kinetic energy at the last step.
    #[must_use]
    pub fn kinetic(&self) -> Real {
        self.kinetic
    }

    /// Stored contact energy at the last step.
    #[must_use]
    pub fn stored(&self) -> Real {
        self.stored
    }

    /// K + U at the reference step.
    #[must_use]
    pub fn reference(&self) -> Real {
        self.reference
    }

    /// Work done on the particles by constraints, walls and applied loads.
    #[must_use]
    pub fn boundary_work(&self) -> Real {
        self.boundary.value()
    }

    /// Work done by body forces (gravity).
    #[must_use]
    pub fn body_work(&self) -> Real {
        self.body.value()
    }

    /// Energy removed by local damping (≥ 0 up to the O(Δt²) timing of the sign switch).
    #[must_use]
    pub fn damping_dissipation(&self) -> Real {
        -self.damping.value()
    }

    /// Energy dissipated by friction and dashpots in the contacts.
    #[must_use]
    pub fn friction_dissipation(&self) -> Real {
        self.friction
    }

    /// Energy released by bond breakage.
    #[must_use]
    pub fn breakage_dissipation(&self) -> Real {
        self.breakage
    }

    /// Balance error (J): what the ledger cannot account for.
    #[must_use]
    pub fn balance_error(&self) -> Real {
        (self.kinetic + self.stored - self.reference) - (self.boundary_work() + self.body_work())
            + self.damping_dissipation()
            + self.friction
            + self.breakage
    }

    /// Sum of the magnitudes of every term: the scale for a relative balance error.
    #[must_use]
    pub fn scale(&self) -> Real {
        self.reference.abs()
            + self.kinetic.abs()
            + self.stored.abs()
            + self.boundary_work().abs()
            + self.body_work().abs()
            + self.damping_dissipation().abs()
            + self.friction.abs()
            + self.breakage.abs()
    }

    /// |balance error| / scale (0 when every term is zero).
    #[must_use]
    pub fn relative_balance_error(&self) -> Real {
        let s = self.scale();
        if s > 0.0 {
            self.balance_error().abs() / s
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn work_term_telescopes_to_trapezoid() {
        // F(t) = t on a DOF moving at v(t+½) = 1: trapezoid over steps 1..3 = ½(0+1)+½(1+2)+½(2+3)
        let mut w = WorkTerm::default();
        for s in 0..4 {
            w.record(WorkSums::of(f64::from(s), 1.0, 1.0, 1.0), s == 0);
        }
        assert!((w.value() - 4.5).abs() < 1e-15);
    }
}
