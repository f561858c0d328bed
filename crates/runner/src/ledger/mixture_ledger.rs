//! The ledger of one mixture: its stage entries, specimens and runs (the layout in the
//! module doc of `ledger`), the calibration's [`RunStore`] of a resumable pipeline.

use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use mesodem_calibration::{
    CalibrationError, Deform, DeformabilityCalibration, IndentationStage, LabOutcome, MakeLabRun,
    MakeRun, MixtureSpecimens, RunKey, RunOutcome, RunStore, Strengths, TestSpecimen,
};
use mesodem_protocols::{CheckpointConfig, Protocol};
use serde::Serialize;
use serde::de::DeserializeOwned;

use super::entries::{DeformedEntry, RunEntry, SpecimenEntry};
use super::entry_file::{read_entry, remove_if_present, write_entry};
use super::specimen_record::check_or_record;
use super::{CheckpointCadence, corrupt};
use crate::error::{Result, RunnerError};

/// The ledger of one mixture (module doc, layout).
#[derive(Debug, Clone)]
pub struct MixtureLedger {
    pub(super) dir: PathBuf,
    pub(super) cadence: CheckpointCadence,
    /// The stems of the run entries in `runs/` when this ledger was opened: the runs an
    /// earlier stretch had finished ([`RunStore::finished_before`]).
    pub(super) finished: Arc<HashSet<String>>,
}

impl MixtureLedger {
    /// The ledger of the folder `dir` (its `runs/` created), its runs checkpointed at
    /// `cadence`; the run entries already there are the ones finished before.
    pub(super) fn open(dir: PathBuf, cadence: CheckpointCadence) -> Result<Self> {
        let runs = dir.join("runs");
        super::create_dir(&runs)?;
        let entries =
            std::fs::read_dir(&runs).map_err(|e| RunnerError::input(runs.display(), e))?;
        let mut finished = HashSet::new();
        for e in entries {
            let name = e
                .map_err(|e| RunnerError::input(runs.display(), e))?
                .file_name();
            if let Some(stem) = name.to_str().and_then(|n| n.strip_suffix(".entry")) {
                finished.insert(stem.to_owned());
            }
        }
        Ok(Self {
            dir,
            cadence,
            finished: Arc::new(finished),
        })
    }

    /// The mixture's folder.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// The ledger of a sub-pipeline of this mixture (the coarse pipeline of a multi-fidelity
    /// run), in the folder `name` inside this one.
    pub fn sub(&self, name: &str) -> Result<MixtureLedger> {
        MixtureLedger::open(self.dir.join(name), self.cadence)
    }

    /// The value stored as `name`, or `compute`d and stored.
    pub fn cached<T, F>(&self, name: &str, compute: F) -> Result<T>
    where
        T: Serialize + DeserializeOwned,
        F: FnOnce() -> Result<T, CalibrationError>,
    {
        let path = self.dir.join(format!("{name}.entry"));
        if let Some(v) = read_entry(&path)? {
            return Ok(v);
        }
        let v = compute()?;
        write_entry(&path, &v)?;
        Ok(v)
    }

    /// The run `key`: its entry (of type `T`, checked by `validate`) when finished; otherwise
    /// made by `make` with a checkpoint beside the entry (written every
    /// [`CheckpointCadence`] and continued from when it exists), its entry written and its
    /// checkpoint removed when it ends.
    fn kept_run<T>(
        &self,
        key: &RunKey,
        validate: &dyn Fn(&T) -> std::result::Result<(), String>,
        make: &mut dyn FnMut(Option<CheckpointConfig>, bool) -> Result<T, CalibrationError>,
    ) -> Result<T>
    where
        T: Serialize + DeserializeOwned,
    {
        let stem = key.stem();
        let runs = self.dir.join("runs");
        let entry = runs.join(format!("{stem}.entry"));
        let checkpoint = runs.join(format!("{stem}.ckpt"));
        if let Some(e) = read_entry::<T>(&entry)? {
            validate(&e).map_err(|m| corrupt(&entry, m))?;
            // a kill between the entry and the removal leaves the checkpoint
            remove_if_present(&checkpoint)?;
            return Ok(e);
        }
        let ck = CheckpointConfig {
            path: checkpoint.clone(),
            every_steps: self.cadence.every_steps,
            resume: true,
            every_seconds: self.cadence.every_seconds,
        };
        let o = make(Some(ck), checkpoint.exists())?;
        write_entry(&entry, &o)?;
        remove_if_present(&checkpoint)?;
        Ok(o)
    }

