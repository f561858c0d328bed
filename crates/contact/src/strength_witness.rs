//! The strength-dependent decisions of a run, summarised so that another set of strengths can
//! be checked against them ([`StrengthWitness`]).
//!
//! A flat joint's strengths (σ_t, c, tan φ) enter its update only through comparisons: the
//! intact-joint screen (held: closed form; failed: element loop) and each bonded element's
//! break test (none, tension, shear). Everything else is a function of the state. So two runs
//! from the same state under strengths A and B stay bitwise equal for as long as every one of
//! these comparisons comes out the same under B as it did under A.
//!
//! The witness keeps, for each kind of decision, the range of the compared quantities: x, the
//! normal argument (the screen's σ_end + margin, an element's σ), and y, the shear argument
//! at A's own strengths (the screen's left side, an element's τ + σ tan φ_A). Maxima and minima
//! are exact and do not depend on the order in which they are taken, so a witness is the same
//! for any thread count. Under B:
//!
//! - the tension comparisons (x against σ_t) are re-made on the very values A compared, so
//!   their check is exact;
//! - the shear comparisons are linear in tan φ and c: y_B = y_A + (tan φ_B − tan φ_A)·x (+ the
//!   screen's margin term in c), bounded over the recorded x range and required to clear
//!   c_B by [`WITNESS_MARGIN`] of the stress scale, a million times the round-off of either
//!   evaluation. When c and tan φ are the same bits as A's, the comparisons are A's own and
//!   always agree.
//!
//! The check is sound, never the reverse: it may refuse a B that would in fact agree (then a
//! run recomputes steps it could have reused), but it never admits one that would not.
//!
//! With an interface strength factor β ≠ 1 the joints between particles of different phases
//! compare with β·σ_t and β·c (`FlatJointParams::interface_strength_factor`): their decisions
//! are kept apart ([`StrengthWitness::interface`]) and checked against B's β·σ_t, β·c, the
//! same products the law compares with. With β = 1 every decision is the bulk's, as before.
//! Two laws of different β are never compared decision by decision: the check admits only a
//! witness without decisions.

use mesodem_core::Real;
use serde::{Deserialize, Serialize};

/// Relative margin by which a shear comparison under other strengths must clear the envelope
/// before the witness admits it (far above the few ulps by which two evaluations of the same
/// comparison can differ).
pub const WITNESS_MARGIN: Real = 1e-9;

/// The strengths of a flat joint as its update compares them: σ_t and c (Pa) and tan φ, the
/// friction tangent the law stores (bit for bit what the comparisons use).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct JointStrengths {
    /// Tensile strength σ_t (Pa).
    pub tensile: Real,
    /// Cohesion c (Pa).
    pub cohesion: Real,
    /// Friction tangent tan φ (-).
    pub tan_friction: Real,
    /// Interface strength factor β (-) of the joints between particles of different phases.
    pub interface_factor: Real,
}

impl JointStrengths {
    /// The strengths the joints between particles of different phases compare with: β·σ_t,
    /// β·c (the law's own products, bit for bit) and tan φ.
    #[must_use]
    pub fn at_interface(&self) -> Self {
        Self {
            tensile: self.tensile * self.interface_factor,
            cohesion: self.cohesion * self.interface_factor,
            ..*self
        }
    }

    /// Whether both shear strengths (c, tan φ) are the same bits as `o`'s.
    fn same_shear(&self, o: &Self) -> bool {
        self.cohesion.to_bits() == o.cohesion.to_bits()
            && self.tan_friction.to_bits() == o.tan_friction.to_bits()
    }
}

/// The range of the compared quantities (x, y) over one kind of decision; empty when its
/// minima are above its maxima (no such decision, or only NaN ones, which compare false under
/// any strengths).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DecisionRange {
    /// Least normal argument.
    pub x_min: Real,
    /// Greatest normal argument.
    pub x_max: Real,
    /// Least shear argument.
    pub y_min: Real,
    /// Greatest shear argument.
    pub y_max: Real,
}

