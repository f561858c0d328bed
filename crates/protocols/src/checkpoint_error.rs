//! Why a checkpoint cannot be used: the typed error of reading, checking and writing one
//! (module [`crate::checkpoint`] for the file layout).

use mesodem_scene::SceneError;

/// Why a checkpoint cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CheckpointError {
    /// The file does not start with [`CHECKPOINT_MAGIC`](crate::CHECKPOINT_MAGIC).
    #[error("not a mesodem checkpoint: the file does not start with the checkpoint signature")]
    NotACheckpoint,
    /// Written in another layout version.
    #[error(
        "checkpoint format {found} is not a supported format ({supported} or 2; format 1 was written by mesodem 0.1 with bincode; start the run again)"
    )]
    Format {
        /// Version in the file.
        found: u32,
        /// Version this build writes (it also reads 2).
        supported: u32,
    },
    /// The file is shorter or longer than its header says (truncated or padded).
    #[error("checkpoint file holds {len} bytes, its header announces {expected}")]
    Length {
        /// Bytes in the file.
        len: u64,
        /// Bytes the file must hold: the 28-byte header plus the announced payload (just the
        /// header when the file is too short to hold one).
        expected: u64,
    },
    /// The payload does not match its checksum (corrupt file).
    #[error("checkpoint checksum {found:#018x} does not match its header's {expected:#018x}")]
    Checksum {
        /// Checksum of the payload as read.
        found: u64,
        /// Checksum in the header.
        expected: u64,
    },
    /// The payload does not decode as this run's checkpoint type (when writing: does not
    /// encode).
    #[error("cannot decode the checkpoint: {message}")]
    Decode {
        /// The decoder's message.
        message: String,
    },
    /// A checkpoint in an older layout that this run cannot continue exactly: layout 2 of a
    /// compression under [`crate::PlatenControl::LateralStrainRate`], whose servo read the side
    /// gauges' mean lateral strain where the present one reads their median (and had no
    /// crack-arrest kicks), so no resumed run would be either uninterrupted run.
    #[error("a format-{found} checkpoint cannot resume this run: {why}; start the run again")]
    Superseded {
        /// Layout version in the file.
        found: u32,
        /// What the layout lacks for this run.
        why: &'static str,
    },
    /// The checkpoint was written by another run (protocol, specimen or configuration).
    #[error(
        "the checkpoint belongs to another run: its {what} is {found}, this run's is {expected}"
    )]
    OtherRun {
        /// `"protocol"` or `"fingerprint"`.
        what: &'static str,
        /// The checkpoint's value.
        found: String,
        /// This run's value.
        expected: String,
    },
    /// A counter of the checkpoint is out of range for this run.
    #[error("inconsistent checkpoint: {what} = {value}, admissible limit {limit}")]
    Inconsistent {
        /// Which counter.
        what: &'static str,
        /// Its value.
        value: u64,
        /// The limit it breaks.
        limit: u64,
    },
    /// The saved scene state does not fit the scene of this run.
    #[error("the checkpoint's scene state does not fit this run: {0}")]
    Scene(SceneError),
}
