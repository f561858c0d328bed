//! Checkpoint and restart of a protocol run.
//!
//! With [`RunConfig::checkpoint`](crate::RunConfig::checkpoint) set, a run writes a
//! checkpoint every `every_steps` steps of each stage (flexure seating cycles, loading steps):
//! the complete scene state ([`mesodem_scene::SceneState`]: particles, contact states and
//! candidate pairs in storage order, walls, ledger, cracks, neighbour-list bookkeeping, time
//! step, time, step count) and the measurement so far ([`LoadingProgress`]: curve, samples, peak,
//! break counts, loop counter). With `resume = true` a run that finds the file continues from
//! it, and its result is **bitwise** the result of the uninterrupted run (any thread count).
//!
//! ## File layout
//!
//! | bytes | content |
//! |---|---|
//! | 0–7 | signature [`CHECKPOINT_MAGIC`] |
//! | 8–11 | layout version [`CHECKPOINT_FORMAT`], u32 little-endian |
//! | 12–19 | payload length, u64 little-endian |
//! | 20–27 | FNV-1a 64 checksum of the payload, u64 little-endian |
//! | 28– | payload: the [`Checkpoint`] in postcard (serde; f64 verbatim, integers as varints) |
//!
//! Format 1 (mesodem 0.1) held a bincode payload; it is refused with
//! [`CheckpointError::Format`] (start the run again). Format 2 held a compression sample
//! without the median lateral strain; it is read, each sample through its layout-2 form
//! ([`crate::SavedSample`]: the median taken as the mean), so a run resumes from it.
//! A compression run resumed from a format-2 checkpoint is the uninterrupted run's curve and
//! measurements bitwise; its samples before the checkpoint carry the mean as their median.
//! A format-2 checkpoint of a compression under the lateral-strain servo is refused with
//! [`CheckpointError::Superseded`]: that servo read the side gauges' mean, the present one
//! reads their median (and kicks at a running crack), so the resumed run would be neither
//! uninterrupted run. (Such a file's fingerprint differs as well, since the servo settings
//! gained `crack_arrest` after layout 2, but the refusal does not rest on that.)
//!
//! Files are written to a temporary name and renamed ([`mesodem_core::write_atomic`]), so a
//! run killed while writing leaves the previous checkpoint intact. Reading checks the
//! signature, version, length and checksum, decodes with a size limit, and then the run
//! checks that the checkpoint is its own (protocol and a fingerprint of the specimen and the
//! configuration) and consistent with the scene; every failure is a typed
//! [`CheckpointError`], never a panic.
//!
//! The fingerprint covers the protocol, the specimen (particles, contacts, outline), the
//! contact laws (the specimen's law and the rig's wall law, their parameters as serialised)
//! and the configuration except `run.checkpoint` and `run.threads` (results do not depend on
//! the thread count). A checkpoint written under other strengths, stiffnesses or friction is
//! refused as [`CheckpointError::OtherRun`].
//!
//! This module is the file format; the run harness that fingerprints a run, loads, checks,
//! restores and writes its checkpoints is `harness.rs`.

use std::path::{Path, PathBuf};

use mesodem_contact::ContactLaw;
use mesodem_core::checks::at_least;
use mesodem_core::{ParticleId, Vec2};
use mesodem_scene::{Grips, SceneStateOf, WallSet};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

pub use crate::checkpoint_error::CheckpointError;
use crate::checkpoint_layouts::SavedSample;
use crate::measurements::ForceSegment;
use crate::strain_gauge::Gauge;
use crate::{
    BiaxialSample, BrazilianSample, BreakCounts, CompressionSample, Confinement, CurvePoint,
    FlexureSample, Peak, ProtocolError, Seating, TensionSample,
};

/// A contact law whose runs can be checkpointed: the law serialises (it is part of the run's
/// fingerprint) and so does its per-contact state, which also reads back (the saved contact
/// store). Every law with those serde impls is one (blanket impl); the protocols' run
/// functions, and the sweeps over them, ask for it.
pub trait SavableLaw: ContactLaw<State: Serialize + DeserializeOwned> + Serialize {}

impl<L> SavableLaw for L where L: ContactLaw<State: Serialize + DeserializeOwned> + Serialize {}

/// Version of the checkpoint layout written by this crate (2: a postcard payload, and the
/// scene state gained the scene's storage order; version-1 bincode files are refused; 3: the
/// compression sample gained the side gauges' median lateral strain; version-2 files are
/// read, [`crate::SavedSample`]).
pub const CHECKPOINT_FORMAT: u32 = 3;
/// The older layout this crate still reads (module docs).
pub const CHECKPOINT_FORMAT_2: u32 = 2;
/// First eight bytes of every checkpoint file.
pub const CHECKPOINT_MAGIC: [u8; 8] = *b"MESODEMC";
/// Bytes of a [`frame`]'s header (signature, format, length, checksum).
pub const FRAME_HEADER: usize = 28;
const HEADER: usize = FRAME_HEADER;

