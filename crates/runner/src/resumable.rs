//! The pipelines of several mixtures, resumable: every finished stage and run of each mixture
//! is kept in its ledger in the output folder ([`crate::ledger`]) as it completes, and the
//! in-memory frames of its runs in its frame store ([`FrameStore`]).

use mesodem_calibration::{
    MixtureCalibration, MixtureJob, MixturePreset, PipelineConfig, Progress, RunWatcher,
};
use mesodem_outputs::FrameStore;

use crate::error::Result;
use crate::ledger::LedgerFolder;

/// `run_mixtures` resumable: every mixture's pipeline (in parallel) with its ledger in
/// `folder` ([`LedgerFolder::open`]; [`crate::ledger::ResumeMode::Continue`] continues a
/// pipeline that was cut off from what the ledger holds, refused if the inputs changed) and,
/// when `frames` holds one store per preset ([`FrameStore::per_mixture`]), its runs watched
/// by that store. The result is bitwise that of an uninterrupted run, the stages' wall times
/// aside.
pub fn run_mixtures_in(
    presets: &[MixturePreset],
    config: &PipelineConfig,
    progress: &dyn Progress,
    folder: &LedgerFolder,
    frames: &[FrameStore],
) -> Result<Vec<MixtureCalibration>> {
    use rayon::prelude::*;
    let ledgers = presets
        .iter()
        .enumerate()
        .map(|(k, p)| folder.mixture(k, p))
        .collect::<Result<Vec<_>>>()?;
    let job = |k: usize| MixtureJob {
        store: Some(&ledgers[k]),
        watcher: frames.get(k).map(|f| f as &dyn RunWatcher),
        ..MixtureJob::new(&presets[k], config, progress)
    };
    // stage (a) of every mixture first (the cheap stage): its failures come before any
    // genesis, not after another mixture's flexure runs
    for k in 0..presets.len() {
        job(k).indentation()?;
    }
    (0..presets.len())
        .into_par_iter()
        .map(|k| Ok(job(k).run()?))
        .collect()
}