impl Default for DecisionRange {
    fn default() -> Self {
        Self::EMPTY
    }
}

impl DecisionRange {
    /// No decision.
    pub const EMPTY: Self = Self {
        x_min: Real::INFINITY,
        x_max: Real::NEG_INFINITY,
        y_min: Real::INFINITY,
        y_max: Real::NEG_INFINITY,
    };

    /// Whether no decision was recorded.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        // min and max skip NaN, so the extremes are never NaN
        self.x_min > self.x_max
    }

    #[inline(always)]
    fn add(&mut self, x: Real, y: Real) {
        self.x_min = self.x_min.min(x);
        self.x_max = self.x_max.max(x);
        self.y_min = self.y_min.min(y);
        self.y_max = self.y_max.max(y);
    }

    fn merge(&mut self, o: &Self) {
        self.x_min = self.x_min.min(o.x_min);
        self.x_max = self.x_max.max(o.x_max);
        self.y_min = self.y_min.min(o.y_min);
        self.y_max = self.y_max.max(o.y_max);
    }

    /// Bounds of y_A + d·x over the range: (least, greatest).
    fn shifted(&self, d: Real) -> (Real, Real) {
        let (a, b) = (d * self.x_min, d * self.x_max);
        (self.y_min + a.min(b), self.y_max + a.max(b))
    }

    /// [`WITNESS_MARGIN`] of the stress scale of the range under A and B.
    fn margin(&self, a: &JointStrengths, b: &JointStrengths) -> Real {
        let x = self.x_min.abs().max(self.x_max.abs());
        let y = self.y_min.abs().max(self.y_max.abs());
        WITNESS_MARGIN
            * (y + (a.tan_friction + b.tan_friction) * x + a.cohesion.abs() + b.cohesion.abs())
    }
}

/// The strength-dependent decisions of the joint updates of an interval of a run: those
/// compared with the bulk strengths σ_t, c and, kept apart, those of joints between different
/// phases compared with β·σ_t, β·c when β ≠ 1 (the module docs give the check).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct StrengthWitness {
    /// Decisions against σ_t and c (every decision when β = 1).
    pub bulk: Decisions,
    /// Decisions of joints between particles of different phases against β·σ_t and β·c
    /// (β ≠ 1 only; empty otherwise).
    pub interface: Decisions,
}

impl StrengthWitness {
    /// Adds the decisions of `o` (exact and order-independent).
    pub fn merge(&mut self, o: &Self) {
        self.bulk.merge(&o.bulk);
        self.interface.merge(&o.interface);
    }

    /// Whether no decision was recorded.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        *self == Self::default()
    }

    /// One screen evaluation (of an interface joint's when `interface`): `x` its tension
    /// argument, `y` its shear side, and whether each side held.
    #[inline(always)]
    pub(crate) fn screen(&mut self, interface: bool, x: Real, y: Real, tension: bool, held: bool) {
        self.part(interface).screen(x, y, tension, held);
    }

    /// One break test of a bonded element (of an interface joint's when `interface`): σ,
    /// τ + σ tan φ_A, and its outcome.
    #[inline(always)]
    pub(crate) fn element(&mut self, interface: bool, sigma: Real, y: Real, broke: bool, t: bool) {
        self.part(interface).element(sigma, y, broke, t);
    }

    #[inline(always)]
    fn part(&mut self, interface: bool) -> &mut Decisions {
        if interface {
            &mut self.interface
        } else {
            &mut self.bulk
        }
    }

    /// Whether every decision recorded under strengths `a` comes out the same under `b`.
    /// Sound: `true` only when each comparison provably agrees. Under different interface
    /// factors only a witness without decisions is admitted.
    #[must_use]
    pub fn admits(&self, a: &JointStrengths, b: &JointStrengths) -> bool {
        if a.interface_factor.to_bits() != b.interface_factor.to_bits() {
            return self.is_empty();
        }
        self.bulk.admits(a, b)
            && (self.interface.is_empty()
                || self.interface.admits(&a.at_interface(), &b.at_interface()))
    }
}

