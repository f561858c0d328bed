//! Independent runs spread over processes ("ranks"), the way an MPI job runs them.
//!
//! A calibration is a set of independent pipelines: one per mixture and genesis seed. Job `j`
//! of `n` belongs to rank `j mod R` (round robin, fixed by `n` and the rank count `R` alone);
//! every rank runs its own jobs, threads over them (rayon), encodes the results and sends them
//! to rank 0, which puts them back in job order. Each job is the same deterministic
//! computation whichever rank runs it, and nothing is summed across ranks, so the gathered
//! results are bitwise those of one process, for any `R`.
//!
//! A job that fails does not stop the others: rank 0 gets every job's outcome and returns the
//! first failure in job order as [`RunnerError::RunFailed`], naming the run and the rank.
//! Rank 0 alone writes outputs, after every result has arrived, so a failure leaves nothing
//! half written.
//!
//! A computation in phases, where a later phase needs every result of an earlier one (the
//! recommended settings of a work–precision study, the paper grid's records in the pipelines
//! that own them), shares a phase's results with every rank ([`distribute_to_all`]: the
//! gather, then a broadcast from rank 0); a failed job then stops every rank with the same
//! error, so no rank waits for a phase that will not come.
//!
//! The wire format is JSON with exact float round trips (`serde_json` `float_roundtrip`): the
//! summaries are JSON already, and it is self-describing, so the internally tagged enums of
//! the presets travel as well. [`Executor`] is the one thing a transport provides;
//! [`SingleProcess`] is the default, `MpiWorld` (feature `mpi`) the MPI one, and
//! [`ThreadRanks`] runs R ranks as threads of one process (tests of the multi-rank paths).

use mesodem_scene::RankComm;
use rayon::prelude::*;
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::error::{Result, RunnerError};

mod thread_ranks;

pub use thread_ranks::ThreadRanks;

/// A set of cooperating processes: who this one is, and a gather to rank 0. Called from the
/// thread that made it only (the jobs' threads never see it).
pub trait Executor {
    /// This process's rank, `0..ranks()`.
    fn rank(&self) -> usize;
    /// Number of ranks.
    fn ranks(&self) -> usize;
    /// Collective: every rank hands in its `payload`; rank 0 gets all of them in rank order
    /// (`Some`), the others `None`.
    fn gather(&self, payload: Vec<u8>) -> Result<Option<Vec<Vec<u8>>>>;
    /// Collective: rank 0 hands in `Some(payload)`, the others `None`; every rank gets
    /// rank 0's payload.
    fn broadcast(&self, payload: Option<Vec<u8>>) -> Result<Vec<u8>>;
    /// Collective: the communicator of this rank's run group, the `ranks_per_run`
    /// consecutive ranks that step one decomposed run together ([`distribute_decomposed`]).
    /// The default has none ([`RunnerError::Distribution`]): only an MPI world splits.
    fn run_group(&self, ranks_per_run: usize) -> Result<Box<dyn RankComm>> {
        Err(RunnerError::Distribution {
            rank: self.rank(),
            message: format!(
                "these {} ranks cannot split into runs of {ranks_per_run} (an MPI world can)",
                self.ranks()
            ),
        })
    }
}

/// One process, rank 0 of 1: the gather hands the payload back.
#[derive(Debug, Clone, Copy, Default)]
pub struct SingleProcess;

impl Executor for SingleProcess {
    fn rank(&self) -> usize {
        0
    }
    fn ranks(&self) -> usize {
        1
    }
    fn gather(&self, payload: Vec<u8>) -> Result<Option<Vec<Vec<u8>>>> {
        Ok(Some(vec![payload]))
    }
    fn broadcast(&self, payload: Option<Vec<u8>>) -> Result<Vec<u8>> {
        payload.ok_or_else(|| RunnerError::Distribution {
            rank: 0,
            message: "rank 0 of one broadcast nothing".into(),
        })
    }
}

mod group_pipelines;
mod run_groups;

