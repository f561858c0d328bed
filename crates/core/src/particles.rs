//! Structure-of-arrays store of disks.

use serde::{Deserialize, Serialize};

use crate::{CoreError, Interval, InvalidValue, ParticleId, Phase, Real, Vec2, checks};

/// Disks stored as parallel arrays (structure of arrays), indexed by [`ParticleId`].
///
/// All fields are public so that integrators and scenes can stream over them; keep the arrays
/// the same length (use [`Particles::push_disk`] or [`Particles::push`]).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Particles {
    /// Disk thickness t (m), shared by all disks.
    pub thickness: Real,
    /// Centre position (m).
    pub position: Vec<Vec2>,
    /// Translational velocity (m/s).
    pub velocity: Vec<Vec2>,
    /// Accumulated rotation angle (rad, counter-clockwise).
    pub rotation: Vec<Real>,
    /// Spin (rad/s, counter-clockwise).
    pub spin: Vec<Real>,
    /// Radius (m).
    pub radius: Vec<Real>,
    /// Mass (kg).
    pub mass: Vec<Real>,
    /// Moment of inertia about the centre (kg·m²).
    pub inertia: Vec<Real>,
    /// Material phase.
    pub phase: Vec<Phase>,
    /// Resultant force (N), rebuilt every step.
    pub force: Vec<Vec2>,
    /// Resultant torque (N·m, counter-clockwise), rebuilt every step.
    pub torque: Vec<Real>,
}

impl Particles {
    /// An empty store for disks of thickness `thickness` (m).
    #[must_use]
    pub fn new(thickness: Real) -> Self {
        Self {
            thickness,
            ..Self::default()
        }
    }

    /// Number of particles.
    #[must_use]
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// `true` when the store holds no particle.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// Adds a solid disk of radius `radius` (m) and density `density` (kg/m³) at rest:
    /// m = ρπR²t, I = ½mR² (the PFC2D disk of thickness t, `docs/theory.md §"Conventions"`).
    pub fn push_disk(
        &mut self,
        position: Vec2,
        radius: Real,
        density: Real,
        phase: Phase,
    ) -> Result<ParticleId, CoreError> {
        let radius = checks::positive("radius", radius)?;
        let density = checks::positive("density", density)?;
        checks::positive("thickness", self.thickness)?;
        let mass = density * std::f64::consts::PI * radius * radius * self.thickness;
        self.push(position, radius, mass, 0.5 * mass * radius * radius, phase)
    }

    /// Adds a particle with explicit mass (kg) and moment of inertia (kg·m²), at rest.
    pub fn push(
        &mut self,
        position: Vec2,
        radius: Real,
        mass: Real,
        inertia: Real,
        phase: Phase,
    ) -> Result<ParticleId, CoreError> {
        checks::finite("position.x", position.x)?;
        checks::finite("position.y", position.y)?;
        checks::positive("radius", radius)?;
        checks::positive("mass", mass)?;
        checks::positive("inertia", inertia)?;
        let id = ParticleId(u32::try_from(self.len()).map_err(|_| InvalidValue {
            name: "particle count",
            value: self.len() as f64,
            range: Interval::closed(0.0, f64::from(u32::MAX)),
        })?);
        self.position.push(position);
        self.velocity.push(Vec2::ZERO);
        self.rotation.push(0.0);
        self.spin.push(0.0);
        self.radius.push(radius);
        self.mass.push(mass);
        self.inertia.push(inertia);
        self.phase.push(phase);
        self.force.push(Vec2::ZERO);
        self.torque.push(0.0);
        Ok(id)
    }

    /// Sets every resultant force and torque to zero (start of a force pass).
    pub fn clear_forces(&mut self) {
        self.force.fill(Vec2::ZERO);
        self.torque.fill(0.0);
    }

    /// Total kinetic energy ½Σ(m v² + I ω²) in J.
    #[must_use]
    pub fn kinetic_energy(&self) -> Real {
        let mut e = 0.0;
        for i in 0..self.len() {
            e += 0.5 * self.mass[i] * self.velocity[i].length_squared()
                + 0.5 * self.inertia[i] * self.spin[i] * self.spin[i];
        }
        e
    }

    /// Total solid area Σ πR² (m²).
    #[must_use]
    pub fn solid_area(&self) -> Real {
        self.radius
            .iter()
            .map(|r| std::f64::consts::PI * r * r)
            .sum()
    }

    /// `true` when every array has the same length and every value is finite.
    #[must_use]
    pub fn is_consistent(&self) -> bool {
        let n = self.len();
        let same = [
            self.velocity.len(),
            self.rotation.len(),
            self.spin.len(),
            self.radius.len(),
            self.mass.len(),
            self.inertia.len(),
            self.phase.len(),
            self.force.len(),
            self.torque.len(),
        ]
        .iter()
        .all(|&l| l == n);
        same && self
            .position
            .iter()
            .chain(&self.velocity)
            .all(|v| v.is_finite())
            && self
                .rotation
                .iter()
                .chain(&self.spin)
                .chain(&self.radius)
                .chain(&self.mass)
                .chain(&self.inertia)
                .all(|x| x.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn disk_mass_and_inertia_follow_thickness() {
        let mut p = Particles::new(0.01);
        let id = p
            .push_disk(Vec2::ZERO, 2e-3, 2700.0, Phase::Aggregate)
            .unwrap();
        let m = 2700.0 * std::f64::consts::PI * 4e-6 * 0.01;
        approx::assert_relative_eq!(p.mass[id.index()], m, max_relative = 1e-15);
        approx::assert_relative_eq!(p.inertia[id.index()], 0.5 * m * 4e-6, max_relative = 1e-15);
        assert!(p.is_consistent());
    }

    #[test]
    fn invalid_disks_are_rejected() {
        let mut p = Particles::new(1.0);
        assert!(p.push_disk(Vec2::ZERO, 0.0, 1.0, Phase::Paste).is_err());
        assert!(p.push_disk(Vec2::ZERO, 1.0, -1.0, Phase::Paste).is_err());
        assert!(
            p.push_disk(Vec2::new(f64::NAN, 0.0), 1.0, 1.0, Phase::Paste)
                .is_err()
        );
        assert!(p.is_empty());
        let mut q = Particles::new(0.0);
        assert!(q.push_disk(Vec2::ZERO, 1.0, 1.0, Phase::Paste).is_err());
    }

    #[test]
    fn kinetic_energy_sums_translation_and_rotation() {
        let mut p = Particles::new(1.0);
        p.push(Vec2::ZERO, 1.0, 2.0, 3.0, Phase::Paste).unwrap();
        p.velocity[0] = Vec2::new(3.0, 4.0);
        p.spin[0] = 2.0;
        approx::assert_relative_eq!(p.kinetic_energy(), 0.5 * 2.0 * 25.0 + 0.5 * 3.0 * 4.0);
    }
}
