//! Scalar and vector aliases. Every crate uses these, so a 3-D variant touches one place.

/// Floating-point type of the whole workspace.
pub type Real = f64;

/// A 2-D vector in metres, newtons, metres per second… (`glam::DVec2`).
pub type Vec2 = glam::DVec2;

/// z-component of the cross product `a × b` of two in-plane vectors.
#[inline]
#[must_use]
pub fn cross(a: Vec2, b: Vec2) -> Real {
    a.x * b.y - a.y * b.x
}

/// `k̂ × a`: the in-plane vector `a` turned 90° counter-clockwise.
#[inline]
#[must_use]
pub fn perp(a: Vec2) -> Vec2 {
    Vec2::new(-a.y, a.x)
}

/// `ω k̂ × r`: velocity of a point at offset `r` on a body spinning at `omega` (rad/s).
#[inline]
#[must_use]
pub fn spin_velocity(omega: Real, r: Vec2) -> Vec2 {
    omega * perp(r)
}

/// The median of `values`, which it reorders: the middle value, or the mean of the middle two
/// of an even count; 0 for none.
#[must_use]
pub fn median(values: &mut [Real]) -> Real {
    if values.is_empty() {
        return 0.0;
    }
    values.sort_unstable_by(Real::total_cmp);
    let n = values.len();
    if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact arithmetic is asserted on purpose
mod tests {
    use super::*;

    #[test]
    fn perp_is_ccw_quarter_turn_and_cross_is_right_handed() {
        let x = Vec2::X;
        assert_eq!(perp(x), Vec2::Y);
        assert_eq!(cross(Vec2::X, Vec2::Y), 1.0);
        assert_eq!(cross(Vec2::Y, Vec2::X), -1.0);
        // k × t = −n with t = k × n
        let n = Vec2::new(0.6, 0.8);
        let t = perp(n);
        assert!((perp(t) + n).length() < 1e-15);
    }

    #[test]
    fn median_of_odd_even_and_empty_sets() {
        assert_eq!(median(&mut [3.0, -1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 3.0, 2.0]), 2.5);
        assert_eq!(median(&mut []), 0.0);
    }
}
