//! What the ledger keeps of a specimen and of a finished run, and how each is checked when
//! read back.

use std::path::Path;

use mesodem_packing::GeneratedSpecimen;
use serde::{Deserialize, Serialize};

use super::corrupt;
use crate::error::Result;
use mesodem_calibration::DeformabilityCalibration;
use mesodem_calibration::RunOutcome;
use mesodem_calibration::SkeletonPruning;
use mesodem_calibration::TestSpecimen;

/// A specimen as the ledger keeps it: the packing crate's binary specimen file (loaded through
/// its validating reader, genesis record included) and how it was made.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SpecimenEntry {
    /// `mesodem_packing::Specimen::to_binary_bytes`.
    pub specimen: Vec<u8>,
    /// The skeleton reduction.
    pub skeleton: SkeletonPruning,
    /// Genesis wall time (s).
    pub genesis_seconds: f64,
    /// Seed of the genesis that succeeded.
    pub seed: u64,
    /// Genesis attempts.
    pub attempts: u32,
}

impl SpecimenEntry {
    /// The entry of `t`.
    pub fn of(t: &TestSpecimen) -> Result<Self> {
        Ok(Self {
            specimen: t.specimen.to_binary_bytes()?,
            skeleton: t.skeleton,
            genesis_seconds: t.genesis_seconds,
            seed: t.seed,
            attempts: t.attempts,
        })
    }

    /// The specimen back, validated.
    pub fn specimen(&self, path: &Path) -> Result<TestSpecimen> {
        let specimen = GeneratedSpecimen::from_binary_bytes(&self.specimen)
            .map_err(|e| corrupt(path, e.to_string()))?;
        if self.skeleton.particles_kept != specimen.particles.len()
            || !(self.genesis_seconds.is_finite() && self.genesis_seconds >= 0.0)
            || self.attempts == 0
        {
            return Err(corrupt(
                path,
                format!(
                    "skeleton of {} particles for a specimen of {}, genesis {} s, {} attempts",
                    self.skeleton.particles_kept,
                    specimen.particles.len(),
                    self.genesis_seconds,
                    self.attempts
                ),
            ));
        }
        Ok(TestSpecimen {
            specimen,
            skeleton: self.skeleton,
            genesis_seconds: self.genesis_seconds,
            seed: self.seed,
            attempts: self.attempts,
        })
    }
}

/// Both specimens after the deformability stage, and its result.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct DeformedEntry {
    /// The beam.
    pub beam: SpecimenEntry,
    /// The prism.
    pub prism: SpecimenEntry,
    /// The stage's result.
    pub calibration: DeformabilityCalibration,
}

/// A finished run as the ledger keeps it: the [`RunOutcome`] itself (checked when read back
/// by [`RunOutcome::validate`]). Its recording, if it was watched, is not part of it: a run
/// taken from the ledger has its series replayed.
pub type RunEntry = RunOutcome;
