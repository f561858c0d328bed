//! How the two faces of a joint move against each other: whether they still touch and engage,
//! and their shear displacement since installation.

use mesodem_core::{Real, cross};

use super::FlatJointState;
use crate::{ContactKinematics, SecondBody};

/// `true` while the two faces of a joint touch somewhere and have slid less than the joint
/// length 2R past each other.
///
/// The surface gap along the interface is g(ξ) = g_s − θ_b ξ for ξ ∈ [−R, R]
/// (`docs/theory.md §"Flat joint: element normal force"`), so the faces touch iff its least
/// value g_s − |θ_b|R ≤ 0; they stay engaged while |δ_s| ≤ 2R (Potyondy 2015).
#[inline]
#[must_use]
pub fn faces_engaged<const N: usize>(kin: &ContactKinematics, st: &FlatJointState<N>) -> bool {
    let touching = st.surface_gap(kin.gap) - st.bend().abs() * st.radius <= 0.0;
    touching && st.shear_displacement.abs() <= 2.0 * st.radius
}

/// Relative shear displacement of the two faces since installation (m).
///
/// Disk–disk, total form (DERIVED): with ψ the angle of the centre line, Δψ its change since
/// installation and Δφ_b the rotations of the bodies,
/// δ_s = (R₁ + g_c/2)(Δψ − Δφ₁) + (R₂ + g_c/2)(Δψ − Δφ₂).
/// Its rate is v_rel·t̂ (the incremental PFC update, Itasca PFC "Force-Displacement Law";
/// `docs/theory.md §"Flat joint: shear"`) up to a term of order ġ_c·Δψ, and being
/// a function of the configuration it makes the bonded response path-independent and
/// objective. Disk–wall: the incremental sum of v_rel·t̂ Δt.
#[inline]
#[must_use]
pub fn shear_displacement<const N: usize>(kin: &ContactKinematics, st: &FlatJointState<N>) -> Real {
    match kin.second {
        SecondBody::Disk => {
            let n0 = st.installed_normal;
            let dpsi = angle_between(n0.dot(kin.normal), cross(n0, kin.normal));
            let half_gap = 0.5 * kin.gap;
            (kin.radius1 + half_gap) * (dpsi - st.rotation1)
                + (kin.radius2 + half_gap) * (dpsi - st.rotation2)
        }
        SecondBody::Wall => st.shear_displacement + kin.rel_velocity.dot(kin.tangent()) * kin.dt,
    }
}

/// The angle atan2(s, c) between two unit vectors with cosine c and sine s, in (−π, π].
///
/// In the small-angle range that bonded joints live in (c > 0 and |s| ≤ 1/64, i.e. |angle| ≤
/// 0.9°) the series asin s = s + s³/6 + 3s⁵/40 + 5s⁷/112 replaces the libm call: its
/// truncation error is below 35s⁹/1152, 1.1e-16 of the angle, and the unit lengths of the two
/// vectors (each to an ulp or two) bound the rest. Larger angles go to `atan2`. Either way the
/// result is a deterministic function of (c, s).
#[inline]
#[must_use]
fn angle_between(c: Real, s: Real) -> Real {
    if c > 0.0 && s.abs() <= 1.0 / 64.0 {
        let s2 = s * s;
        // Estrin's scheme: the two halves of the polynomial in s² are independent
        let p = (1.0 / 6.0 + 3.0 / 40.0 * s2) + (s2 * s2) * (5.0 / 112.0);
        s + s * s2 * p
    } else {
        wide_angle(c, s)
    }
}

/// `atan2(s, c)` for [`angle_between`]'s large angles, out of line and marked cold: the libm
/// call clobbers every vector register, and as a cold path it takes the saves and restores
/// that the call needs with it instead of leaving them on every joint update (8 instructions
/// a contact fewer on the bonded packing; the operations are the same).
#[cold]
#[inline(never)]
fn wide_angle(c: Real, s: Real) -> Real {
    s.atan2(c)
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact arithmetic is asserted on purpose
mod tests {
    use super::*;

    /// The series branch agrees with `atan2` to a few ulps over its whole range and at its edge,
    /// and the fallback is `atan2` itself.
    #[test]
    fn angle_between_matches_atan2() {
        let edge = (1.0f64 / 64.0).asin();
        for k in -4000..=4000 {
            let a = edge * f64::from(k) / 4000.0;
            let (c, s) = (a.cos(), a.sin());
            let exact = s.atan2(c);
            let got = angle_between(c, s);
            assert!(
                (got - exact).abs() <= 4.0 * f64::EPSILON * exact.abs(),
                "{a}: {got} vs {exact}"
            );
            // as the joint sees it: unit vectors from normalised differences
            let n0 = mesodem_core::Vec2::new(3.0, -1.7).normalize();
            let n = mesodem_core::Vec2::from_angle(a)
                .rotate(n0 * 7.3)
                .normalize();
            let exact = cross(n0, n).atan2(n0.dot(n));
            let got = angle_between(n0.dot(n), cross(n0, n));
            assert!((got - exact).abs() <= 8.0 * f64::EPSILON * exact.abs() + 1e-300);
        }
        for &(c, s) in &[
            (0.0, 1.0),
            (-1.0, 1e-9),
            (1.0, 0.5),
            (-1.0, -0.0),
            (0.0, 0.0),
        ] {
            assert_eq!(angle_between(c, s).to_bits(), s.atan2(c).to_bits());
        }
        assert_eq!(angle_between(1.0, 0.0), 0.0);
    }
}
