//! The per-particle ghost width of docs/scale-out.md, "Ghost layers and their width".
//!
//! A pair (i, j) is a contact candidate when |xᵢ − xⱼ| ≤ Rᵢ + Rⱼ + m, m = range + skin (the
//! scene's rule). For i owned by rank B and j by its neighbour A (a face or a corner
//! neighbour, `cells`), let dᵢ be the distance from xᵢ to A's domain and dⱼ the distance from
//! xⱼ to B's (perpendicular to the face for a face neighbour, Euclidean to the corner for a
//! corner neighbour). As xⱼ lies in A's domain and xᵢ in B's, each is at most |xᵢ − xⱼ|. So:
//!
//! * B computes its *face radius* for A, R_face = max Rᵢ over its owned i with
//!   dᵢ ≤ Rᵢ + R_max + m (R_max the largest radius of the specimen): every owned particle
//!   that can be a candidate of anything in A's domain is among them. −∞ when there is none.
//! * A sends B, as ghosts, its owned j with dⱼ ≤ R_face + Rⱼ + m.
//!
//! Every candidate pair across a face or corner then has its other member on each side: a
//! coarse aggregate at the face widens the layer only where it sits, and a face that holds
//! only paste gets a layer of about 2 R_paste + m. Both comparisons carry a relative slack of
//! [`SLACK`], so that a rounding in dᵢ or dⱼ can never drop a pair the grid finds.
//!
//! Bonded joints that have been stretched past the candidate distance keep their state; their
//! members are sent as ghosts whatever their distance (the rebuild adds them, `rebuild`).

use mesodem_core::Real;

/// Relative slack of the width comparisons (a few hundred ulps).
pub const SLACK: Real = 1e-12;

/// The width rule for a specimen of largest radius `r_max` and candidate margin `margin`
/// (range + skin), both m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct GhostRule {
    pub r_max: Real,
    pub margin: Real,
}

impl GhostRule {
    /// The face radius over owned particles `(distance to the neighbour's domain, radius)`: −∞
    /// when none qualifies.
    pub fn face_radius(&self, owned: impl Iterator<Item = (Real, Real)>) -> Real {
        owned
            .filter(|&(d, r)| d <= (r + self.r_max + self.margin) * (1.0 + SLACK))
            .fold(Real::NEG_INFINITY, |m, (_, r)| m.max(r))
    }

    /// `true` when an owned particle of radius `r` at distance `d` from a neighbour's domain is
    /// a ghost of that neighbour, whose face radius for this rank is `r_face`.
    pub fn sends(&self, d: Real, r: Real, r_face: Real) -> bool {
        d <= (r_face + r + self.margin) * (1.0 + SLACK)
    }

    /// The farthest two centres can be and still be candidates: 2 R_max + margin (the least
    /// width of an interior slab, column or row).
    pub fn reach(&self) -> Real {
        2.0 * self.r_max + self.margin
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_large_disk_at_the_face_widens_the_layer_only_for_itself() {
        let rule = GhostRule {
            r_max: 3e-3,
            margin: 1e-5,
        };
        // receiving side: paste disks (0.1 mm) near the face, and one aggregate (3 mm)
        let paste_only = rule.face_radius([(0.05e-3, 0.1e-3), (0.15e-3, 0.1e-3)].into_iter());
        assert_eq!(paste_only.to_bits(), 0.1e-3f64.to_bits());
        let with_aggregate = rule.face_radius([(0.05e-3, 0.1e-3), (2.9e-3, 3e-3)].into_iter());
        assert_eq!(with_aggregate.to_bits(), 3e-3f64.to_bits());
        // an aggregate too far from the face to reach across it does not count
        let far = rule.face_radius([(0.05e-3, 0.1e-3), (6.1e-3, 3e-3)].into_iter());
        assert_eq!(far.to_bits(), 0.1e-3f64.to_bits());
        let none = rule.face_radius(std::iter::empty());
        assert!(none.is_infinite() && none < 0.0);
        // sending side: a paste disk 0.5 mm from the face goes only next to the aggregate
        assert!(!rule.sends(0.5e-3, 0.1e-3, paste_only));
        assert!(rule.sends(0.5e-3, 0.1e-3, with_aggregate));
        assert!(rule.sends(0.2e-3, 0.1e-3, paste_only));
        assert!(!rule.sends(0.0, 0.1e-3, Real::NEG_INFINITY));
    }
}
