//! Independent runs and domain decomposition together (issue 30, `--ranks-per-run`): the
//! ranks of a job split into run groups of `n` consecutive ranks, each group steps one
//! decomposed run at a time (`mesodem_protocols::decomposed_loading`), and the runs are dealt
//! round robin over the groups, as [`super::distribute`] deals them over ranks.
//!
//! With R ranks and n per run there are G = R / n groups; job j belongs to group j mod G and
//! its result is sent by that group's first rank (rank (j mod G)·n), the other members
//! sending nothing (postcard on the wire: the results may hold NaN, which JSON cannot). A
//! decomposed run gives the same bits on any number of ranks, so the
//! gathered results are those of one process running every job on one rank, for any R and n.
//! In one process (no MPI, or a world of one rank) each run steps on n in-process ranks
//! (`ThreadComm`, threads of this process) instead.

use mesodem_scene::{RankComm, ThreadComm};
use serde::Serialize;
use serde::de::DeserializeOwned;

use super::{Executor, Outcome, assemble_owned};
use crate::error::{Result, RunnerError};

/// Runs the jobs named by `labels` over the ranks of `exec`, `ranks_per_run` ranks to a run
/// (module doc): `run(j, comm)` is job `j` on its group's communicator, called on every
/// member of the group. `Some(results in job order)` on rank 0, `None` on the others.
///
/// Errors: [`RunnerError::RanksPerRun`] when `ranks_per_run` is 0 or, with several ranks,
/// does not divide them; the first failed job as [`RunnerError::RunFailed`] (with several ranks; with one
/// process the job's own error); the transport's errors.
pub fn distribute_decomposed<T, F>(
    exec: &dyn Executor,
    ranks_per_run: usize,
    labels: &[String],
    run: F,
) -> Result<Option<Vec<T>>>
where
    T: Serialize + DeserializeOwned + Send,
    F: Fn(usize, &mut dyn RankComm) -> Result<T> + Sync,
{
    check_ranks_per_run(exec, ranks_per_run)?;
    if exec.ranks() == 1 {
        return in_process(ranks_per_run, labels.len(), run).map(Some);
    }
    on_groups(exec, ranks_per_run, labels, Wire::Postcard, run)
}

/// `Ok` when `ranks_per_run` is at least 1 and, with several ranks, divides them
/// ([`RunnerError::RanksPerRun`] otherwise).
pub(super) fn check_ranks_per_run(exec: &dyn Executor, ranks_per_run: usize) -> Result<()> {
    let ranks = exec.ranks();
    if ranks_per_run == 0 || (ranks > 1 && !ranks.is_multiple_of(ranks_per_run)) {
        return Err(RunnerError::RanksPerRun {
            ranks_per_run,
            ranks,
        });
    }
    Ok(())
}

/// How the results of a run group travel to rank 0: postcard keeps NaN (which JSON cannot),
/// JSON keeps the internally tagged enums of the presets (which postcard cannot).
#[derive(Debug, Clone, Copy)]
pub(super) enum Wire {
    Postcard,
    Json,
}

/// Several ranks (checked by [`check_ranks_per_run`]): this rank's group steps its jobs
/// (`run(j, group communicator)`, module doc), its first rank sends them in `wire`, rank 0
/// assembles them in job order (`Some`; `None` on the others).
pub(super) fn on_groups<T, F>(
    exec: &dyn Executor,
    ranks_per_run: usize,
    labels: &[String],
    wire: Wire,
    run: F,
) -> Result<Option<Vec<T>>>
where
    T: Serialize + DeserializeOwned + Send,
    F: Fn(usize, &mut dyn RankComm) -> Result<T>,
{
    let groups = exec.ranks() / ranks_per_run;
    let group = exec.rank() / ranks_per_run;
    let mut comm = exec.run_group(ranks_per_run)?;
    let leader = comm.rank() == 0;
    let mut outcomes: Vec<Outcome<T>> = (0..labels.len())
        .filter(|j| j % groups == group)
        .map(|j| (j, run(j, &mut *comm).map_err(|e| e.to_string())))
        .collect();
    if !leader {
        // the group's first rank sends the group's results
        outcomes.clear();
    }
    let encoded = match wire {
        Wire::Postcard => postcard::to_stdvec(&outcomes).map_err(|e| e.to_string()),
        Wire::Json => serde_json::to_vec(&outcomes).map_err(|e| e.to_string()),
    };
    let payload = encoded.map_err(|e| RunnerError::Distribution {
        rank: exec.rank(),
        message: format!("cannot encode the results: {e}"),
    })?;
    let Some(payloads) = exec.gather(payload)? else {
        return Ok(None);
    };
    let leader_of = |j: usize| (j % groups) * ranks_per_run;
    let decode = |b: &[u8]| match wire {
        Wire::Postcard => postcard::from_bytes::<Vec<Outcome<T>>>(b).map_err(|e| e.to_string()),
        Wire::Json => serde_json::from_slice::<Vec<Outcome<T>>>(b).map_err(|e| e.to_string()),
    };
    assemble_owned(&payloads, labels, leader_of, decode).map(Some)
}