/// Where and how often a run writes checkpoints (the `[run.checkpoint]` table of a config).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckpointConfig {
    /// The checkpoint file (overwritten at each checkpoint).
    pub path: PathBuf,
    /// A checkpoint every this many steps of each stage (≥ 1).
    pub every_steps: u64,
    /// Continue from `path` when it exists (default `false`: start afresh and overwrite it).
    /// A missing file starts afresh; a file of another run or a corrupt one is an error.
    #[serde(default)]
    pub resume: bool,
    /// Also a checkpoint whenever this many seconds of wall time have passed since the last
    /// one (≥ 1; default `None`: by steps alone). The clock decides only *when* a checkpoint
    /// is written, never what it holds, so a resumed run is still bitwise the uninterrupted
    /// one. With `every_steps` set very large, checkpoints come by wall time alone (a large
    /// specimen's checkpoint is tens of MB: every few seconds would be waste).
    #[serde(default)]
    pub every_seconds: Option<u64>,
}

/// When the next checkpoint of a stage is due: at every `every_steps`-th step, or once
/// `every_seconds` of wall time have passed since the last checkpoint (or the stage's start).
#[derive(Debug, Clone)]
pub(crate) struct Cadence {
    every_steps: u64,
    every_seconds: Option<u64>,
    last: std::time::Instant,
}

impl Cadence {
    /// The cadence of `config`, its clock started now.
    pub(crate) fn of(config: &CheckpointConfig) -> Self {
        Self {
            every_steps: config.every_steps.max(1),
            every_seconds: config.every_seconds,
            last: std::time::Instant::now(),
        }
    }

    /// Whether a checkpoint is due after step `k` (its clock restarts when it is).
    pub(crate) fn due(&mut self, k: u64) -> bool {
        let by_time = || {
            self.every_seconds
                .is_some_and(|s| self.last.elapsed().as_secs() >= s)
        };
        let due = k.is_multiple_of(self.every_steps) || by_time();
        if due {
            self.last = std::time::Instant::now();
        }
        due
    }
}

impl CheckpointConfig {
    /// Checks every field; the error names the field and its range.
    pub fn validate(&self) -> Result<(), ProtocolError> {
        at_least("run.checkpoint.every_steps", self.every_steps as f64, 1.0)?;
        if let Some(seconds) = self.every_seconds {
            at_least("run.checkpoint.every_seconds", seconds as f64, 1.0)?;
        }
        if self.path.as_os_str().is_empty() {
            return Err(ProtocolError::EmptyPath {
                field: "run.checkpoint.path",
            });
        }
        Ok(())
    }
}

/// The measurement of the loading stage so far: what the loading loop needs to continue.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoadingProgress<X> {
    /// Loading steps completed (the loop counter).
    pub steps: u64,
    /// Scene step count at the start of loading.
    pub start_step: u64,
    /// Scene time at the start of loading (s).
    pub start_time: f64,
    /// Cracks in the scene before loading.
    pub start_cracks: u64,
    /// Cracks already counted into `counts`.
    pub counted_cracks: u64,
    /// Broken elements by mode at the last sample.
    pub counts: BreakCounts,
    /// Curve so far.
    pub curve: Vec<CurvePoint>,
    /// Protocol-specific samples so far, one per curve point.
    pub samples: Vec<X>,
    /// Peak so far.
    pub peak: Option<Peak>,
    /// Force network at the peak so far.
    pub network_at_peak: Vec<ForceSegment>,
}

/// A checkpoint: which run wrote it, the scene state `St`, the protocol's stage `U` and the
/// loading progress (`None` before loading).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint<St, X, U> {
    /// `"compression"`, `"tension"`, `"flexure"`, `"brazilian"` or `"biaxial"`.
    pub protocol: String,
    /// Fingerprint of the specimen and the configuration (see the module docs).
    pub fingerprint: u64,
    /// The scene state.
    pub scene: St,
    /// The protocol's stage (flexure: seating or loading; `()` otherwise).
    pub stage: U,
    /// The loading progress, `None` while seating.
    pub progress: Option<LoadingProgress<X>>,
}

/// The same layout as [`Checkpoint`], borrowed, for writing without copies.
#[derive(Serialize)]
pub(crate) struct CheckpointRef<'a, St, X, U> {
    pub protocol: &'a str,
    pub fingerprint: u64,
    pub scene: &'a St,
    pub stage: &'a U,
    pub progress: Option<&'a LoadingProgress<X>>,
}

