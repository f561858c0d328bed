//! Seed ensembles run over ranks: every (mixture, seed) pipeline of an ensemble
//! ([`mesodem_calibration::genesis_seeds`], [`mesodem_calibration::member_config`]) is one job
//! of [`crate::distribution::distribute`], so the members spread over threads in one process
//! or over MPI ranks, with the same results; with the paper grid on several ranks, the grid
//! runs of all pipelines are jobs of their own ([`crate::grid_over_ranks`]). Rank 0 gathers
//! the members and their statistics ([`EnsembleSummary`]).

use mesodem_calibration::{
    EnsembleSummary, MixtureCalibration, MixtureEnsemble, MixtureJob, MixturePreset,
    MixtureSummary, PipelineConfig, Progress, RunWatcher, genesis_seeds, member_config,
};
use mesodem_core::checks::at_least;
use mesodem_outputs::FrameStore;
use serde::{Deserialize, Serialize};

use crate::distribution::{Executor, distribute, distribute_pipelines};
use crate::error::Result;
use crate::grid_over_ranks::run_pipelines;

/// An ensemble's results on rank 0: the base-seed calibrations (everything the output
/// folder's figures and VTK files need) and the statistics.
#[derive(Debug, Clone)]
pub struct Ensemble {
    /// Member 0 of every mixture, in input order (what a single-seed run gives).
    pub calibrations: Vec<MixtureCalibration>,
    /// Statistics over the seeds; `None` for a one-seed ensemble.
    pub summary: Option<EnsembleSummary>,
}

/// What a member sends to rank 0: member 0 everything, the others their summary.
#[derive(Debug, Serialize, Deserialize)]
enum MemberOutcome {
    Full(Box<MixtureCalibration>),
    Summary(Box<MixtureSummary>),
}

impl MemberOutcome {
    fn summary(&self) -> &MixtureSummary {
        match self {
            Self::Full(c) => &c.summary,
            Self::Summary(s) => s,
        }
    }
}

/// Prefixes the stage names with `tag` (a member's seed; member 0 has none).
struct SeedProgress<'a> {
    inner: &'a dyn Progress,
    tag: String,
}

impl Progress for SeedProgress<'_> {
    fn begin(&self, stage: &str, total: u64) {
        self.inner.begin(&format!("{}{stage}", self.tag), total);
    }
    fn advance(&self, stage: &str, message: &str) {
        self.inner.advance(&format!("{}{stage}", self.tag), message);
    }
    fn end(&self, stage: &str) {
        self.inner.end(&format!("{}{stage}", self.tag));
    }
}

/// The members of an ensemble as jobs: mixture-major, seed-minor, each with its label,
/// configuration and progress tag.
struct Members<'a> {
    seeds: usize,
    seed_list: Vec<u64>,
    jobs: Vec<(usize, usize)>,
    labels: Vec<String>,
    configs: Vec<PipelineConfig>,
    progress: &'a dyn Progress,
}

impl<'a> Members<'a> {
    /// The `seeds` members of every preset; fewer than one seed is refused.
    fn new(
        presets: &[MixturePreset],
        config: &PipelineConfig,
        seeds: usize,
        progress: &'a dyn Progress,
    ) -> Result<Self> {
        at_least("seeds", seeds as f64, 1.0)?;
        let seed_list = genesis_seeds(config.seed, seeds);
        let jobs: Vec<(usize, usize)> = (0..presets.len())
            .flat_map(|m| (0..seeds).map(move |k| (m, k)))
            .collect();
        let labels = jobs
            .iter()
            .map(|&(m, k)| format!("{} genesis seed {}", presets[m].name, seed_list[k]))
            .collect();
        let configs = jobs
            .iter()
            .map(|&(_, k)| member_config(config, seed_list[k]))
            .collect();
        Ok(Self {
            seeds,
            seed_list,
            jobs,
            labels,
            configs,
            progress,
        })
    }

    /// The progress of job `j`: members other than 0 report with their seed, so that
    /// parallel members report apart.
    fn tagged(&self, j: usize) -> SeedProgress<'a> {
        SeedProgress {
            inner: self.progress,
            tag: match self.jobs[j].1 {
                0 => String::new(),
                k => format!("[seed {}] ", self.seed_list[k]),
            },
        }
    }

    /// What job `j` sends to rank 0 of its calibration `c`.
    fn member(&self, j: usize, c: MixtureCalibration) -> MemberOutcome {
        if self.jobs[j].1 == 0 {
            MemberOutcome::Full(Box::new(c))
        } else {
            MemberOutcome::Summary(Box::new(c.summary))
        }
    }

    /// The ensemble of the gathered `outcomes` (job order; `None` off rank 0).
    fn ensemble(self, outcomes: Option<Vec<MemberOutcome>>) -> Option<Ensemble> {
        let outcomes = outcomes?;
        let summary = (self.seeds > 1).then(|| EnsembleSummary {
            seeds: self.seed_list.clone(),
            mixtures: outcomes
                .chunks(self.seeds)
                .map(|c| MixtureEnsemble::of(c.iter().map(|o| o.summary().clone()).collect()))
                .collect(),
        });
        let calibrations = outcomes
            .into_iter()
            .filter_map(|o| match o {
                MemberOutcome::Full(c) => Some(*c),
                MemberOutcome::Summary(_) => None,
            })
            .collect();
        Some(Ensemble {
            calibrations,
            summary,
        })
    }
}

