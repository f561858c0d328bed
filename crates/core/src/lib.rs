#![doc = include_str!("../README.md")]

pub mod checks;
pub mod error;
pub mod ids;
pub mod math;
pub mod particles;
pub mod phase;

pub use error::CoreError;
pub use ids::{ContactId, ParticleId, WallId};
pub use math::{Real, Vec2, cross, perp};
pub use particles::Particles;
pub use phase::Phase;

/// Default disk thickness in metres (PFC2D's unit-thickness disks).
pub const DEFAULT_THICKNESS: f64 = 1.0;