/// A deflection gauge as saved in a flexure checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GaugeState {
    /// Members, by increasing id.
    pub members: Vec<ParticleId>,
    /// Their reference positions (m).
    pub reference: Vec<Vec2>,
}

impl GaugeState {
    pub(crate) fn of(g: &Gauge) -> Self {
        Self {
            members: g.members.clone(),
            reference: g.reference.clone(),
        }
    }

    /// The gauge, after checking its ids against `count` particles.
    pub(crate) fn gauge(self, name: &'static str, count: usize) -> Result<Gauge, CheckpointError> {
        let bad = |value: u64, limit: u64| CheckpointError::Inconsistent {
            what: "gauge member count or id",
            value,
            limit,
        };
        if self.members.is_empty() || self.members.len() != self.reference.len() {
            return Err(bad(self.members.len() as u64, self.reference.len() as u64));
        }
        if let Some(id) = self.members.iter().find(|id| id.index() >= count) {
            return Err(bad(u64::from(id.0), count as u64));
        }
        if !self.reference.iter().all(|x| x.is_finite()) {
            return Err(bad(u64::MAX, 0));
        }
        Ok(Gauge {
            name,
            members: self.members,
            reference: self.reference,
        })
    }
}

/// Where a flexure run stood.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum FlexureStage {
    /// Seating under gravity, after this many cycles.
    Seating {
        /// Cycles run.
        cycles: u64,
    },
    /// Loading, after seating.
    Loading {
        /// The seating stage's figures.
        seating: Seating,
        /// The mid-span, left-support and right-support gauges.
        gauges: [GaugeState; 3],
    },
}

/// Checkpoint of [`run_compression`](crate::run_compression) with laws `L`, `WL`.
pub type CompressionCheckpoint<L, WL> =
    Checkpoint<SceneStateOf<L, WallSet<WL>, ()>, CompressionSample, ()>;
/// Checkpoint of [`run_brazilian`](crate::run_brazilian) with laws `L`, `WL`.
pub type BrazilianCheckpoint<L, WL> =
    Checkpoint<SceneStateOf<L, WallSet<WL>, ()>, BrazilianSample, ()>;
/// Checkpoint of [`run_biaxial`](crate::run_biaxial) with laws `L`, `WL`: the loading stage
/// with the confinement's figures.
pub type BiaxialCheckpoint<L, WL> =
    Checkpoint<SceneStateOf<L, WallSet<WL>, ()>, BiaxialSample, Confinement>;
/// Checkpoint of [`run_tension`](crate::run_tension) with law `L`.
pub type TensionCheckpoint<L> = Checkpoint<SceneStateOf<L, (), Grips>, TensionSample, ()>;
/// Checkpoint of [`run_flexure`](crate::run_flexure) with laws `L`, `WL`.
pub type FlexureCheckpoint<L, WL> =
    Checkpoint<SceneStateOf<L, WallSet<WL>, ()>, FlexureSample, FlexureStage>;

/// FNV-1a 64-bit hash (the checkpoint checksum and fingerprint).
#[must_use]
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// A framed file: 8-byte signature `magic`, format number (u32 LE), payload length (u64 LE),
/// its [`fnv1a64`] checksum (u64 LE), then the payload. The layout of checkpoints and of the
/// calibration's ledger entries.
#[must_use]
pub fn frame(magic: [u8; 8], format: u32, payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(FRAME_HEADER + payload.len());
    out.extend_from_slice(&magic);
    out.extend_from_slice(&format.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&fnv1a64(payload).to_le_bytes());
    out.extend_from_slice(payload);
    out
}

pub(crate) fn encode<T: Serialize>(body: &T) -> Result<Vec<u8>, CheckpointError> {
    let payload = postcard::to_stdvec(body).map_err(|e| CheckpointError::Decode {
        message: e.to_string(),
    })?;
    Ok(frame(CHECKPOINT_MAGIC, CHECKPOINT_FORMAT, &payload))
}

fn word<const N: usize>(bytes: &[u8], at: usize) -> [u8; N] {
    let mut w = [0u8; N];
    w.copy_from_slice(&bytes[at..at + N]);
    w
}

impl<X> LoadingProgress<X> {
    /// The same progress with each sample mapped by `f` (a layout-2 checkpoint's samples into
    /// the present layout).
    fn map_samples<Y>(self, f: impl FnMut(X) -> Y) -> LoadingProgress<Y> {
        LoadingProgress {
            steps: self.steps,
            start_step: self.start_step,
            start_time: self.start_time,
            start_cracks: self.start_cracks,
            counted_cracks: self.counted_cracks,
            counts: self.counts,
            curve: self.curve,
            samples: self.samples.into_iter().map(f).collect(),
            peak: self.peak,
            network_at_peak: self.network_at_peak,
        }
    }
}

