//! The pipelines of several mixtures, resumable: every finished stage and run of each mixture
//! is kept in its ledger in the output folder ([`crate::ledger`]) as it completes, and the
//! in-memory frames of its runs in its frame store ([`FrameStore`]).

use mesodem_calibration::{
    InProcessRanks, MixtureCalibration, MixtureJob, MixturePreset, PipelineConfig, Progress,
    RunRanks, RunWatcher,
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
    let watcher = |k: usize| frames.get(k).map(|f| f as &dyn RunWatcher);
    mixtures_in(presets, config, progress, folder, watcher, None)
}

/// [`run_mixtures_in`] with every DEM run decomposed over `ranks_per_run` in-process ranks
/// ([`InProcessRanks`]; `config` must be [`PipelineConfig::decomposed`], so the ledger's
/// manifest says so and a resume with plain runs, or the reverse, is refused): the ledger
/// keeps and serves the decomposed runs as it does plain ones, their checkpoints included.
/// Runs are not watched and trajectory reuse is off. The result is the same bits for any
/// `ranks_per_run`.
pub fn run_mixtures_decomposed_in(
    presets: &[MixturePreset],
    config: &PipelineConfig,
    progress: &dyn Progress,
    folder: &LedgerFolder,
    ranks_per_run: usize,
) -> Result<Vec<MixtureCalibration>> {
    let ranks = InProcessRanks::new(ranks_per_run)?;
    mixtures_in(presets, config, progress, folder, |_| None, Some(&ranks))
}

/// The body of [`run_mixtures_in`]: mixture `k` watched by `watcher(k)`, its runs on `ranks`.
fn mixtures_in<'a>(
    presets: &'a [MixturePreset],
    config: &'a PipelineConfig,
    progress: &'a dyn Progress,
    folder: &LedgerFolder,
    watcher: impl Fn(usize) -> Option<&'a dyn RunWatcher> + Sync,
    ranks: Option<&'a dyn RunRanks>,
) -> Result<Vec<MixtureCalibration>> {
    use rayon::prelude::*;
    let ledgers = presets
        .iter()
        .enumerate()
        .map(|(k, p)| folder.mixture(k, p))
        .collect::<Result<Vec<_>>>()?;
    let job = |k: usize| MixtureJob {
        store: Some(&ledgers[k]),
        watcher: watcher(k),
        ranks,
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
