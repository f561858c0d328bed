//! The ledger: every finished stage and DEM run of a pipeline, written into the output
//! folder as it completes, so that a pipeline cut off (killed, out of time, power loss)
//! continues where it stopped and ends with the result of an uninterrupted one.
//!
//! ## What is kept, and why a resume is exact
//!
//! Every stage is deterministic: the same inputs give the same bits, whatever the thread
//! count (the scene's fixed summation order, docs/crates.md). So the ledger stores results, not a program
//! counter, and a resumed pipeline simply runs again and finds each finished piece on disk:
//!
//! - stage (a), the indentation stage (its values, inversion and family);
//! - each specimen as soon as its genesis ends (beam, then prism, in the packing crate's
//!   binary specimen format with its genesis record), and both specimens again after the
//!   deformability stage with that stage's result;
//! - every DEM run (flexure grid, root-finder evaluations, compression, tension) as soon as it
//!   ends: its record and what the VTK files need (final particles, force network, cracks).
//!   A run still going writes a protocol checkpoint (`mesodem_protocols::checkpoint`) next
//!   to its future entry every 10 min of wall time by default ([`CheckpointCadence`],
//!   [`LedgerFolder::with_cadence`]) and, resumed, continues from it bitwise; the checkpoint is
//!   removed once the run's entry is written.
//!
//! ## Carrying a ledger without its specimens
//!
//! The specimen entries are most of a ledger's size (a Paper-scale prism is megabytes); the
//! run entries, the stage entries and `specimens.json` are what a finished run cannot be
//! remade without. A ledger carried without its specimen entries regenerates the specimens
//! from their seeds on resume (genesis and the deformability stage are deterministic) and
//! checks each against its recorded fingerprint: a specimen that came out differently (another
//! build, another platform) is refused with [`LedgerError::SpecimenMismatch`], so no run entry
//! is ever paired with a specimen it was not made on.
//!
//! The root finders' state is the sequence of their evaluations (Brent's iteration is a
//! deterministic function of it), and each evaluation is a run entry, keyed by its protocol
//! and strengths: a resumed root finder replays its finished evaluations from the ledger, bit
//! for bit, and runs only the ones it had not finished.
//!
//! ## Refusals
//!
//! A resume checks `manifest.json` first: its [`LEDGER_FORMAT`] (another version is
//! [`LedgerError::Format`]), then the inputs it records (contact laws, mixtures, scale,
//! seeds, pipeline settings, in that order; any change is [`LedgerError::Changed`], naming the
//! part, the first field that differs and both values). Every entry is read behind a signed,
//! versioned, checksummed header and validated (specimens by the packing crate's loaders,
//! genesis record included; run entries, the runs' [`RunOutcome`]s, by
//! [`RunOutcome::validate`]); a damaged one is [`LedgerError::Corrupt`], never a panic.
//!
//! [`RunOutcome`]: crate::RunOutcome
//! [`RunOutcome::validate`]: crate::RunOutcome::validate
//!
//! ## Layout of `<out>/resume/`
//!
//! | file | content |
//! |---|---|
//! | `manifest.json` | format, crate version, the inputs (JSON) |
//! | `m<k>_<slug>/indentation.entry` | stage (a) of mixture k |
//! | `m<k>_<slug>/beam.entry`, `prism.entry` | specimens after genesis |
//! | `m<k>_<slug>/deformed.entry` | both specimens after the deformability stage, and its result |
//! | `m<k>_<slug>/specimens.json` | the fingerprint of each specimen above ([`specimen_fingerprint`]) |
//! | `m<k>_<slug>/coarse/` | the same layout for the coarse pipeline of a multi-fidelity run |
//! | `m<k>_<slug>/runs/<protocol>-<key>.entry` | a finished run (key: FNV-1a of protocol and strengths) |
//! | `m<k>_<slug>/runs/<protocol>-<key>.ckpt` | the checkpoint of a run in progress |
//!
//! An entry file is the 8-byte signature [`ENTRY_MAGIC`], the format (u32 LE), the payload
//! length (u64 LE), its FNV-1a 64 checksum (u64 LE) and the payload in postcard (f64 kept
//! verbatim, so a value read back is the value written). Files are written atomically and
//! durably ([`mesodem_core::write_atomic`]).
//!
//! The module is split by job: `manifest` (the inputs a resume must match),
//! `entry_file` (the framed entry files and the temporaries of killed writers), `entries`
//! (what a specimen and a run entry hold) and `mixture_ledger` (one mixture's folder).

use std::path::{Path, PathBuf};

use crate::error::{Result, RunnerError};
use mesodem_calibration::MixturePreset;
use mesodem_calibration::PipelineConfig;

mod entries;
mod entry_file;
mod layout;
mod manifest;
mod mixture_ledger;
pub(crate) mod refusal;
mod specimen_record;