/// Every job in turn on `ranks_per_run` in-process ranks; rank 0's results, in job order.
fn in_process<T, F>(ranks_per_run: usize, jobs: usize, run: F) -> Result<Vec<T>>
where
    T: Send,
    F: Fn(usize, &mut dyn RankComm) -> Result<T> + Sync,
{
    let mut results = Vec::with_capacity(jobs);
    for j in 0..jobs {
        let on_ranks = ThreadComm::run(ranks_per_run, |mut comm| run(j, &mut comm));
        let first = on_ranks
            .map_err(|e| RunnerError::Distribution {
                rank: 0,
                message: e.to_string(),
            })?
            .into_iter()
            .next();
        results.push(first.ok_or_else(|| RunnerError::Distribution {
            rank: 0,
            message: format!("no in-process rank ran job {j}"),
        })??);
    }
    Ok(results)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::distribution::{SingleProcess, ThreadRanks};

    /// A job whose result is the same on every rank of its run: the sum of every rank's
    /// index (gathered), plus the job.
    fn job(j: usize, comm: &mut dyn RankComm) -> Result<u64> {
        let all = comm
            .all_gather(&[comm.rank() as u8])
            .map_err(|e| RunnerError::Distribution {
                rank: comm.rank(),
                message: e.to_string(),
            })?;
        Ok(j as u64 + all.iter().map(|b| u64::from(b[0])).sum::<u64>())
    }

    #[test]
    fn runs_of_n_ranks_give_one_process_results_on_in_process_ranks_and_thread_rank_groups() {
        let labels: Vec<String> = (0..4).map(|j| format!("job {j}")).collect();
        let r: Vec<u64> = distribute_decomposed(&SingleProcess, 3, &labels, job)
            .unwrap()
            .unwrap();
        // ranks 0, 1, 2 of each run: 3, plus the job
        assert_eq!(r, [3, 4, 5, 6]);
        let e = distribute_decomposed::<u64, _>(&SingleProcess, 0, &labels, job).unwrap_err();
        assert!(matches!(e, RunnerError::RanksPerRun { .. }), "{e}");
        // four thread ranks as two runs of two, or four runs of one: rank 0 gets the same
        let one = distribute_decomposed(&SingleProcess, 2, &labels, job)
            .unwrap()
            .unwrap();
        for n in [1, 2, 4] {
            let ranks = ThreadRanks::run(4, |exec| distribute_decomposed(exec, n, &labels, job));
            let mut ranks = ranks.into_iter();
            let first: Vec<u64> = ranks.next().unwrap().unwrap().unwrap();
            // each run's ranks gather 0 + 1 + … + (n − 1)
            let expected: Vec<u64> = one
                .iter()
                .map(|r| r - 1 + (n * (n - 1) / 2) as u64)
                .collect();
            assert_eq!(first, expected, "{n} ranks per run");
            assert!(ranks.all(|r| r.unwrap().is_none()));
        }
        // three thread ranks are not runs of two
        let three = ThreadRanks::run(3, |exec| {
            distribute_decomposed::<u64, _>(exec, 2, &labels, job).map(|_| ())
        });
        for r in three {
            assert!(matches!(r, Err(RunnerError::RanksPerRun { ranks: 3, .. })));
        }
    }
}