pub use group_pipelines::distribute_pipelines;
pub use run_groups::distribute_decomposed;

/// The rank that runs job `job` of a set spread over `ranks` ranks (round robin).
#[must_use]
pub fn owner(job: usize, ranks: usize) -> usize {
    job % ranks.max(1)
}

/// The jobs of `rank`, in job order, out of `jobs` spread over `ranks`.
#[must_use]
pub fn jobs_of(rank: usize, jobs: usize, ranks: usize) -> Vec<usize> {
    (0..jobs).filter(|&j| owner(j, ranks) == rank).collect()
}

/// One job's outcome as it travels: the result, or the error's message.
type Outcome<T> = (usize, std::result::Result<T, String>);

/// Runs `run(j)` for each job `j` of this rank (threads over jobs), encodes the outcomes.
pub fn run_local<T, F>(rank: usize, ranks: usize, jobs: usize, run: F) -> Result<Vec<u8>>
where
    T: Serialize + Send,
    F: Fn(usize) -> Result<T> + Sync,
{
    let outcomes: Vec<Outcome<T>> = jobs_of(rank, jobs, ranks)
        .into_par_iter()
        .map(|j| (j, run(j).map_err(|e| e.to_string())))
        .collect();
    serde_json::to_vec(&outcomes).map_err(|e| RunnerError::Distribution {
        rank,
        message: format!("cannot encode the results: {e}"),
    })
}

/// Rank 0's side: decodes every rank's payload (rank order) and puts the results in job order;
/// the first failed job (in job order) becomes [`RunnerError::RunFailed`] with its label.
pub fn assemble<T: DeserializeOwned>(payloads: &[Vec<u8>], labels: &[String]) -> Result<Vec<T>> {
    let ranks = payloads.len();
    let json = |b: &[u8]| serde_json::from_slice(b);
    assemble_owned(payloads, labels, |job| owner(job, ranks), json)
}

/// [`assemble`] with job `j`'s results sent by rank `owner_of(j)` and each payload read by
/// `decode` (JSON here, postcard for the results of decomposed runs, which may hold NaN).
fn assemble_owned<T: DeserializeOwned, E: std::fmt::Display>(
    payloads: &[Vec<u8>],
    labels: &[String],
    owner_of: impl Fn(usize) -> usize,
    decode: impl Fn(&[u8]) -> std::result::Result<Vec<Outcome<T>>, E>,
) -> Result<Vec<T>> {
    let mut slots: Vec<Option<std::result::Result<T, String>>> =
        (0..labels.len()).map(|_| None).collect();
    for (rank, bytes) in payloads.iter().enumerate() {
        let outcomes = decode(bytes).map_err(|e| RunnerError::Distribution {
            rank,
            message: format!("cannot decode the results: {e}"),
        })?;
        for (job, outcome) in outcomes {
            let slot = slots.get_mut(job).filter(|_| owner_of(job) == rank);
            let Some(slot) = slot else {
                return Err(RunnerError::Distribution {
                    rank,
                    message: format!("sent job {job}, which is not one of its own"),
                });
            };
            *slot = Some(outcome);
        }
    }
    slots
        .into_iter()
        .enumerate()
        .map(|(job, slot)| match slot {
            Some(Ok(t)) => Ok(t),
            Some(Err(message)) => Err(RunnerError::RunFailed {
                run: labels[job].clone(),
                rank: owner_of(job),
                message,
            }),
            None => Err(RunnerError::Distribution {
                rank: owner_of(job),
                message: format!("sent no result for run `{}`", labels[job]),
            }),
        })
        .collect()
}