/// One set of strength-dependent decisions, each kind with the range of what it compared
/// ([`DecisionRange`]).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Decisions {
    /// Screens that held (closed form): x = σ_end + margin, y = the screen's shear side.
    pub screen_held: DecisionRange,
    /// Screens whose tension side failed (x ≥ σ_t).
    pub screen_failed_tension: DecisionRange,
    /// Screens whose tension side held and shear side failed.
    pub screen_failed_shear: DecisionRange,
    /// Bonded elements of the element loop that stayed bonded: x = σ, y = τ + σ tan φ_A.
    pub element_held: DecisionRange,
    /// Bonded elements that broke in tension (x = σ > σ_t).
    pub element_broke_tension: DecisionRange,
    /// Bonded elements that broke in shear (x = σ ≤ σ_t, y = τ + σ tan φ_A > c).
    pub element_broke_shear: DecisionRange,
}

impl Decisions {
    /// Adds the decisions of `o` (exact and order-independent).
    pub fn merge(&mut self, o: &Self) {
        self.screen_held.merge(&o.screen_held);
        self.screen_failed_tension.merge(&o.screen_failed_tension);
        self.screen_failed_shear.merge(&o.screen_failed_shear);
        self.element_held.merge(&o.element_held);
        self.element_broke_tension.merge(&o.element_broke_tension);
        self.element_broke_shear.merge(&o.element_broke_shear);
    }

    /// Whether no decision was recorded.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        *self == Self::default()
    }

    /// One screen evaluation: `x` its tension argument, `y` its shear side, and whether each
    /// side held.
    #[inline(always)]
    pub(crate) fn screen(&mut self, x: Real, y: Real, tension_held: bool, held: bool) {
        if held {
            self.screen_held.add(x, y);
        } else if !tension_held {
            self.screen_failed_tension.add(x, y);
        } else {
            self.screen_failed_shear.add(x, y);
        }
    }

    /// One break test of a bonded element: σ, τ + σ tan φ_A, and its outcome.
    #[inline(always)]
    pub(crate) fn element(&mut self, sigma: Real, y: Real, broke: bool, tension: bool) {
        match (broke, tension) {
            (false, _) => self.element_held.add(sigma, y),
            (true, true) => self.element_broke_tension.add(sigma, y),
            (true, false) => self.element_broke_shear.add(sigma, y),
        }
    }

    /// Whether every decision recorded under strengths `a` comes out the same under `b`
    /// (σ_t, c and tan φ as compared; the interface factor is not read here).
    /// Sound: `true` only when each comparison provably agrees.
    #[must_use]
    pub fn admits(&self, a: &JointStrengths, b: &JointStrengths) -> bool {
        self.tension_agrees(b) && (a.same_shear(b) || self.shear_agrees(a, b))
    }

    /// The tension comparisons under `b`, re-made exactly on the recorded extremes.
    fn tension_agrees(&self, b: &JointStrengths) -> bool {
        let t = b.tensile;
        let below = |r: &DecisionRange, strict: bool| {
            r.is_empty() || if strict { r.x_max < t } else { r.x_max <= t }
        };
        below(&self.screen_held, true)
            && (self.screen_failed_tension.is_empty() || self.screen_failed_tension.x_min >= t)
            && below(&self.element_held, false)
            && (self.element_broke_tension.is_empty() || self.element_broke_tension.x_min > t)
            && below(&self.element_broke_shear, false)
    }

    /// The shear comparisons under `b`, bounded over the recorded ranges with the margin.
    fn shear_agrees(&self, a: &JointStrengths, b: &JointStrengths) -> bool {
        let d = b.tan_friction - a.tan_friction;
        let c = b.cohesion;
        // the screen's side carries SCREEN_MARGIN·c: its change with c
        let screen_shift = SCREEN_MARGIN * (b.cohesion - a.cohesion);
        let screen_held = {
            let r = &self.screen_held;
            r.is_empty() || r.shifted(d).1 + screen_shift < c - r.margin(a, b)
        };
        let screen_failed = {
            let r = &self.screen_failed_shear;
            r.is_empty()
                || r.x_min >= b.tensile
                || r.shifted(d).0 + screen_shift >= c + r.margin(a, b)
        };
        let held = {
            let r = &self.element_held;
            r.is_empty() || r.shifted(d).1 <= c - r.margin(a, b)
        };
        let broke = {
            let r = &self.element_broke_shear;
            r.is_empty() || r.shifted(d).0 >= c + r.margin(a, b)
        };
        screen_held && screen_failed && held && broke
    }
}