pub use entries::{DeformedEntry, RunEntry, SpecimenEntry};
pub use entry_file::{checkpoint_files, decode_entry};
pub(crate) use layout::HEADER;
pub use layout::{ENTRY_MAGIC, LEDGER_FORMAT, MANIFEST, RESUME_DIR};
pub use manifest::{InputPart, Manifest, check_manifest};
pub use mixture_ledger::MixtureLedger;
pub use refusal::LedgerError;
pub use specimen_record::{SPECIMEN_RECORD, specimen_fingerprint};

use entry_file::remove_temporaries;

/// How often a run in progress writes its checkpoint into the ledger (each stage of a run:
/// flexure seating cycles, loading steps). The default is every
/// [`CHECKPOINT_SECONDS`] of wall time and never by step count: a Paper-scale prism's
/// checkpoint is about 23 MB, and 2,000 of its steps take seconds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CheckpointCadence {
    /// A checkpoint every this many steps (`u64::MAX`: by wall time alone).
    pub every_steps: u64,
    /// A checkpoint whenever this many seconds have passed since the last (`None`: by steps
    /// alone).
    pub every_seconds: Option<u64>,
}

/// Wall time between two checkpoints of a run in progress by default (10 min).
pub const CHECKPOINT_SECONDS: u64 = 600;

impl Default for CheckpointCadence {
    fn default() -> Self {
        Self {
            every_steps: u64::MAX,
            every_seconds: Some(CHECKPOINT_SECONDS),
        }
    }
}

/// Start afresh or continue.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ResumeMode {
    /// A new run: an old ledger in the folder is removed first.
    Fresh,
    /// Continue the run whose ledger is in the folder (refused if the inputs changed).
    Continue,
}

pub(crate) fn corrupt(path: &Path, message: impl Into<String>) -> RunnerError {
    RunnerError::Ledger(LedgerError::Corrupt {
        path: path.display().to_string(),
        message: message.into(),
    })
}

pub(crate) fn create_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| RunnerError::output(dir, e))
}

/// The ledger of a pipeline: `<out>/resume/` with its manifest checked or written.
#[derive(Debug, Clone)]
pub struct LedgerFolder {
    root: PathBuf,
    cadence: CheckpointCadence,
}

impl LedgerFolder {
    /// Opens the ledger of `out` for `presets` and `config`. [`ResumeMode::Fresh`] removes an
    /// old ledger and writes a new manifest; [`ResumeMode::Continue`] requires a manifest of
    /// [`LEDGER_FORMAT`] whose inputs equal these (module doc).
    pub fn open(
        out: &Path,
        presets: &[MixturePreset],
        config: &PipelineConfig,
        mode: ResumeMode,
    ) -> Result<Self> {
        let root = out.join(RESUME_DIR);
        let manifest_path = root.join(MANIFEST);
        let now = Manifest::of(presets, config);
        match mode {
            ResumeMode::Fresh => {
                if root.exists() {
                    std::fs::remove_dir_all(&root).map_err(|e| RunnerError::output(&root, e))?;
                }
                create_dir(&root)?;
                let text = serde_json::to_string_pretty(&now)
                    .map_err(|e| corrupt(&manifest_path, e.to_string()))?;
                mesodem_core::write_atomic(&manifest_path, text.as_bytes())
                    .map_err(|e| RunnerError::output(&manifest_path, e))?;
            }
            ResumeMode::Continue => {
                let text = match std::fs::read_to_string(&manifest_path) {
                    Ok(t) => t,
                    Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                        return Err(RunnerError::Ledger(LedgerError::NoLedger {
                            path: out.display().to_string(),
                        }));
                    }
                    Err(e) => {
                        return Err(RunnerError::input(manifest_path.display(), e));
                    }
                };
                check_manifest(&text, &now, &manifest_path)?;
                remove_temporaries(&root)?;
            }
        }
        Ok(Self {
            root,
            cadence: CheckpointCadence::default(),
        })
    }

    /// This folder with the runs of its mixtures checkpointed at `cadence` (default every
    /// [`CHECKPOINT_SECONDS`] of wall time).
    #[must_use]
    pub fn with_cadence(self, cadence: CheckpointCadence) -> Self {
        Self { cadence, ..self }
    }

    /// The ledger of mixture `index` (its folder created), its runs checkpointed at the
    /// folder's [`CheckpointCadence`] ([`LedgerFolder::with_cadence`]).
    pub fn mixture(&self, index: usize, preset: &MixturePreset) -> Result<MixtureLedger> {
        MixtureLedger::open(
            self.root.join(format!("m{index}_{}", preset.slug())),
            self.cadence,
        )
    }

    /// The ledger folder.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.root
    }
}
