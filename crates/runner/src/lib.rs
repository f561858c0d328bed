#![doc = include_str!("../README.md")]

mod distribution;
mod ensemble;
mod error;
mod grid_over_ranks;
mod ledger;
mod mixture_file;
mod preflight;
mod progress;
mod resumable;
mod run_spec;
mod sweep_over_ranks;

// running pipelines, resumable, and their errors
pub use error::{Result, RunnerError};
pub use ledger::{
    CHECKPOINT_SECONDS, CheckpointCadence, DeformedEntry, ENTRY_MAGIC, InputPart, LEDGER_FORMAT,
    LedgerError, LedgerFolder, MANIFEST, Manifest, MixtureLedger, RESUME_DIR, ResumeMode, RunEntry,
    SPECIMEN_RECORD, SpecimenEntry, check_manifest, checkpoint_files, decode_entry,
    specimen_fingerprint,
};
pub use mixture_file::{parse_mixture, read_mixture};
pub use preflight::{
    PROBE, check_indentation_folder, check_output_folder, preflight, thread_count,
};
pub use progress::{Bars, Lines, duration_text, for_stdout};
pub use resumable::{run_mixtures_decomposed_in, run_mixtures_in};
pub use run_spec::{FileStrengths, RunSpec, RunSpecOutcome};

// ensembles and runs spread over ranks
#[cfg(feature = "mpi")]
pub use distribution::MpiWorld;
pub use distribution::{
    Executor, SingleProcess, ThreadRanks, assemble, distribute, distribute_decomposed,
    distribute_pipelines, distribute_to_all, jobs_of, owner, run_local, world,
};
pub use ensemble::{Ensemble, run_ensemble, run_ensemble_decomposed};
pub use grid_over_ranks::run_pipelines;
pub use sweep_over_ranks::run_sweep_jobs;

/// The rsmpi crate, for programs that exchange their own messages over [`MpiWorld`].
#[cfg(feature = "mpi")]
pub use mpi;
