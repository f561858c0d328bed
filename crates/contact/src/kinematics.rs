//! Contact geometry and relative motion: the values a contact law receives (Cundall & Strack
//! 1979; Itasca PFC "Contact Resolution" and "Force-Displacement Law";
//! `docs/theory.md §"Contact geometry"`).

use mesodem_core::{Particles, Phase, Real, Vec2, cross, math::spin_velocity, perp};
use serde::{Deserialize, Serialize};

/// What body 2 of a contact is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SecondBody {
    /// Another disk.
    Disk,
    /// A rigid wall (facet): its radius is taken as zero and its mass as infinite, so the
    /// contact mass is `mass1` and the deformability length is `radius1`.
    Wall,
}

/// Plain `Copy` values describing one contact at the current step (SI units).
///
/// Sign conventions (see `mesodem-core`): `normal` points from body 1 to body 2; the tangent is
/// `k̂ × normal`; `gap > 0` means the surfaces are apart.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContactKinematics {
    /// Unit normal n̂ from body 1 to body 2.
    pub normal: Vec2,
    /// Contact gap g_c = |x₂ − x₁| − R₁ − R₂ (m); negative is overlap.
    pub gap: Real,
    /// Contact point x_c = x₁ + (R₁ + g_c/2) n̂ (m; standard PFC, UNCONFIRMED contact location).
    pub point: Vec2,
    /// Branch vector from the centre of body 1 to the contact point (m).
    pub branch1: Vec2,
    /// Branch vector from the centre of body 2 to the contact point (m).
    pub branch2: Vec2,
    /// Velocity of the face of body 2 relative to the face of body 1 at x_c (m/s).
    pub rel_velocity: Vec2,
    /// Relative spin ω₂ − ω₁ (rad/s).
    pub rel_spin: Real,
    /// Spin of body 1 (rad/s).
    pub spin1: Real,
    /// Spin of body 2 (rad/s); the wall's spin for a wall.
    pub spin2: Real,
    /// Radius of body 1 (m).
    pub radius1: Real,
    /// Radius of body 2 (m); zero for a wall.
    pub radius2: Real,
    /// Mass of body 1 (kg).
    pub mass1: Real,
    /// Mass of body 2 (kg); ignored for a wall.
    pub mass2: Real,
    /// Phase of body 1.
    pub phase1: Phase,
    /// Phase of body 2 (for a wall: the phase of body 1).
    pub phase2: Phase,
    /// What body 2 is.
    pub second: SecondBody,
    /// Disk thickness t (m).
    pub thickness: Real,
    /// Time step Δt (s).
    pub dt: Real,
}

/// State of one rigid disk as seen by the contact geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiskState {
    /// Centre (m).
    pub position: Vec2,
    /// Velocity (m/s).
    pub velocity: Vec2,
    /// Spin (rad/s, counter-clockwise).
    pub spin: Real,
    /// Radius (m).
    pub radius: Real,
    /// Mass (kg).
    pub mass: Real,
    /// Phase.
    pub phase: Phase,
}

impl DiskState {
    /// The state of particle `k` of the store `p` (position, velocity, spin, radius, mass,
    /// phase).
    #[inline(always)]
    #[must_use]
    pub fn of_particle(p: &Particles, k: usize) -> Self {
        DiskArrays::of(p).disk(k)
    }
}

/// The particle arrays a disk's [`DiskState`] is read from, all cut to the store's length:
/// an index checked once against that length is in bounds in every array, so a contact pass
/// that reads two disks a pair makes two bounds checks instead of twelve.
#[derive(Debug, Clone, Copy)]
pub struct DiskArrays<'a> {
    position: &'a [Vec2],
    velocity: &'a [Vec2],
    spin: &'a [Real],
    radius: &'a [Real],
    mass: &'a [Real],
    phase: &'a [Phase],
}

impl<'a> DiskArrays<'a> {
    /// The arrays of the store `p`, each cut to `p.len()`.
    #[inline(always)]
    #[must_use]
    pub fn of(p: &'a Particles) -> Self {
        let n = p.len();
        Self {
            position: &p.position[..n],
            velocity: &p.velocity[..n],
            spin: &p.spin[..n],
            radius: &p.radius[..n],
            mass: &p.mass[..n],
            phase: &p.phase[..n],
        }
    }