/// Runs every (mixture, seed) pipeline of a `seeds`-member ensemble over the ranks of `exec`
/// (module doc): `Some` on rank 0, `None` on the others. Jobs are mixture-major, seed-minor;
/// a failed member is [`crate::RunnerError::RunFailed`] naming it (with one rank, its own
/// error). `frames`: one frame store per preset ([`FrameStore::per_mixture`]; empty: runs
/// not watched); every member's runs are watched, and with one rank member 0's frames are
/// kept in its mixture's store (on several ranks the results travel without their frames,
/// and the series are replays).
pub fn run_ensemble(
    presets: &[MixturePreset],
    config: &PipelineConfig,
    seeds: usize,
    frames: &[FrameStore],
    exec: &dyn Executor,
    progress: &dyn Progress,
) -> Result<Option<Ensemble>> {
    let members = Members::new(presets, config, seeds, progress)?;
    let m = &members;
    let frame_count = frames.first().map_or(0, FrameStore::frames);
    // member 0's frames are kept where they can reach the outputs (one rank)
    let one_rank = exec.ranks() <= 1;
    let outcomes = if exec.ranks() > 1 && !config.flexure.grid_tensile_strengths.is_empty() {
        let per_job: Vec<&MixturePreset> = m.jobs.iter().map(|&(p, _)| &presets[p]).collect();
        run_pipelines(
            exec,
            &m.labels,
            &per_job,
            &m.configs,
            frame_count,
            |j| m.tagged(j),
            |j, c| m.member(j, c),
        )?
    } else {
        distribute(exec, &m.labels, |j| {
            let (p, k) = m.jobs[j];
            let own = (k == 0 && one_rank).then(|| frames.get(p)).flatten();
            let scratch = (own.is_none() && frame_count > 0).then(|| FrameStore::new(frame_count));
            let c = MixtureJob {
                watcher: own.or(scratch.as_ref()).map(|f| f as &dyn RunWatcher),
                ..MixtureJob::new(&presets[p], &m.configs[j], &m.tagged(j))
            }
            .run()?;
            Ok(m.member(j, c))
        })?
    };
    Ok(members.ensemble(outcomes))
}

/// [`run_ensemble`] with every DEM run decomposed over `ranks_per_run` ranks
/// ([`crate::distribute_pipelines`]; `config` must be [`PipelineConfig::decomposed`]): under
/// MPI the ranks of `exec` form run groups of `ranks_per_run` that take the members in turn
/// (the paper grid's runs stay in their pipeline's group); in one process each run steps on
/// that many in-process ranks. Runs are not watched (no VTK frames: the series are replays of
/// plain runs, so the caller turns them off), and trajectory reuse is off. The results are
/// the same bits for any rank count and `ranks_per_run`, wall times aside.
pub fn run_ensemble_decomposed(
    presets: &[MixturePreset],
    config: &PipelineConfig,
    seeds: usize,
    ranks_per_run: usize,
    exec: &dyn Executor,
    progress: &dyn Progress,
) -> Result<Option<Ensemble>> {
    let members = Members::new(presets, config, seeds, progress)?;
    let m = &members;
    let outcomes = distribute_pipelines(exec, ranks_per_run, &m.labels, |j, ranks| {
        let c = MixtureJob {
            ranks: Some(ranks),
            ..MixtureJob::new(&presets[m.jobs[j].0], &m.configs[j], &m.tagged(j))
        }
        .run()?;
        Ok(m.member(j, c))
    })?;
    Ok(members.ensemble(outcomes))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::RunnerError;
    use mesodem_calibration::CalibrationError;
    use mesodem_core::InvalidValue;

    #[test]
    fn zero_seeds_is_refused() {
        let e = run_ensemble(
            &[],
            &PipelineConfig::paper(mesodem_packing::SpecimenScale::Quick, 1),
            0,
            &[],
            &crate::distribution::SingleProcess,
            &mesodem_calibration::NoProgress,
        );
        assert!(matches!(
            e,
            Err(RunnerError::Calibration(CalibrationError::Invalid(
                InvalidValue { name: "seeds", .. }
            )))
        ));
    }
}