/// The relative margin of the flat joint's intact screen (`flat_joint::SCREEN_MARGIN`).
const SCREEN_MARGIN: Real = crate::flat_joint::params::SCREEN_MARGIN;

/// What a law's update notes of its strength-dependent decisions: nothing (`()`, every run
/// that does not record) or a [`StrengthWitness`]; `interface` says which part.
pub(crate) trait Tally {
    /// Whether decisions are noted (a constant: the `()` path compiles to the plain update).
    const ON: bool;
    /// See [`StrengthWitness::screen`].
    fn screen(&mut self, interface: bool, x: Real, y: Real, tension_held: bool, held: bool);
    /// See [`StrengthWitness::element`].
    fn element(&mut self, interface: bool, sigma: Real, y: Real, broke: bool, tension: bool);
}

impl Tally for () {
    const ON: bool = false;
    #[inline(always)]
    fn screen(&mut self, _: bool, _: Real, _: Real, _: bool, _: bool) {}
    #[inline(always)]
    fn element(&mut self, _: bool, _: Real, _: Real, _: bool, _: bool) {}
}

impl Tally for StrengthWitness {
    const ON: bool = true;
    #[inline(always)]
    fn screen(&mut self, interface: bool, x: Real, y: Real, tension_held: bool, held: bool) {
        StrengthWitness::screen(self, interface, x, y, tension_held, held);
    }
    #[inline(always)]
    fn element(&mut self, interface: bool, sigma: Real, y: Real, broke: bool, tension: bool) {
        StrengthWitness::element(self, interface, sigma, y, broke, tension);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const A: JointStrengths = JointStrengths {
        tensile: 10e6,
        cohesion: 20e6,
        tan_friction: 0.5,
        interface_factor: 1.0,
    };

    /// The tension checks are exact: a held element at σ admits σ_t ≥ σ and nothing below.
    #[test]
    fn tension_checks_are_exact() {
        let mut w = StrengthWitness::default();
        w.element(false, 9e6, 1e6 + 9e6 * 0.5, false, false);
        let at = |t| JointStrengths { tensile: t, ..A };
        assert!(w.admits(&A, &at(9e6)));
        assert!(!w.admits(&A, &at(9e6 - 1e-9)));
        w.element(false, 11e6, 0.0, true, true);
        assert!(w.admits(&A, &at(10.5e6)));
        assert!(!w.admits(&A, &at(11e6)));
    }

    /// The shear checks need the margin: an element that held just inside A's envelope is
    /// refused by a B a hair weaker, admitted by one clearly stronger, and by c, φ the same.
    #[test]
    fn shear_checks_keep_the_margin() {
        let mut w = StrengthWitness::default();
        let (sigma, tau) = (-1e6, A.cohesion + 1e6 * A.tan_friction);
        w.element(false, sigma, tau + sigma * A.tan_friction, false, false);
        assert!(w.admits(&A, &A));
        let weaker = JointStrengths {
            cohesion: A.cohesion * (1.0 - 1e-12),
            ..A
        };
        assert!(!w.admits(&A, &weaker));
        let stronger = JointStrengths {
            cohesion: A.cohesion * 1.01,
            tan_friction: 0.49,
            ..A
        };
        assert!(w.admits(&A, &stronger));
        assert!(StrengthWitness::default().admits(&A, &weaker));
    }
}
