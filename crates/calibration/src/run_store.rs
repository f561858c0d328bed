//! Where a pipeline's finished pieces are kept: a [`RunStore`] handed to a pipeline (the
//! ledger of `mesodem-runner`, which keeps them in the output folder) gives back what
//! it holds and keeps what is made, so a pipeline cut off continues where it stopped and ends
//! with the result of an uninterrupted one. Every piece is a deterministic function of its
//! inputs, so a store keeps results, not a program counter: stage (a), each specimen after
//! genesis and after the deformability stage, and every DEM run under its [`RunKey`] (a lab
//! test's run on its own rig with its reading, [`RunStore::lab_run`]).
//!
//! The store's own failures (a damaged entry, a changed input, a file that cannot be written)
//! reach the pipeline's caller as [`CalibrationError::Store`], which carries the store's own
//! error type.
//!
//! [`CalibrationError::Store`]: crate::CalibrationError::Store

use mesodem_protocols::CheckpointConfig;

use crate::deformability_stage::DeformabilityCalibration;
use crate::error::Result;
use crate::indentation_stage::IndentationStage;
use crate::lab_runs::LabOutcome;
use crate::run_key::RunKey;
use crate::run_record::RunOutcome;
use crate::specimens::{MixtureSpecimens, TestSpecimen};

/// The deformability stage as a store calls it: both specimens of `MixtureSpecimens` changed
/// in place ([`RunStore::deformed`]).
pub type Deform<'a> = dyn FnMut(&mut MixtureSpecimens) -> Result<DeformabilityCalibration> + 'a;

/// A DEM run as a store calls it ([`RunStore::run`]): with the checkpoint the store gives it
/// (`None`: none), and whether that checkpoint exists to continue from.
pub type MakeRun<'a> = dyn FnMut(Option<CheckpointConfig>, bool) -> Result<RunOutcome> + 'a;

/// A lab test's run as a store calls it ([`RunStore::lab_run`]): as [`MakeRun`], with the
/// run's reading.
pub type MakeLabRun<'a> = dyn FnMut(Option<CheckpointConfig>, bool) -> Result<LabOutcome> + 'a;

/// Keeps the finished pieces of one mixture's pipeline (module doc). Called from the threads
/// of runs made in parallel.
pub trait RunStore: Sync {
    /// Stage (a): the stored result, or `compute`d and stored.
    fn indentation(
        &self,
        compute: &mut dyn FnMut() -> Result<IndentationStage>,
    ) -> Result<IndentationStage>;

    /// The specimen `name` (`"beam"`, `"prism"`) after its genesis: the stored one, or `make`d
    /// and stored.
    fn specimen(
        &self,
        name: &str,
        make: &mut dyn FnMut() -> Result<TestSpecimen>,
    ) -> Result<TestSpecimen>;

    /// Both specimens and the deformability stage's result: the stored ones, or `calibrate`d
    /// (which changes the specimens in place) and stored.
    fn deformed(
        &self,
        specimens: &mut MixtureSpecimens,
        calibrate: &mut Deform<'_>,
    ) -> Result<DeformabilityCalibration>;

    /// The run `key`: the stored outcome when it finished; otherwise `make`d (with a
    /// checkpoint the store may give it) and stored.
    fn run(&self, key: &RunKey, make: &mut MakeRun<'_>) -> Result<RunOutcome>;

    /// The lab test's run `key` (a key with a [`RunKey::lab_rig`]) with its reading: as
    /// [`Self::run`], the outcome and the reading kept together.
    fn lab_run(&self, key: &RunKey, make: &mut MakeLabRun<'_>) -> Result<LabOutcome>;
    /// Whether the run `key` had finished before this store was opened: an earlier stretch of
    /// a resumed pipeline made it, so its record's wall time is that stretch's and this one
    /// only reads it back ([`crate::MixtureSummary::from_ledger`]). A store that keeps
    /// nothing across processes answers `false` (the default).
    fn finished_before(&self, key: &RunKey) -> bool {
        let _ = key;
        false
    }

    /// The store of a sub-pipeline of this mixture (the coarse pipeline of a multi-fidelity
    /// run), named `name`.
    fn sub(&self, name: &str) -> Result<Box<dyn RunStore>>;
}