/// Runs the jobs named by `labels` over the ranks of `exec`: `Some(results in job order)` on
/// rank 0, `None` on the others (module doc). With one rank the jobs run in this process and
/// a failed job returns its own error unchanged.
pub fn distribute<T, F>(exec: &dyn Executor, labels: &[String], run: F) -> Result<Option<Vec<T>>>
where
    T: Serialize + DeserializeOwned + Send,
    F: Fn(usize) -> Result<T> + Sync,
{
    if exec.ranks() <= 1 {
        return (0..labels.len())
            .into_par_iter()
            .map(&run)
            .collect::<Result<Vec<T>>>()
            .map(Some);
    }
    let (rank, ranks) = (exec.rank(), exec.ranks());
    // A rank whose results cannot be encoded still takes part in the gather (the others
    // would wait in it for ever): it sends its jobs as failed, with the reason, and returns
    // the error after the collective.
    let (payload, failure) = match run_local(rank, ranks, labels.len(), run) {
        Ok(p) => (p, None),
        Err(e) => (
            failed_payload(rank, ranks, labels.len(), &e.to_string()),
            Some(e),
        ),
    };
    let gathered = exec.gather(payload)?;
    if let Some(e) = failure {
        return Err(e);
    }
    match gathered {
        Some(payloads) => assemble(&payloads, labels).map(Some),
        None => Ok(None),
    }
}

/// The payload of a rank whose every job failed with `message` (an `Outcome` list whose
/// results are all errors, which encodes without any result value).
fn failed_payload(rank: usize, ranks: usize, jobs: usize, message: &str) -> Vec<u8> {
    let outcomes: Vec<(usize, std::result::Result<(), String>)> = jobs_of(rank, jobs, ranks)
        .into_iter()
        .map(|j| (j, Err(message.to_owned())))
        .collect();
    serde_json::to_vec(&outcomes).unwrap_or_default()
}

/// [`distribute`], with the results shared: every rank gets them all, in job order. Rank 0
/// broadcasts the gathered results, or the error of the first failed job, which every rank
/// then returns (rank 0 the error itself, the others [`RunnerError::Distribution`]
/// quoting it).
pub fn distribute_to_all<T, F>(exec: &dyn Executor, labels: &[String], run: F) -> Result<Vec<T>>
where
    T: Serialize + DeserializeOwned + Send,
    F: Fn(usize) -> Result<T> + Sync,
{
    if exec.ranks() <= 1 {
        return distribute(exec, labels, run)?.ok_or_else(|| RunnerError::Distribution {
            rank: 0,
            message: "one process is rank 0 but got no results".into(),
        });
    }
    let encode_error = |e: serde_json::Error| RunnerError::Distribution {
        rank: exec.rank(),
        message: format!("cannot encode the shared results: {e}"),
    };
    let gathered = distribute(exec, labels, run);
    let (bytes, mine) = match (exec.rank(), gathered) {
        (0, Ok(Some(v))) => {
            let shared: std::result::Result<&Vec<T>, String> = Ok(&v);
            (
                Some(serde_json::to_vec(&shared).map_err(encode_error)?),
                Some(Ok(v)),
            )
        }
        (0, Err(e)) => {
            let shared: std::result::Result<&Vec<T>, String> = Err(e.to_string());
            (
                Some(serde_json::to_vec(&shared).map_err(encode_error)?),
                Some(Err(e)),
            )
        }
        (0, Ok(None)) => {
            let message = "rank 0 got no gathered results".to_owned();
            let shared: std::result::Result<&Vec<T>, String> = Err(message.clone());
            let e = RunnerError::Distribution { rank: 0, message };
            (
                Some(serde_json::to_vec(&shared).map_err(encode_error)?),
                Some(Err(e)),
            )
        }
        // the broadcast is collective: a failed rank takes part before it returns its error
        (_, Err(e)) => (None, Some(Err(e))),
        (_, Ok(_)) => (None, None),
    };
    let shared = exec.broadcast(bytes)?;
    if let Some(mine) = mine {
        return mine;
    }
    let shared: std::result::Result<Vec<T>, String> =
        serde_json::from_slice(&shared).map_err(|e| RunnerError::Distribution {
            rank: 0,
            message: format!("cannot decode the shared results: {e}"),
        })?;
    shared.map_err(|message| RunnerError::Distribution {
        rank: 0,
        message: format!("a job failed: {message}"),
    })
}