/// The layout version in the header of checkpoint `bytes` (`None` when too short to hold one).
pub(crate) fn layout_of(bytes: &[u8]) -> Option<u32> {
    (bytes.len() >= HEADER).then(|| u32::from_le_bytes(word(bytes, 8)))
}

/// The payload decoded as `T`, trailing bytes refused.
fn decode<T: DeserializeOwned>(payload: &[u8]) -> Result<T, CheckpointError> {
    match postcard::take_from_bytes(payload) {
        Ok((body, [])) => Ok(body),
        Ok((_, rest)) => Err(CheckpointError::Decode {
            message: format!("{} trailing bytes after the checkpoint", rest.len()),
        }),
        Err(e) => Err(CheckpointError::Decode {
            message: e.to_string(),
        }),
    }
}

impl<St, X, U> Checkpoint<St, X, U>
where
    St: Serialize + DeserializeOwned,
    X: SavedSample,
    U: Serialize + DeserializeOwned,
{
    /// The checkpoint as file bytes (header and payload, see the module docs).
    pub fn to_bytes(&self) -> Result<Vec<u8>, CheckpointError> {
        encode(self)
    }

    /// Reads checkpoint bytes: signature, version, length and checksum, then the payload
    /// (decoded with a size limit, trailing bytes refused). Never panics.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, CheckpointError> {
        if bytes.len() < 8 || bytes[..8] != CHECKPOINT_MAGIC {
            return Err(CheckpointError::NotACheckpoint);
        }
        if bytes.len() < HEADER {
            return Err(CheckpointError::Length {
                len: bytes.len() as u64,
                expected: HEADER as u64,
            });
        }
        let format = u32::from_le_bytes(word(bytes, 8));
        if format != CHECKPOINT_FORMAT && format != CHECKPOINT_FORMAT_2 {
            return Err(CheckpointError::Format {
                found: format,
                supported: CHECKPOINT_FORMAT,
            });
        }
        let expected = u64::from_le_bytes(word(bytes, 12));
        let payload = &bytes[HEADER..];
        if payload.len() as u64 != expected {
            return Err(CheckpointError::Length {
                len: bytes.len() as u64,
                expected: expected.saturating_add(HEADER as u64),
            });
        }
        let sum = u64::from_le_bytes(word(bytes, 20));
        let found = fnv1a64(payload);
        if found != sum {
            return Err(CheckpointError::Checksum {
                found,
                expected: sum,
            });
        }
        if format == CHECKPOINT_FORMAT {
            return decode(payload);
        }
        let old: Checkpoint<St, X::Format2, U> = decode(payload)?;
        Ok(Self {
            protocol: old.protocol,
            fingerprint: old.fingerprint,
            scene: old.scene,
            stage: old.stage,
            progress: old.progress.map(|p| p.map_samples(X::from_format2)),
        })
    }

    /// Reads a checkpoint file.
    pub fn read(path: &Path) -> Result<Self, ProtocolError> {
        let bytes = std::fs::read(path).map_err(|e| ProtocolError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_bytes(&bytes).map_err(|source| ProtocolError::Checkpoint {
            path: path.display().to_string(),
            source,
        })
    }

    /// Writes the checkpoint atomically (temporary file, then rename).
    pub fn write(&self, path: &Path) -> Result<(), ProtocolError> {
        let bytes = self
            .to_bytes()
            .map_err(|source| ProtocolError::Checkpoint {
                path: path.display().to_string(),
                source,
            })?;
        write_file(path, &bytes)
    }
}

pub(crate) fn write_file(path: &Path, bytes: &[u8]) -> Result<(), ProtocolError> {
    mesodem_core::write_atomic(path, bytes).map_err(|e| ProtocolError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config(every_steps: u64, every_seconds: Option<u64>) -> CheckpointConfig {
        CheckpointConfig {
            path: PathBuf::from("x.ckpt"),
            every_steps,
            resume: false,
            every_seconds,
        }
    }

    /// By steps: exactly the multiples of `every_steps`. By wall time: not before the interval
    /// has passed, due once it has, and the clock restarts at each checkpoint.
    #[test]
    fn a_cadence_is_due_by_steps_or_by_wall_time() {
        let mut by_steps = Cadence::of(&config(3, None));
        let due: Vec<u64> = (1..=10).filter(|&k| by_steps.due(k)).collect();
        assert_eq!(due, [3, 6, 9]);
        let mut by_time = Cadence::of(&config(u64::MAX, Some(1)));
        assert!(!by_time.due(1), "not due before a second has passed");
        std::thread::sleep(std::time::Duration::from_millis(1050));
        assert!(by_time.due(2), "due once a second has passed");
        assert!(!by_time.due(3), "the clock restarted at the checkpoint");
        assert!(config(1, Some(0)).validate().is_err());
        assert!(config(1, Some(1)).validate().is_ok());
    }
}