    /// Disk `k`'s centre (m).
    #[inline(always)]
    #[must_use]
    pub fn position(&self, k: usize) -> Vec2 {
        self.position[k]
    }

    /// Disk `k`'s radius (m).
    #[inline(always)]
    #[must_use]
    pub fn radius(&self, k: usize) -> Real {
        self.radius[k]
    }

    /// Disk `k`'s state.
    #[inline(always)]
    #[must_use]
    pub fn disk(&self, k: usize) -> DiskState {
        DiskState {
            position: self.position[k],
            velocity: self.velocity[k],
            spin: self.spin[k],
            radius: self.radius[k],
            mass: self.mass[k],
            phase: self.phase[k],
        }
    }
}

/// Normal used when two centres coincide (or their distance is not a finite positive number):
/// +x. The gap is then −(R₁ + R₂), a full overlap, and every output stays finite.
pub const FALLBACK_NORMAL: Vec2 = Vec2::X;

/// Unit vector along `d` and its length: [`FALLBACK_NORMAL`] when the length is not a finite
/// positive number, and the length 0 when it is not finite.
///
/// The degenerate case is out of line and cold: coincident or non-finite centres are rare,
/// and choosing between the two normals without a branch costs every pair a dozen mask
/// instructions (the values are the same either way).
#[inline]
fn normal_and_distance(d: Vec2) -> (Vec2, Real) {
    let dist = d.length();
    if dist.is_finite() && dist > 0.0 {
        (d / dist, dist)
    } else {
        degenerate_normal(dist)
    }
}

/// [`normal_and_distance`] for a length `dist` that is not a finite positive number.
#[cold]
#[inline(never)]
fn degenerate_normal(dist: Real) -> (Vec2, Real) {
    (FALLBACK_NORMAL, if dist.is_finite() { dist } else { 0.0 })
}

impl ContactKinematics {
    /// Disk–disk contact geometry (parry-style name: one function per shape pair).
    #[inline]
    #[must_use]
    pub fn disk_disk(a: &DiskState, b: &DiskState, thickness: Real, dt: Real) -> Self {
        let (normal, dist) = normal_and_distance(b.position - a.position);
        let gap = dist - a.radius - b.radius;
        let point = a.position + (a.radius + 0.5 * gap) * normal;
        let branch1 = point - a.position;
        let branch2 = point - b.position;
        let rel_velocity = (b.velocity + spin_velocity(b.spin, branch2))
            - (a.velocity + spin_velocity(a.spin, branch1));
        Self {
            normal,
            gap,
            point,
            branch1,
            branch2,
            rel_velocity,
            rel_spin: b.spin - a.spin,
            spin1: a.spin,
            spin2: b.spin,
            radius1: a.radius,
            radius2: b.radius,
            mass1: a.mass,
            mass2: b.mass,
            phase1: a.phase,
            phase2: b.phase,
            second: SecondBody::Disk,
            thickness,
            dt,
        }
    }

    /// Disk–wall contact from the wall's closest point to the disk centre, the wall's velocity
    /// at that point and its spin (rad/s). The normal points from the disk (body 1) to the wall.
    #[must_use]
    pub fn disk_wall(
        disk: &DiskState,
        closest: Vec2,
        wall_velocity: Vec2,
        wall_spin: Real,
        thickness: Real,
        dt: Real,
    ) -> Self {
        let (normal, dist) = normal_and_distance(closest - disk.position);
        let gap = dist - disk.radius;
        let point = disk.position + (disk.radius + 0.5 * gap) * normal;
        let branch1 = point - disk.position;
        let rel_velocity = wall_velocity - (disk.velocity + spin_velocity(disk.spin, branch1));
        Self {
            normal,
            gap,
            point,
            branch1,
            branch2: point - closest,
            rel_velocity,
            rel_spin: wall_spin - disk.spin,
            spin1: disk.spin,
            spin2: wall_spin,
            radius1: disk.radius,
            radius2: 0.0,
            mass1: disk.mass,
            mass2: disk.mass,
            phase1: disk.phase,
            phase2: disk.phase,
            second: SecondBody::Wall,
            thickness,
            dt,
        }
    }

