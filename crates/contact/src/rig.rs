//! A two-body rig: drive one contact through prescribed motions, as an explicit integrator
//! would (Itasca's two-grain tests fix the velocities and spins of both balls the same way).

use mesodem_core::{Phase, Real, Vec2};

use crate::{ContactKinematics, DiskState};

/// Two disks in contact, moved by prescribed poses: each step the velocities are the pose
/// change divided by Δt, and the kinematics are evaluated at the new pose (as an explicit
/// integrator would).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairRig {
    /// Body 1 (its position and velocity are overwritten by the poses).
    pub body1: DiskState,
    /// Body 2.
    pub body2: DiskState,
    /// Rotation of body 1 (rad).
    pub rotation1: Real,
    /// Rotation of body 2 (rad).
    pub rotation2: Real,
    /// Disk thickness (m).
    pub thickness: Real,
    /// Time step (s).
    pub dt: Real,
}

impl PairRig {
    /// Two disks of radii `r1`, `r2` on the x axis with contact gap `gap`, at rest.
    #[must_use]
    pub fn new(r1: Real, r2: Real, gap: Real, phases: (Phase, Phase)) -> Self {
        let disk = |x: Real, r: Real, phase| DiskState {
            position: Vec2::new(x, 0.0),
            velocity: Vec2::ZERO,
            spin: 0.0,
            radius: r,
            mass: 2000.0 * std::f64::consts::PI * r * r,
            phase,
        };
        Self {
            body1: disk(0.0, r1, phases.0),
            body2: disk(r1 + r2 + gap, r2, phases.1),
            rotation1: 0.0,
            rotation2: 0.0,
            thickness: 1.0,
            dt: 1e-6,
        }
    }

    /// Kinematics at the current pose with the current velocities.
    #[must_use]
    pub fn kinematics(&self) -> ContactKinematics {
        ContactKinematics::disk_disk(&self.body1, &self.body2, self.thickness, self.dt)
    }

    /// Moves body 1 by `d1`, body 2 by `d2` and rotates them by `a1`, `a2` in one step, and
    /// returns the kinematics at the new pose.
    pub fn step(&mut self, d1: Vec2, a1: Real, d2: Vec2, a2: Real) -> ContactKinematics {
        self.body1.velocity = d1 / self.dt;
        self.body2.velocity = d2 / self.dt;
        self.body1.spin = a1 / self.dt;
        self.body2.spin = a2 / self.dt;
        self.body1.position += d1;
        self.body2.position += d2;
        self.rotation1 += a1;
        self.rotation2 += a2;
        self.kinematics()
    }

    /// The same rig with the whole configuration turned by `angle` about the origin and
    /// shifted by `shift` (a rigid motion of the pair).
    #[must_use]
    pub fn transformed(&self, angle: Real, shift: Vec2) -> Self {
        let rot = Vec2::from_angle(angle);
        let mut out = *self;
        for b in [&mut out.body1, &mut out.body2] {
            b.position = rot.rotate(b.position) + shift;
            b.velocity = rot.rotate(b.velocity);
        }
        out.rotation1 += angle;
        out.rotation2 += angle;
        out
    }

    /// The same rig with bodies 1 and 2 exchanged.
    #[must_use]
    pub fn swapped(&self) -> Self {
        Self {
            body1: self.body2,
            body2: self.body1,
            rotation1: self.rotation2,
            rotation2: self.rotation1,
            ..*self
        }
    }
}

/// One step of a prescribed relative motion, as fractions of the smaller radius (translation
/// of body 2) and radians (rotations).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionStep {
    /// Translation of body 2 in units of min(R₁, R₂).
    pub translation: Vec2,
    /// Rotation increment of body 1 (rad).
    pub rotation1: Real,
    /// Rotation increment of body 2 (rad).
    pub rotation2: Real,
}
