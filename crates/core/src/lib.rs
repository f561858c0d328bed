#![doc = include_str!("../README.md")]

pub mod atomic_write;
pub mod checks;
#[cfg(feature = "test-support")]
pub mod child_test;
pub mod error;
#[cfg(feature = "proptest-support")]
pub mod fuzz;
pub mod ids;
pub mod invalid_value;
pub mod math;
pub mod particles;
pub mod phase;
pub mod unit_factor;

pub use atomic_write::{sync_folder, write_atomic, write_atomic_with};
pub use error::CoreError;
pub use ids::{ContactId, ParticleId, WallId};
pub use invalid_value::{Interval, InvalidValue};
pub use math::{Real, Vec2, cross, perp};
pub use particles::Particles;
pub use phase::Phase;

/// Default disk thickness in metres (PFC2D's unit-thickness disks).
pub const DEFAULT_THICKNESS: f64 = 1.0;