    /// In-plane tangent t̂ = k̂ × n̂.
    #[inline]
    #[must_use]
    pub fn tangent(&self) -> Vec2 {
        perp(self.normal)
    }

    /// Contact mass m_c = m₁m₂/(m₁ + m₂) for two disks, m₁ against a wall (kg; Itasca PFC
    /// "Contact Resolution").
    #[inline]
    #[must_use]
    pub fn contact_mass(&self) -> Real {
        match self.second {
            SecondBody::Disk => self.mass1 * self.mass2 / (self.mass1 + self.mass2),
            SecondBody::Wall => self.mass1,
        }
    }

    /// Smaller radius of the pair (the wall counts as infinitely large).
    #[inline]
    #[must_use]
    pub fn min_radius(&self) -> Real {
        match self.second {
            SecondBody::Disk => self.radius1.min(self.radius2),
            SecondBody::Wall => self.radius1,
        }
    }

    /// Torque (about each centre, N·m) that a contact force `f` on body 2 at x_c and a couple
    /// `m` on body 2 exert on body 1 and body 2: `(τ₁, τ₂)` (Itasca PFC "Force-Displacement
    /// Law"; `docs/theory.md §"Contact geometry"`).
    #[inline]
    #[must_use]
    pub fn torques(&self, f: Vec2, m: Real) -> (Real, Real) {
        (-cross(self.branch1, f) - m, cross(self.branch2, f) + m)
    }

    /// The same contact seen with bodies 1 and 2 exchanged (disk–disk only).
    #[must_use]
    pub fn swapped(&self) -> Self {
        Self {
            normal: -self.normal,
            branch1: self.branch2,
            branch2: self.branch1,
            rel_velocity: -self.rel_velocity,
            rel_spin: -self.rel_spin,
            spin1: self.spin2,
            spin2: self.spin1,
            radius1: self.radius2,
            radius2: self.radius1,
            mass1: self.mass2,
            mass2: self.mass1,
            phase1: self.phase2,
            phase2: self.phase1,
            ..*self
        }
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact arithmetic is asserted on purpose
mod tests {
    use super::*;

    fn disk(x: f64, y: f64, r: f64) -> DiskState {
        DiskState {
            position: Vec2::new(x, y),
            velocity: Vec2::ZERO,
            spin: 0.0,
            radius: r,
            mass: 1.0,
            phase: Phase::Paste,
        }
    }

    #[test]
    fn gap_point_and_branches() {
        let k = ContactKinematics::disk_disk(&disk(0.0, 0.0, 1.0), &disk(3.0, 0.0, 1.5), 1.0, 1e-6);
        assert_eq!(k.normal, Vec2::X);
        assert!((k.gap - 0.5).abs() < 1e-15);
        assert!((k.point.x - 1.25).abs() < 1e-15);
        assert!((k.branch2.x + 1.75).abs() < 1e-15);
        assert_eq!(k.tangent(), Vec2::Y);
    }

    #[test]
    fn spin_of_both_bodies_enters_relative_velocity() {
        let mut a = disk(0.0, 0.0, 1.0);
        let mut b = disk(2.0, 0.0, 1.0);
        a.spin = 1.0;
        b.spin = 1.0;
        // equal spins: faces at x_c move as ω·(k×branch): a's face +y, b's face −y
        let k = ContactKinematics::disk_disk(&a, &b, 1.0, 1.0);
        assert!((k.rel_velocity - Vec2::new(0.0, -2.0)).length() < 1e-15);
        assert_eq!(k.rel_spin, 0.0);
    }

    #[test]
    fn coincident_centres_fall_back_to_x() {
        let k = ContactKinematics::disk_disk(&disk(1.0, 1.0, 1.0), &disk(1.0, 1.0, 2.0), 1.0, 1.0);
        assert_eq!(k.normal, FALLBACK_NORMAL);
        assert_eq!(k.gap, -3.0);
        assert!(k.point.is_finite());
    }
}
