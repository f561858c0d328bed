//! Whole calibration pipelines on run groups (issue 30, `--ranks-per-run` of `examples/paper`):
//! the jobs (one pipeline each) are dealt over the run groups of [`super::run_groups`], and
//! every member of a group runs the group's pipelines, all of whose DEM runs step decomposed
//! over the group ([`RunRanks`]).
//!
//! A member runs a pipeline on a thread of its own and serves the pipeline's DEM runs on the
//! calling thread, the one that made the group's communicator (MPI is used from one thread,
//! `MPI_THREAD_FUNNELED`): each run is a request (the protocol, a copy of the specimen, the
//! strengths and the rig settings) sent to the calling thread, which steps it over the group
//! and sends the outcome back. The runs are collective, so the pipeline makes them one at a
//! time ([`RunRanks::in_turn`]): every member makes the same runs in the same order, and what
//! the pipeline computes between them (indentation, genesis, the deformability stage, the
//! root finders) is the same deterministic computation on each. The group's first rank sends
//! the results (JSON, as [`super::distribute`]: the presets' tagged enums), rank 0 assembles
//! them in job order. In one process the pipelines run as [`super::distribute`] runs them,
//! each run on in-process ranks ([`InProcessRanks`]).

use std::sync::mpsc;

use mesodem_calibration::{
    CalibrationError, InProcessRanks, RigConfigs, RunOutcome, RunRanks, Strengths,
    run_protocol_decomposed,
};
use mesodem_packing::GeneratedSpecimen;
use mesodem_protocols::{Protocol, ProtocolError};
use mesodem_scene::{RankComm, SceneError};
use serde::Serialize;
use serde::de::DeserializeOwned;

use super::run_groups::{Wire, check_ranks_per_run, on_groups};
use super::{Executor, distribute};
use crate::error::Result;

/// Runs the jobs named by `labels` over the ranks of `exec`, each DEM run of a job decomposed
/// over `ranks_per_run` ranks (module doc): `run(j, ranks)` is job `j` with the ranks its runs
/// step on, called on every member of its group. `Some(results in job order)` on rank 0,
/// `None` on the others.
///
/// Errors: [`crate::RunnerError::RanksPerRun`] when `ranks_per_run` is 0 or, with several
/// ranks, does not divide them; the first failed job as [`crate::RunnerError::RunFailed`]
/// (with one process the job's own error); the transport's errors.
pub fn distribute_pipelines<T, F>(
    exec: &dyn Executor,
    ranks_per_run: usize,
    labels: &[String],
    run: F,
) -> Result<Option<Vec<T>>>
where
    T: Serialize + DeserializeOwned + Send,
    F: Fn(usize, &dyn RunRanks) -> Result<T> + Sync,
{
    check_ranks_per_run(exec, ranks_per_run)?;
    if exec.ranks() == 1 {
        let ranks = InProcessRanks::new(ranks_per_run)?;
        return distribute(exec, labels, |j| run(j, &ranks));
    }
    on_groups(exec, ranks_per_run, labels, Wire::Json, |j, comm| {
        served(comm, |ranks| run(j, ranks))
    })
}

/// One DEM run a pipeline asks the serving thread for.
struct Request {
    protocol: Protocol,
    specimen: GeneratedSpecimen,
    strengths: Strengths,
    settings: RigConfigs,
    reply: mpsc::Sender<mesodem_calibration::Result<RunOutcome>>,
}

/// The ranks of a run group as a pipeline sees them: each run a request to the thread that
/// holds the group's communicator (module doc).
struct GroupRanks {
    ranks: usize,
    rank: usize,
    requests: mpsc::Sender<Request>,
}

impl GroupRanks {
    /// The error of a request that could not reach the serving thread, or whose reply did not
    /// come back.
    fn lost(&self, what: &str) -> CalibrationError {
        CalibrationError::Protocol(ProtocolError::Scene(SceneError::Communication {
            rank: self.rank,
            message: format!("the run group's serving thread {what}"),
        }))
    }
}

impl RunRanks for GroupRanks {
    fn ranks_per_run(&self) -> usize {
        self.ranks
    }

    fn in_turn(&self) -> bool {
        true
    }

    fn run(
        &self,
        protocol: Protocol,
        specimen: &GeneratedSpecimen,
        s: &Strengths,
        settings: &RigConfigs,
    ) -> mesodem_calibration::Result<RunOutcome> {
        let (reply, outcome) = mpsc::channel();
        let request = Request {
            protocol,
            specimen: specimen.clone(),
            strengths: *s,
            settings: settings.clone(),
            reply,
        };
        self.requests
            .send(request)
            .map_err(|_| self.lost("took no request"))?;
        outcome.recv().map_err(|_| self.lost("sent no outcome"))?
    }
}

/// Runs `job` on a thread of its own with the ranks of `comm`'s group, serving its DEM runs
/// on this thread until it ends (module doc); its result.
fn served<T: Send>(
    comm: &mut dyn RankComm,
    job: impl FnOnce(&dyn RunRanks) -> Result<T> + Send,
) -> Result<T> {
    let (requests, incoming) = mpsc::channel::<Request>();
    let ranks = GroupRanks {
        ranks: comm.ranks(),
        rank: comm.rank(),
        requests,
    };
    std::thread::scope(|scope| {
        // the pipeline's thread owns the sender: its end closes the channel
        let pipeline = scope.spawn(move || job(&ranks));
        for r in incoming {
            let o =
                run_protocol_decomposed(r.protocol, &r.specimen, &r.strengths, &r.settings, comm);
            // a pipeline that stopped waiting has ended: nothing to tell
            let _ = r.reply.send(o);
        }
        pipeline
            .join()
            .unwrap_or_else(|e| std::panic::resume_unwind(e))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::RunnerError;
    use crate::distribution::{SingleProcess, ThreadRanks};

    /// A job that asks for no run: its rank count per run, plus the job.
    fn job(j: usize, ranks: &dyn RunRanks) -> Result<usize> {
        Ok(j + 10 * ranks.ranks_per_run() + usize::from(ranks.in_turn()))
    }

    #[test]
    fn pipelines_go_over_groups_or_in_process_ranks_and_bad_counts_are_refused() {
        let labels: Vec<String> = (0..3).map(|j| format!("job {j}")).collect();
        let one = distribute_pipelines(&SingleProcess, 2, &labels, job).unwrap();
        // in one process: two in-process ranks a run, made in parallel
        assert_eq!(one.unwrap(), [20, 21, 22]);
        let e = distribute_pipelines::<usize, _>(&SingleProcess, 0, &labels, job).unwrap_err();
        assert!(matches!(e, RunnerError::RanksPerRun { .. }), "{e}");
        // four thread ranks as two groups of two: group runs, in turn
        let ranks = ThreadRanks::run(4, |exec| distribute_pipelines(exec, 2, &labels, job));
        let mut ranks = ranks.into_iter();
        assert_eq!(ranks.next().unwrap().unwrap().unwrap(), [21, 22, 23]);
        assert!(ranks.all(|r| r.unwrap().is_none()));
        let three = ThreadRanks::run(3, |exec| {
            distribute_pipelines::<usize, _>(exec, 2, &labels, job).map(|_| ())
        });
        assert!(
            three
                .into_iter()
                .all(|r| matches!(r, Err(RunnerError::RanksPerRun { ranks: 3, .. })))
        );
    }
}
