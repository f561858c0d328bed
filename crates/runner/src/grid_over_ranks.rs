//! The paper grid spread over ranks.
//!
//! With `--paper-grid` each pipeline runs 20 independent flexure runs (5 pairs × σ_t 5, 10,
//! 15, 20 MPa, §4.3.2) before its root finder. One pipeline per rank leaves most ranks idle
//! when there are more ranks than pipelines, so the pipelines run in three collective phases:
//!
//! 1. every pipeline is prepared (stage (a), genesis, deformability) by the rank that owns it,
//!    and the prepared pipelines are shared with every rank
//!    ([`crate::distribution::distribute_to_all`]);
//! 2. the grid runs of all pipelines (pipeline-major, then [`grid_strengths`] order) are
//!    spread over the ranks as jobs of their own and their records shared;
//! 3. every pipeline continues on its owner with its grid's records (stages (b)–(d)), and
//!    rank 0 gathers the outcomes.
//!
//! Each grid run is [`grid_run`], the same deterministic call the one-process grid makes
//! ([`mesodem_calibration::flexure_grid`]), on the same prepared beam, so the records are
//! bitwise those of one process (wall times aside). A failed job stops every rank after its
//! phase with the failure naming the run; nothing is written before the last phase is
//! gathered.
//!
//! [`grid_strengths`]: mesodem_calibration::grid_strengths

use mesodem_calibration::{
    MixtureCalibration, MixtureJob, MixturePreset, PipelineConfig, Progress, RunContext, RunRecord,
    RunWatcher, Strengths, describe, grid_run,
};
use mesodem_outputs::FrameStore;

use crate::distribution::{Executor, distribute, distribute_to_all, owner};
use crate::error::Result;

/// Runs pipeline `j` of `labels.len()` (preset `presets[j]`, configuration `configs[j]`,
/// progress `progress(j)`) in the three phases of the module doc over the ranks of `exec`;
/// `finish(j, calibration)` makes the result rank 0 gathers. `Some(results in job order)` on
/// rank 0, `None` on the others. With `frames` > 0 the runs of stages (b)–(d) are watched by
/// a frame store of that count (whose frames stay on the rank: the outputs replay the series).
#[allow(clippy::too_many_arguments)]
pub fn run_pipelines<T, P>(
    exec: &dyn Executor,
    labels: &[String],
    presets: &[&MixturePreset],
    configs: &[PipelineConfig],
    frames: u64,
    progress: impl Fn(usize) -> P + Sync,
    finish: impl Fn(usize, MixtureCalibration) -> T + Sync,
) -> Result<Option<Vec<T>>>
where
    T: serde::Serialize + serde::de::DeserializeOwned + Send,
    P: Progress,
{
    let prepared = distribute_to_all(exec, labels, |j| {
        Ok(MixtureJob::new(presets[j], &configs[j], &progress(j)).prepare()?)
    })?;
    let grid: Vec<(usize, Strengths)> = prepared
        .iter()
        .enumerate()
        .flat_map(|(j, p)| {
            p.grid_strengths(&configs[j])
                .into_iter()
                .map(move |s| (j, s))
        })
        .collect();
    let grid_labels: Vec<String> = grid
        .iter()
        .map(|(j, s)| {
            format!(
                "{} flexure grid σt {} MPa, c {} MPa, φ {:.4} rad",
                labels[*j],
                s.tensile_strength / 1e6,
                s.cohesion / 1e6,
                s.friction_angle
            )
        })
        .collect();
    // this rank's share of each pipeline's grid, as one progress stage per pipeline
    let stage = |j: usize| format!("{} flexure grid", presets[j].name);
    for j in 0..labels.len() {
        let mine = (0..grid.len())
            .filter(|&g| grid[g].0 == j && owner(g, exec.ranks()) == exec.rank())
            .count();
        progress(j).begin(&stage(j), mine as u64);
    }
    let records: Vec<RunRecord> = distribute_to_all(exec, &grid_labels, |g| {
        let (j, s) = &grid[g];
        let p = &prepared[*j];
        let tell = progress(*j);
        let r = grid_run(
            &p.specimens.beam.specimen,
            s,
            &RunContext::new(&p.settings, &tell),
        )?;
        tell.advance(&stage(*j), &describe(&r));
        Ok(r)
    })?;
    for j in 0..labels.len() {
        progress(j).end(&stage(j));
    }
    distribute(exec, labels, |j| {
        let own: Vec<RunRecord> = grid
            .iter()
            .zip(&records)
            .filter(|((k, _), _)| *k == j)
            .map(|(_, r)| r.clone())
            .collect();
        let store = (frames > 0).then(|| FrameStore::new(frames));
        let tell = progress(j);
        let c = MixtureJob {
            watcher: store.as_ref().map(|f| f as &dyn RunWatcher),
            ..MixtureJob::new(presets[j], &configs[j], &tell)
        }
        .finish(prepared[j].clone(), Some(own))?;
        Ok(finish(j, c))
    })
}