/// The processes this program was started as: the MPI world when built with the `mpi` feature
/// (one rank when not started by `mpirun`), one process otherwise.
pub fn world() -> Result<Box<dyn Executor>> {
    #[cfg(feature = "mpi")]
    {
        Ok(Box::new(MpiWorld::initialize()?))
    }
    #[cfg(not(feature = "mpi"))]
    {
        Ok(Box::new(SingleProcess))
    }
}

#[cfg(feature = "mpi")]
pub use mpi_world::MpiWorld;

#[cfg(feature = "mpi")]
mod mpi_world;

#[cfg(test)]
mod tests {
    use super::*;
    use mesodem_calibration::CalibrationError;

    /// A deterministic job with real floating-point work: the trapezoidal integral of
    /// sin on [0, j] with 1000 panels, whose exact value is 1 − cos j.
    fn job(j: usize) -> Result<f64> {
        let (n, b) = (1000, j as f64);
        let h = b / f64::from(n);
        let inner: f64 = (1..n).map(|i| (f64::from(i) * h).sin()).sum();
        Ok(h * (0.5 * (0.0f64.sin() + b.sin()) + inner))
    }

    fn labels(n: usize) -> Vec<String> {
        (0..n).map(|j| format!("job {j}")).collect()
    }

    /// Every rank's payload, as `R` processes would make them, then rank 0's assembly.
    fn simulated<T, F>(ranks: usize, n: usize, run: F) -> Result<Vec<T>>
    where
        T: Serialize + DeserializeOwned + Send,
        F: Fn(usize) -> Result<T> + Sync,
    {
        let payloads = (0..ranks)
            .map(|r| run_local(r, ranks, n, &run))
            .collect::<Result<Vec<_>>>()?;
        assemble(&payloads, &labels(n))
    }

    #[test]
    fn round_robin_covers_every_job_once() {
        for ranks in 1..6 {
            let mut seen: Vec<usize> = (0..ranks).flat_map(|r| jobs_of(r, 11, ranks)).collect();
            seen.sort_unstable();
            assert_eq!(seen, (0..11).collect::<Vec<_>>());
        }
    }

