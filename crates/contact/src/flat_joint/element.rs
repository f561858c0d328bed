//! Exact integration of the normal stress over one interface element of the flat joint
//! (Potyondy 2012; closed forms DERIVED in `docs/theory.md §"Flat joint: element normal force"`).
//!
//! Along the element, in the local coordinate s ∈ [−h/2, h/2] about its centroid ξ_e, the gap is
//! linear, g(s) = g_e − θ_b·s, and the stress is σ = k_n·g (bonded) or k_n·min(g, 0) (unbonded,
//! compression only). Both are integrated in closed form, so the resultants are exact for any
//! number of elements.

use mesodem_core::Real;
use serde::{Deserialize, Serialize};

/// Resultants of one interface element (tension positive).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ElementForce {
    /// Centroid coordinate ξ_e along t̂ from the interface centre (m).
    pub centroid: Real,
    /// Gap at the centroid g_e (m).
    pub gap: Real,
    /// Normal force, tension positive (N).
    pub normal_force: Real,
    /// First moment of the normal stress about the interface centre (N·m).
    pub first_moment: Real,
    /// Shear force on body 2 along t̂ (N).
    pub shear_force: Real,
    /// Element area A_e = 2Rt/N_r (m²).
    pub area: Real,
    /// Whether the element is bonded.
    pub bonded: bool,
}

impl ElementForce {
    /// Centroid normal stress σ = F_n/A_e (Pa, tension positive).
    #[must_use]
    pub fn normal_stress(&self) -> Real {
        self.normal_force / self.area
    }

    /// Centroid shear stress τ = |F_s|/A_e (Pa).
    #[must_use]
    pub fn shear_stress(&self) -> Real {
        self.shear_force.abs() / self.area
    }
}

/// Normal resultants of one element per unit stiffness: `force = t∫g ds`, `first_moment =
/// t∫g·(ξ_e + s) ds` (about the interface centre) and `energy = ½t∫g² ds`, over the part of the
/// element that carries stress. Multiply by k_n for N, N·m and J.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ElementIntegrals {
    /// t∫g ds (m³ per (Pa/m)).
    pub force: Real,
    /// t∫g·ξ ds about the interface centre.
    pub first_moment: Real,
    /// ½t∫g² ds.
    pub energy: Real,
}

/// ∫g, ∫g·s and ∫g² of g(s) = g_e − θs over [s₁, s₂].
#[inline]
fn moments(ge: Real, theta: Real, s1: Real, s2: Real) -> (Real, Real, Real) {
    let d1 = s2 - s1;
    let d2 = (s2 * s2 - s1 * s1) * 0.5;
    let d3 = (s2 * s2 * s2 - s1 * s1 * s1) / 3.0;
    (
        ge * d1 - theta * d2,
        ge * d2 - theta * d3,
        ge * ge * d1 - 2.0 * ge * theta * d2 + theta * theta * d3,
    )
}

/// Bonded element: the whole element carries σ = k_n g (tension and compression).
///
/// Closed form: t∫g = A_e g_e, t∫g ξ = ξ_e A_e g_e − I_e θ_b with I_e = t h³/12, and
/// ½t∫g² = ½A_e g_e² + ½I_e θ_b².
#[inline]
#[must_use]
pub fn bonded(ge: Real, theta: Real, xi: Real, h: Real, t: Real) -> ElementIntegrals {
    let area = h * t;
    let inertia = t * h * h * h / 12.0;
    let force = area * ge;
    ElementIntegrals {
        force,
        first_moment: xi * force - inertia * theta,
        energy: 0.5 * (area * ge * ge + inertia * theta * theta),
    }
}

/// The closed part [s₁, s₂] of the element (where g ≤ 0), or `None` if it is fully open.
///
/// θ = 0: closed everywhere if g_e ≤ 0. θ > 0: closed for s ≥ s₀ = g_e/θ; θ < 0: closed for
/// s ≤ s₀; then clipped to [−h/2, h/2].
#[inline]
#[must_use]
pub fn closed_part(ge: Real, theta: Real, h: Real) -> Option<(Real, Real)> {
    let a = 0.5 * h;
    // g at the two ends; the element is fully closed or fully open when both agree.
    let g_lo = ge + theta * a;
    let g_hi = ge - theta * a;
    if g_lo <= 0.0 && g_hi <= 0.0 {
        return Some((-a, a));
    }
    if g_lo > 0.0 && g_hi > 0.0 {
        return None;
    }
    // exactly one end is closed, so θ ≠ 0 and the crossing s₀ lies inside the element
    let s0 = (ge / theta).clamp(-a, a);
    if theta > 0.0 {
        Some((s0, a))
    } else {
        Some((-a, s0))
    }
}

