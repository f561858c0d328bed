//! The average contact stress tensor of a measurement region (Love–Weber formula: Love 1927;
//! Weber 1966; `docs/theory.md §"Average stress"`): σ̄ = −(1/V) Σ_c F⁽ᶜ⁾ ⊗ L⁽ᶜ⁾, tension positive.
//!
//! F⁽ᶜ⁾ is the force on body 2 and L⁽ᶜ⁾ = x₂ − x₁ the branch vector; V = region area × t.
//! **Inclusion rule:** each contact counts with the fraction of its branch segment that lies in
//! the region (a contact wholly inside counts fully). For regions much larger than the grains
//! this is PFC's "contacts in the region" rule; unlike it, the count does not jump when a layer
//! of contacts crosses the region's edge, which matters on regular lattices (PFC's exact
//! rule is UNCONFIRMED, `docs/theory.md §"Average stress"`). Summation is in contact-store order.

use mesodem_core::{Particles, Vec2};
use mesodem_scene::ContactStore;
use serde::{Deserialize, Serialize};

/// A 2 × 2 tensor `[[xx, xy], [yx, yy]]` (stress in Pa, tension positive; or strain).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Tensor2 {
    /// xx component.
    pub xx: f64,
    /// xy component (row x, column y).
    pub xy: f64,
    /// yx component.
    pub yx: f64,
    /// yy component.
    pub yy: f64,
}

impl Tensor2 {
    /// Symmetric part.
    #[must_use]
    pub fn symmetric(&self) -> Self {
        let s = 0.5 * (self.xy + self.yx);
        Self {
            xx: self.xx,
            xy: s,
            yx: s,
            yy: self.yy,
        }
    }

    /// `true` when every component is finite.
    #[must_use]
    pub fn is_finite(&self) -> bool {
        self.xx.is_finite() && self.xy.is_finite() && self.yx.is_finite() && self.yy.is_finite()
    }
}

/// An axis-aligned rectangular region (m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Region {
    /// Lower-left corner.
    pub min: Vec2,
    /// Upper-right corner.
    pub max: Vec2,
}

impl Region {
    /// Area (m²).
    #[must_use]
    pub fn area(&self) -> f64 {
        (self.max.x - self.min.x) * (self.max.y - self.min.y)
    }

    /// `true` when `x` lies in the closed rectangle.
    #[must_use]
    pub fn contains(&self, x: Vec2) -> bool {
        x.x >= self.min.x && x.x <= self.max.x && x.y >= self.min.y && x.y <= self.max.y
    }

    /// Fraction of the segment `a → b` inside the rectangle (Liang–Barsky clipping), in [0, 1].
    #[must_use]
    pub fn segment_fraction(&self, a: Vec2, b: Vec2) -> f64 {
        let d = b - a;
        let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
        for (p, q) in [
            (-d.x, a.x - self.min.x),
            (d.x, self.max.x - a.x),
            (-d.y, a.y - self.min.y),
            (d.y, self.max.y - a.y),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    return 0.0;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
            }
        }
        (t1 - t0).max(0.0)
    }
}

/// The average stress tensor (Love 1927; Weber 1966) of `region` over the disk–disk contacts of
/// `contacts` (Pa, tension positive) and the summed inclusion weight (the number of contacts
/// counted).
#[must_use]
pub fn average_stress<S>(
    particles: &Particles,
    contacts: &ContactStore<S>,
    region: &Region,
) -> (Tensor2, f64) {
    average_stress_of(
        particles,
        contacts
            .iter()
            .map(|(_, i, j, _, slot)| (i.index(), j.index(), slot.force)),
        region,
    )
}

/// [`average_stress`] over contacts given as (body 1, body 2, force on body 2), summed in the
/// order given (a decomposed scene's gathered contacts, in increasing global ids).
#[must_use]
pub fn average_stress_of(
    particles: &Particles,
    contacts: impl IntoIterator<Item = (usize, usize, Vec2)>,
    region: &Region,
) -> (Tensor2, f64) {
    let mut s = Tensor2::default();
    let mut weight = 0.0;
    for (i, j, f) in contacts {
        let (a, b) = (particles.position[i], particles.position[j]);
        let w = region.segment_fraction(a, b);
        if w <= 0.0 {
            continue;
        }
        let l = b - a;
        s.xx += w * f.x * l.x;
        s.xy += w * f.x * l.y;
        s.yx += w * f.y * l.x;
        s.yy += w * f.y * l.y;
        weight += w;
    }
    let v = region.area() * particles.thickness;
    let k = if v > 0.0 { -1.0 / v } else { 0.0 };
    (
        Tensor2 {
            xx: k * s.xx,
            xy: k * s.xy,
            yx: k * s.yx,
            yy: k * s.yy,
        },
        weight,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_counts_the_inside_part() {
        let r = Region {
            min: Vec2::new(0.0, 0.0),
            max: Vec2::new(1.0, 1.0),
        };
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(close(
            r.segment_fraction(Vec2::new(0.2, 0.5), Vec2::new(0.8, 0.5)),
            1.0
        ));
        assert!(close(
            r.segment_fraction(Vec2::new(0.5, -1.0), Vec2::new(0.5, 1.0)),
            0.5
        ));
        assert!(close(
            r.segment_fraction(Vec2::new(2.0, 0.5), Vec2::new(3.0, 0.5)),
            0.0
        ));
        assert!(close(
            r.segment_fraction(Vec2::new(-1.0, -1.0), Vec2::new(2.0, 2.0)),
            1.0 / 3.0
        ));
    }
}
