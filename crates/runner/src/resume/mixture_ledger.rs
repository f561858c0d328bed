//! The ledger of one mixture: its stage entries, specimens and runs (the layout in the
//! module doc of `resume`), the calibration's [`RunStore`] of a resumable pipeline.

use std::path::{Path, PathBuf};

use mesodem_calibration::{
    CalibrationError, DeformabilityCalibration, IndentationStage, ProtocolSettings, RunKey,
    RunOutcome, RunStore, Strengths, TestSpecimen,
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
}

impl MixtureLedger {
    /// The mixture's folder.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// The ledger of a sub-pipeline of this mixture (the coarse pipeline of a multi-fidelity
    /// run), in the folder `name` inside this one.
    pub fn sub(&self, name: &str) -> Result<MixtureLedger> {
        let dir = self.dir.join(name);
        super::create_dir(&dir.join("runs"))?;
        Ok(MixtureLedger {
            dir,
            cadence: self.cadence,
        })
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

    /// File stem of the run of `protocol` at `s` ([`RunKey::stem`] of a run that is not
    /// biaxial).
    #[must_use]
    pub fn run_stem(protocol: Protocol, s: &Strengths) -> String {
        RunKey::new(protocol, s, 0.0).stem()
    }

    /// [`RunStore::specimen`] with the ledger's own errors.
    fn specimen_entry(
        &self,
        name: &str,
        make: &mut dyn FnMut() -> Result<TestSpecimen, CalibrationError>,
    ) -> Result<TestSpecimen> {
        let path = self.dir.join(format!("{name}.entry"));
        if let Some(e) = read_entry::<SpecimenEntry>(&path)? {
            let t = e.specimen(&path)?;
            check_or_record(&self.dir, name, &t.specimen)?;
            return Ok(t);
        }
        let t = make()?;
        check_or_record(&self.dir, name, &t.specimen)?;
        write_entry(&path, &SpecimenEntry::of(&t)?)?;
        Ok(t)
    }

    /// [`RunStore::deformed`] with the ledger's own errors.
    fn deformed_entry(
        &self,
        beam: &mut TestSpecimen,
        prism: &mut TestSpecimen,
        calibrate: &mut dyn FnMut(
            &mut TestSpecimen,
            &mut TestSpecimen,
        ) -> Result<DeformabilityCalibration, CalibrationError>,
    ) -> Result<DeformabilityCalibration> {
        let path = self.dir.join("deformed.entry");
        let check = |beam: &TestSpecimen, prism: &TestSpecimen| {
            check_or_record(&self.dir, "deformed beam", &beam.specimen)?;
            check_or_record(&self.dir, "deformed prism", &prism.specimen)
        };
        if let Some(e) = read_entry::<DeformedEntry>(&path)? {
            *beam = e.beam.specimen(&path)?;
            *prism = e.prism.specimen(&path)?;
            check(beam, prism)?;
            return Ok(e.calibration);
        }
        let calibration = calibrate(beam, prism)?;
        check(beam, prism)?;
        let entry = DeformedEntry {
            beam: SpecimenEntry::of(beam)?,
            prism: SpecimenEntry::of(prism)?,
            calibration,
        };
        write_entry(&path, &entry)?;
        Ok(entry.calibration)
    }

    /// [`RunStore::run`] with the ledger's own errors: from its entry when finished;
    /// otherwise made by `make` with `settings` given checkpoints beside the entry, its entry
    /// written and its checkpoint removed when it ends.
    fn run_entry(
        &self,
        key: &RunKey,
        settings: &ProtocolSettings,
        make: &mut dyn FnMut(&ProtocolSettings, bool) -> Result<RunOutcome, CalibrationError>,
    ) -> Result<RunOutcome> {
        let (protocol, stem) = (key.protocol(), key.stem());
        let runs = self.dir.join("runs");
        let entry = runs.join(format!("{stem}.entry"));
        let checkpoint = runs.join(format!("{stem}.ckpt"));
        if let Some(e) = read_entry::<RunEntry>(&entry)? {
            e.validate(protocol, &key.strengths())
                .map_err(|m| corrupt(&entry, m))?;
            // a kill between the entry and the removal leaves the checkpoint
            remove_if_present(&checkpoint)?;
            return Ok(e);
        }
        let mut settings = settings.clone();
        let ck = Some(CheckpointConfig {
            path: checkpoint.clone(),
            every_steps: self.cadence.every_steps,
            resume: true,
            every_seconds: self.cadence.every_seconds,
        });
        match protocol {
            Protocol::Flexure => settings.flexure.run.checkpoint = ck,
            Protocol::Compression => settings.compression.run.checkpoint = ck,
            Protocol::Tension => settings.tension.run.checkpoint = ck,
            Protocol::Brazilian => settings.brazilian.run.checkpoint = ck,
            Protocol::Biaxial => settings.biaxial.run.checkpoint = ck,
        }
        let o = make(&settings, checkpoint.exists())?;
        write_entry(&entry, &o)?;
        remove_if_present(&checkpoint)?;
        Ok(o)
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
        self.specimen_entry(name, make)
            .map_err(RunnerError::into_store_error)
    }

    fn deformed(
        &self,
        beam: &mut TestSpecimen,
        prism: &mut TestSpecimen,
        calibrate: &mut dyn FnMut(
            &mut TestSpecimen,
            &mut TestSpecimen,
        ) -> Result<DeformabilityCalibration, CalibrationError>,
    ) -> Result<DeformabilityCalibration, CalibrationError> {
        self.deformed_entry(beam, prism, calibrate)
            .map_err(RunnerError::into_store_error)
    }

    fn run(
        &self,
        key: &RunKey,
        settings: &ProtocolSettings,
        make: &mut dyn FnMut(&ProtocolSettings, bool) -> Result<RunOutcome, CalibrationError>,
    ) -> Result<RunOutcome, CalibrationError> {
        self.run_entry(key, settings, make)
            .map_err(RunnerError::into_store_error)
    }

    fn sub(&self, name: &str) -> Result<Box<dyn RunStore>, CalibrationError> {
        let sub = MixtureLedger::sub(self, name).map_err(RunnerError::into_store_error)?;
        Ok(Box::new(sub))
    }
}
