//! The ledger of one mixture: its stage entries, specimens and runs (the layout in the
//! module doc of `resume`).

use std::path::{Path, PathBuf};

use mesodem_protocols::CheckpointConfig;
use serde::Serialize;
use serde::de::DeserializeOwned;

use super::entries::{DeformedEntry, RunEntry, SpecimenEntry};
use super::entry_file::{read_entry, remove_if_present, write_entry};
use super::specimen_record::check_or_record;
use super::{CheckpointCadence, corrupt};
use crate::deformability_stage::DeformabilityCalibration;
use crate::error::Result;
use crate::indentation_stage::IndentationStage;
use crate::protocol_settings::ProtocolSettings;
use crate::run_key::RunKey;
use crate::run_record::RunOutcome;
use crate::run_store::RunStore;
use crate::specimens::TestSpecimen;
use crate::strengths::Strengths;
use mesodem_protocols::Protocol;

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
        F: FnOnce() -> Result<T>,
    {
        let path = self.dir.join(format!("{name}.entry"));
        if let Some(v) = read_entry(&path)? {
            return Ok(v);
        }
        let v = compute()?;
        write_entry(&path, &v)?;
        Ok(v)
    }

    /// The specimen stored as `name`, or `make`d and stored.
    pub fn specimen<F>(&self, name: &str, make: F) -> Result<TestSpecimen>
    where
        F: FnOnce() -> Result<TestSpecimen>,
    {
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

    /// Both specimens and the deformability result stored as `deformed`, or `calibrate`d
    /// (which changes `beam` and `prism` in place) and stored.
    pub fn deformed<F>(
        &self,
        beam: &mut TestSpecimen,
        prism: &mut TestSpecimen,
        calibrate: F,
    ) -> Result<DeformabilityCalibration>
    where
        F: FnOnce(&mut TestSpecimen, &mut TestSpecimen) -> Result<DeformabilityCalibration>,
    {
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

    /// File stem of the run of `protocol` at `s` ([`RunKey::stem`] of a run that is not
    /// biaxial).
    #[must_use]
    pub fn run_stem(protocol: Protocol, s: &Strengths) -> String {
        RunKey::new(protocol, s, 0.0).stem()
    }
}

impl RunStore for MixtureLedger {
    fn indentation(
        &self,
        compute: &mut dyn FnMut() -> Result<IndentationStage>,
    ) -> Result<IndentationStage> {
        self.cached("indentation", compute)
    }

    fn specimen(
        &self,
        name: &str,
        make: &mut dyn FnMut() -> Result<TestSpecimen>,
    ) -> Result<TestSpecimen> {
        MixtureLedger::specimen(self, name, make)
    }

    fn deformed(
        &self,
        beam: &mut TestSpecimen,
        prism: &mut TestSpecimen,
        calibrate: &mut dyn FnMut(
            &mut TestSpecimen,
            &mut TestSpecimen,
        ) -> Result<DeformabilityCalibration>,
    ) -> Result<DeformabilityCalibration> {
        MixtureLedger::deformed(self, beam, prism, calibrate)
    }

    /// From its entry when finished; otherwise made by `make` with `settings` given
    /// checkpoints beside the entry, its entry written and its checkpoint removed when it
    /// ends.
    fn run(
        &self,
        key: &RunKey,
        settings: &ProtocolSettings,
        make: &mut dyn FnMut(&ProtocolSettings, bool) -> Result<RunOutcome>,
    ) -> Result<RunOutcome> {
        let stem = key.stem();
        let protocol = key.protocol();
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

    fn sub(&self, name: &str) -> Result<Box<dyn RunStore>> {
        Ok(Box::new(MixtureLedger::sub(self, name)?))
    }
}
