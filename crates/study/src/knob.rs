//! The knobs of a test's numerics and the value of every knob in one run.

use mesodem_contact::MAX_ELEMENTS;
use mesodem_core::checks::{in_closed, positive};
use mesodem_protocols::ProtocolError;
use serde::{Deserialize, Serialize};

/// A numerical choice that trades accuracy for time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Knob {
    /// Safety factor of the stable time step, `run.time_step_safety`.
    TimeStepSafety,
    /// Loading velocity as a multiple of the paper's
    /// ([`mesodem_protocols::Protocol::paper_velocity`]).
    LoadingVelocity,
    /// Cundall local damping α of the loading stage, `run.damping`.
    Damping,
    /// Number of elements N_r of every flat joint.
    FlatJointElements,
    /// Particle size factor handed to the specimen factory (larger: coarser, fewer particles).
    Resolution,
}

impl Knob {
    /// Every knob, in table order.
    pub const ALL: [Knob; 5] = [
        Knob::TimeStepSafety,
        Knob::LoadingVelocity,
        Knob::Damping,
        Knob::FlatJointElements,
        Knob::Resolution,
    ];

    /// snake_case name (CSV).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Knob::TimeStepSafety => "time_step_safety",
            Knob::LoadingVelocity => "velocity_factor",
            Knob::Damping => "damping",
            Knob::FlatJointElements => "elements",
            Knob::Resolution => "particle_scale",
        }
    }
}

/// The value of every knob in one run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct KnobValues {
    /// Time-step safety factor, in (0, 1].
    pub time_step_safety: f64,
    /// Loading velocity / the paper's loading velocity (> 0).
    pub velocity_factor: f64,
    /// Local damping α of the loading stage, in [0, 1).
    pub damping: f64,
    /// Flat-joint elements N_r, in 1..=[`MAX_ELEMENTS`] (8).
    pub elements: usize,
    /// Particle size factor, as the specimen factory reads it (the study's example: the paste
    /// median over `mesodem_packing::presets::PASTE_MEDIAN`).
    pub particle_scale: f64,
}

impl KnobValues {
    /// The defaults before this study: safety 0.8, the paper's velocity, α = 0.1 (Table 4),
    /// N_r = 2 (PFC2D), the paper's paste median.
    pub const PAPER: KnobValues = KnobValues {
        time_step_safety: 0.8,
        velocity_factor: 1.0,
        damping: 0.1,
        elements: 2,
        particle_scale: 1.0,
    };

    /// The value of `knob` (N_r as a float).
    #[must_use]
    pub fn value(&self, knob: Knob) -> f64 {
        match knob {
            Knob::TimeStepSafety => self.time_step_safety,
            Knob::LoadingVelocity => self.velocity_factor,
            Knob::Damping => self.damping,
            Knob::FlatJointElements => self.elements as f64,
            Knob::Resolution => self.particle_scale,
        }
    }

    /// The same setting with `knob` at `value` (N_r rounded to the nearest integer).
    #[must_use]
    pub fn with(mut self, knob: Knob, value: f64) -> Self {
        match knob {
            Knob::TimeStepSafety => self.time_step_safety = value,
            Knob::LoadingVelocity => self.velocity_factor = value,
            Knob::Damping => self.damping = value,
            Knob::FlatJointElements => self.elements = value.round().max(0.0) as usize,
            Knob::Resolution => self.particle_scale = value,
        }
        self
    }

    /// Checks the knobs the protocols do not check themselves: the velocity factor and the
    /// particle scale positive and finite, N_r in 1..=8.
    pub fn validate(&self) -> Result<(), ProtocolError> {
        positive("setting.velocity_factor", self.velocity_factor)?;
        positive("setting.particle_scale", self.particle_scale)?;
        in_closed(
            "setting.elements",
            self.elements as f64,
            1.0,
            MAX_ELEMENTS as f64,
        )?;
        Ok(())
    }
}