    #[test]
    fn gathered_results_are_bitwise_those_of_one_process_for_any_rank_count() {
        let one = distribute(&SingleProcess, &labels(13), job)
            .unwrap()
            .unwrap();
        for (j, v) in one.iter().enumerate() {
            // the trapezoidal rule's error bound h²/12·(b − a)·max|sin''| ≤ j³/12e6
            let exact = 1.0 - (j as f64).cos();
            assert!((v - exact).abs() <= (j as f64).powi(3) / 12e6 + 1e-15);
        }
        for ranks in 2..6 {
            let many: Vec<f64> = simulated(ranks, 13, job).unwrap();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&many), bits(&one), "{ranks} ranks");
        }
    }

    #[test]
    fn a_failed_job_is_named_with_its_rank_and_the_others_still_arrive() {
        let run = |j: usize| {
            if j == 7 || j == 9 {
                Err(CalibrationError::NoPeak {
                    protocol: "flexure",
                }
                .into())
            } else {
                job(j)
            }
        };
        let err = simulated::<f64, _>(3, 10, run).unwrap_err();
        match err {
            RunnerError::RunFailed { run, rank, message } => {
                assert_eq!((run.as_str(), rank), ("job 7", 1));
                assert!(
                    message.contains("flexure run recorded no peak"),
                    "{message}"
                );
            }
            e => panic!("unexpected {e:?}"),
        }
    }

    /// Every rank of a shared distribution gets the one-process results, bit for bit.
    #[test]
    fn shared_results_reach_every_rank_bitwise() {
        let one = distribute(&SingleProcess, &labels(13), job)
            .unwrap()
            .unwrap();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for ranks in 1..5 {
            let all = ThreadRanks::run(ranks, |exec| {
                assert_eq!(exec.ranks(), ranks);
                // two phases, the second built on the first (as the study's extras are)
                let first = distribute_to_all(exec, &labels(13), job).unwrap();
                let second = distribute_to_all(exec, &labels(3), |j| Ok(first[j] * 2.0)).unwrap();
                (first, second)
            });
            assert_eq!(all.len(), ranks);
            for (first, second) in &all {
                assert_eq!(bits(first), bits(&one), "{ranks} ranks");
                assert_eq!(
                    bits(second),
                    bits(&[2.0 * one[0], 2.0 * one[1], 2.0 * one[2]])
                );
            }
        }
    }

    /// A failed job stops every rank: rank 0 with the failure naming the run, the others
    /// quoting it.
    #[test]
    fn a_failed_shared_job_stops_every_rank() {
        let run = |j: usize| {
            if j == 4 {
                Err(CalibrationError::NoPeak {
                    protocol: "tension",
                }
                .into())
            } else {
                job(j)
            }
        };
        let all = ThreadRanks::run(3, |exec| distribute_to_all(exec, &labels(6), run));
        match &all[0] {
            Err(RunnerError::RunFailed { run, rank, .. }) => {
                assert_eq!((run.as_str(), *rank), ("job 4", 1));
            }
            e => panic!("unexpected {e:?}"),
        }
        for r in &all[1..] {
            match r {
                Err(RunnerError::Distribution { message, .. }) => {
                    assert!(message.contains("job 4"), "{message}");
                }
                e => panic!("unexpected {e:?}"),
            }
        }
    }

    /// A result that cannot be encoded (`Poison`) on rank 1: rank 1 still takes part in the
    /// gather and the broadcast, so no rank waits for ever, and every rank gets the error.
    #[test]
    fn a_rank_whose_results_cannot_be_encoded_does_not_leave_the_others_waiting() {
        #[derive(Debug, serde::Deserialize)]
        enum Value {
            Fine(u64),
            Poison,
        }
        impl Serialize for Value {
            fn serialize<S: serde::Serializer>(
                &self,
                s: S,
            ) -> std::result::Result<S::Ok, S::Error> {
                match self {
                    Value::Fine(v) => s.serialize_newtype_variant("Value", 0, "Fine", v),
                    Value::Poison => Err(serde::ser::Error::custom("poisoned result")),
                }
            }
        }
        let run = |j: usize| {
            Ok(if j == 1 {
                Value::Poison
            } else {
                Value::Fine(j as u64)
            })
        };
        let all = ThreadRanks::run(2, |exec| distribute_to_all(exec, &labels(4), run));
        assert_eq!(all.len(), 2);
        for (rank, r) in all.iter().enumerate() {
            let message = match r {
                Err(
                    RunnerError::RunFailed { message, .. }
                    | RunnerError::Distribution { message, .. },
                ) => message,
                e => panic!("rank {rank}: unexpected {e:?}"),
            };
            assert!(
                message.contains("poisoned result"),
                "rank {rank}: {message}"
            );
        }
    }

    #[test]
    fn a_payload_with_a_foreign_or_missing_job_is_refused() {
        let mut payloads: Vec<Vec<u8>> = (0..2).map(|r| run_local(r, 2, 4, job).unwrap()).collect();
        // rank 1 claims rank 0's jobs
        payloads[1] = payloads[0].clone();
        let e = assemble::<f64>(&payloads, &labels(4)).unwrap_err();
        assert!(
            matches!(e, RunnerError::Distribution { rank: 1, .. }),
            "{e:?}"
        );
        // rank 1 sends nothing
        payloads[1] = b"[]".to_vec();
        let e = assemble::<f64>(&payloads, &labels(4)).unwrap_err();
        assert!(
            matches!(e, RunnerError::Distribution { rank: 1, .. }),
            "{e:?}"
        );
        payloads[1] = b"not json".to_vec();
        assert!(assemble::<f64>(&payloads, &labels(4)).is_err());
    }
}