/// Unbonded element: compression only, σ = k_n·min(g, 0), integrated over the closed part.
#[inline]
#[must_use]
pub fn unbonded(ge: Real, theta: Real, xi: Real, h: Real, t: Real) -> ElementIntegrals {
    match closed_part(ge, theta, h) {
        None => ElementIntegrals::default(),
        Some((s1, s2)) => {
            let (i0, i1, i2) = moments(ge, theta, s1, s2);
            ElementIntegrals {
                force: t * i0,
                first_moment: t * (xi * i0 + i1),
                energy: 0.5 * t * i2,
            }
        }
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact arithmetic is asserted on purpose
mod tests {
    use super::*;

    const H: f64 = 2e-3;
    const T: f64 = 0.5;
    const XI: f64 = 3e-3;

    /// Midpoint-rule quadrature with many points, for comparison.
    fn quadrature(ge: f64, theta: f64, compression_only: bool) -> ElementIntegrals {
        let n = 200_000;
        let ds = H / n as f64;
        let mut out = ElementIntegrals::default();
        for i in 0..n {
            let s = -0.5 * H + (i as f64 + 0.5) * ds;
            let mut g = ge - theta * s;
            if compression_only {
                g = g.min(0.0);
            }
            out.force += T * g * ds;
            out.first_moment += T * g * (XI + s) * ds;
            out.energy += 0.5 * T * g * g * ds;
        }
        out
    }

    /// Compares with quadrature; scales are the largest |g| on the element times its size, so
    /// the tolerance is relative to the magnitude of each integral (midpoint rule: O(ds²)).
    fn close(a: ElementIntegrals, b: ElementIntegrals, ge: f64, theta: f64) {
        let g = ge.abs() + theta.abs() * 0.5 * H;
        let tol = 1e-9;
        assert!(
            (a.force - b.force).abs() < tol * g * H * T,
            "force {} vs {}",
            a.force,
            b.force
        );
        let m = (a.first_moment - b.first_moment).abs();
        assert!(
            m < tol * g * H * T * (XI + H),
            "moment {} vs {}",
            a.first_moment,
            b.first_moment
        );
        assert!(
            (a.energy - b.energy).abs() < tol * g * g * H * T,
            "energy {} vs {}",
            a.energy,
            b.energy
        );
    }

    #[test]
    fn bonded_matches_quadrature() {
        for &(ge, th) in &[(1e-4, 0.0), (-2e-4, 0.05), (3e-5, -0.1), (0.0, 0.2)] {
            close(bonded(ge, th, XI, H, T), quadrature(ge, th, false), ge, th);
        }
    }

    #[test]
    fn fully_closed_and_fully_open() {
        // fully closed: equals the bonded integrals
        let (ge, th) = (-1e-4, 0.02); // ends: −1e-4 ± 2e-5 < 0
        assert_eq!(closed_part(ge, th, H), Some((-1e-3, 1e-3)));
        let u = unbonded(ge, th, XI, H, T);
        let b = bonded(ge, th, XI, H, T);
        approx::assert_relative_eq!(u.force, b.force, max_relative = 1e-12);
        approx::assert_relative_eq!(u.first_moment, b.first_moment, max_relative = 1e-12);
        approx::assert_relative_eq!(u.energy, b.energy, max_relative = 1e-12);
        // fully open: nothing
        assert_eq!(closed_part(1e-4, 0.02, H), None);
        assert_eq!(unbonded(1e-4, 0.02, XI, H, T), ElementIntegrals::default());
        assert_eq!(unbonded(1e-4, 0.0, XI, H, T), ElementIntegrals::default());
    }

    #[test]
    fn crossings_on_each_side_for_both_rotation_signs() {
        // s0 = ge/θ: positive θ closes s ≥ s0, negative θ closes s ≤ s0
        for &(ge, th) in &[
            (2e-5_f64, 0.05_f64),
            (-2e-5, 0.05),
            (2e-5, -0.05),
            (-2e-5, -0.05),
        ] {
            let s0 = ge / th;
            assert!(s0.abs() < 0.5 * H);
            let (s1, s2) = closed_part(ge, th, H).unwrap();
            if th > 0.0 {
                approx::assert_relative_eq!(s1, s0, max_relative = 1e-14);
                approx::assert_relative_eq!(s2, 0.5 * H);
            } else {
                approx::assert_relative_eq!(s1, -0.5 * H);
                approx::assert_relative_eq!(s2, s0, max_relative = 1e-14);
            }
            let u = unbonded(ge, th, XI, H, T);
            close(u, quadrature(ge, th, true), ge, th);
            // worked check of docs/theory.md: F = −t|θ|(a − |s0 on the closed side|)²/2 …
            let a = 0.5 * H;
            let len = if th > 0.0 { a - s0 } else { s0 + a };
            approx::assert_relative_eq!(
                u.force,
                -T * th.abs() * len * len / 2.0,
                max_relative = 1e-12
            );
            // … acting at the centroid of the stress triangle, one third from the closed end
            let lever = u.first_moment / u.force - XI;
            let expect = if th > 0.0 {
                a - len / 3.0
            } else {
                -a + len / 3.0
            };
            approx::assert_relative_eq!(lever, expect, max_relative = 1e-10);
        }
    }
}
