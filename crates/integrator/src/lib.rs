#![doc = include_str!("../README.md")]

pub mod central_difference;
pub mod constraints;
pub mod energy_ledger;
pub mod error;
pub mod local_damping;
pub mod particle_chunk;
pub mod step_sums;
pub mod time_step;

pub use central_difference::{GuardParams, Integrator, IntegratorParams, half_step_back};
pub use constraints::{Constraints, Dof, DofSet, Reaction};
pub use energy_ledger::{EnergyLedger, StepEnergy, WorkSums, WorkTerm};
pub use error::IntegratorError;
pub use local_damping::{LocalDamping, damp_component, damp_vector};
pub use particle_chunk::{INTEGRATOR_CHUNK, PartialSums, ParticleChunk, ParticleChunks};
pub use step_sums::StepSums;
pub use time_step::{DofStiffness, TimeStepParams, stable_time_step};