    /// File stem of the run of `protocol` at `s` ([`RunKey::stem`] of a run that is not
    /// biaxial).
    #[must_use]
    pub fn run_stem(protocol: Protocol, s: &Strengths) -> String {
        RunKey::new(protocol, s, 0.0).stem()
    }
}

/// The ledger as the calibration's store: its own failures reach the pipeline's caller as
/// [`CalibrationError::Store`], which [`RunnerError`]'s `From` takes back out.
impl RunStore for MixtureLedger {
    fn indentation(
        &self,
        compute: &mut dyn FnMut() -> Result<IndentationStage, CalibrationError>,
    ) -> Result<IndentationStage, CalibrationError> {
        self.cached("indentation", compute)
            .map_err(RunnerError::into_store_error)
    }

    fn specimen(
        &self,
        name: &str,
        make: &mut dyn FnMut() -> Result<TestSpecimen, CalibrationError>,
    ) -> Result<TestSpecimen, CalibrationError> {
        let path = self.dir.join(format!("{name}.entry"));
        let mut kept = || -> Result<TestSpecimen> {
            if let Some(e) = read_entry::<SpecimenEntry>(&path)? {
                let t = e.specimen(&path)?;
                check_or_record(&self.dir, name, &t.specimen)?;
                return Ok(t);
            }
            let t = make()?;
            check_or_record(&self.dir, name, &t.specimen)?;
            write_entry(&path, &SpecimenEntry::of(&t)?)?;
            Ok(t)
        };
        kept().map_err(RunnerError::into_store_error)
    }

    fn deformed(
        &self,
        specimens: &mut MixtureSpecimens,
        calibrate: &mut Deform<'_>,
    ) -> Result<DeformabilityCalibration, CalibrationError> {
        let path = self.dir.join("deformed.entry");
        let mut kept = || -> Result<DeformabilityCalibration> {
            let check = |s: &MixtureSpecimens| {
                check_or_record(&self.dir, "deformed beam", &s.beam.specimen)?;
                check_or_record(&self.dir, "deformed prism", &s.prism.specimen)
            };
            if let Some(e) = read_entry::<DeformedEntry>(&path)? {
                specimens.beam = e.beam.specimen(&path)?;
                specimens.prism = e.prism.specimen(&path)?;
                check(specimens)?;
                return Ok(e.calibration);
            }
            let calibration = calibrate(specimens)?;
            check(specimens)?;
            let entry = DeformedEntry {
                beam: SpecimenEntry::of(&specimens.beam)?,
                prism: SpecimenEntry::of(&specimens.prism)?,
                calibration,
            };
            write_entry(&path, &entry)?;
            Ok(entry.calibration)
        };
        kept().map_err(RunnerError::into_store_error)
    }

    /// From its entry when finished; otherwise made by `make` with a checkpoint beside the
    /// entry (written every [`CheckpointCadence`] and continued from when it exists), its
    /// entry written and its checkpoint removed when it ends.
    fn run(&self, key: &RunKey, make: &mut MakeRun<'_>) -> Result<RunOutcome, CalibrationError> {
        let validate = |e: &RunEntry| e.validate(key.protocol(), &key.strengths());
        self.kept_run(key, &validate, make)
            .map_err(RunnerError::into_store_error)
    }

    /// As [`RunStore::run`], the entry the outcome and its reading
    /// ([`LabOutcome::validate`]: a reading of the key's rig).
    fn lab_run(
        &self,
        key: &RunKey,
        make: &mut MakeLabRun<'_>,
    ) -> Result<LabOutcome, CalibrationError> {
        let rig = key.lab_rig().ok_or(CalibrationError::MissingInput {
            stage: "ledger",
            what: "the lab rig of a lab test's run key (RunKey::with_lab_rig)",
        })?;
        let validate = |e: &LabOutcome| e.validate(rig, &key.strengths());
        self.kept_run(key, &validate, make)
            .map_err(RunnerError::into_store_error)
    }

    /// Whether the run's entry was there when this ledger was opened.
    fn finished_before(&self, key: &RunKey) -> bool {
        self.finished.contains(&key.stem())
    }

    fn sub(&self, name: &str) -> Result<Box<dyn RunStore>, CalibrationError> {
        let sub = MixtureLedger::sub(self, name).map_err(RunnerError::into_store_error)?;
        Ok(Box::new(sub))
    }
}
