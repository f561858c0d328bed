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
//! first failure in job order as [`CalibrationError::RunFailed`], naming the run and the rank.
//! Rank 0 alone writes outputs, after every result has arrived, so a failure leaves nothing
//! half written.
//!
//! The wire format is JSON with exact float round trips (`serde_json` `float_roundtrip`): the
//! summaries are JSON already, and it is self-describing, so the internally tagged enums of
//! the presets travel as well. [`Executor`] is the one thing a transport provides;
//! [`SingleProcess`] is the default, `MpiWorld` (feature `mpi`) the MPI one.

use rayon::prelude::*;
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::error::{CalibrationError, Result};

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
}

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
    serde_json::to_vec(&outcomes).map_err(|e| CalibrationError::Distribution {
        rank,
        message: format!("cannot encode the results: {e}"),
    })
}

/// Rank 0's side: decodes every rank's payload (rank order) and puts the results in job order;
/// the first failed job (in job order) becomes [`CalibrationError::RunFailed`] with its label.
pub fn assemble<T: DeserializeOwned>(payloads: &[Vec<u8>], labels: &[String]) -> Result<Vec<T>> {
    let ranks = payloads.len();
    let mut slots: Vec<Option<std::result::Result<T, String>>> =
        (0..labels.len()).map(|_| None).collect();
    for (rank, bytes) in payloads.iter().enumerate() {
        let outcomes: Vec<Outcome<T>> =
            serde_json::from_slice(bytes).map_err(|e| CalibrationError::Distribution {
                rank,
                message: format!("cannot decode the results: {e}"),
            })?;
        for (job, outcome) in outcomes {
            let slot = slots.get_mut(job).filter(|_| owner(job, ranks) == rank);
            let Some(slot) = slot else {
                return Err(CalibrationError::Distribution {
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
            Some(Err(message)) => Err(CalibrationError::RunFailed {
                run: labels[job].clone(),
                rank: owner(job, ranks),
                message,
            }),
            None => Err(CalibrationError::Distribution {
                rank: owner(job, ranks),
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
    let payload = run_local(exec.rank(), exec.ranks(), labels.len(), run)?;
    match exec.gather(payload)? {
        Some(payloads) => assemble(&payloads, labels).map(Some),
        None => Ok(None),
    }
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

/// The rsmpi crate, for programs that exchange their own messages over [`MpiWorld`].
#[cfg(feature = "mpi")]
pub use mpi;

#[cfg(feature = "mpi")]
mod mpi_world {
    use mpi::Threading;
    use mpi::topology::{Communicator, SimpleCommunicator};
    use mpi::traits::{Destination, Source};

    use super::Executor;
    use crate::error::{CalibrationError, Result};

    /// Largest message of one MPI call (counts are C `int`s): payloads go in chunks of this.
    const CHUNK: usize = 1 << 30;

    /// The MPI world communicator (rsmpi). Dropping it finalises MPI. Only the thread that
    /// created it calls MPI (`MPI_THREAD_FUNNELED`); rayon's workers never do.
    pub struct MpiWorld {
        world: SimpleCommunicator,
        // finalises MPI when dropped, after `world`
        _universe: mpi::environment::Universe,
    }

    impl std::fmt::Debug for MpiWorld {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.debug_struct("MpiWorld")
                .field("rank", &self.world.rank())
                .field("size", &self.world.size())
                .finish()
        }
    }

    impl MpiWorld {
        /// Initialises MPI (once per process).
        pub fn initialize() -> Result<Self> {
            let (universe, _level) = mpi::initialize_with_threading(Threading::Funneled)
                .ok_or_else(|| CalibrationError::Distribution {
                    rank: 0,
                    message: "MPI is already initialised in this process".into(),
                })?;
            Ok(Self {
                world: universe.world(),
                _universe: universe,
            })
        }

        /// The world communicator (for programs that exchange their own messages).
        #[must_use]
        pub fn communicator(&self) -> &SimpleCommunicator {
            &self.world
        }
    }

    impl Executor for MpiWorld {
        fn rank(&self) -> usize {
            usize::try_from(self.world.rank()).unwrap_or(0)
        }
        fn ranks(&self) -> usize {
            usize::try_from(self.world.size()).unwrap_or(1)
        }
        fn gather(&self, payload: Vec<u8>) -> Result<Option<Vec<Vec<u8>>>> {
            let size = self.world.size();
            if self.world.rank() != 0 {
                let root = self.world.process_at_rank(0);
                root.send(&(payload.len() as u64));
                for chunk in payload.chunks(CHUNK) {
                    root.send(chunk);
                }
                return Ok(None);
            }
            let mut all = vec![payload];
            for r in 1..size {
                let peer = self.world.process_at_rank(r);
                let (len, _) = peer.receive::<u64>();
                let len = usize::try_from(len).map_err(|_| CalibrationError::Distribution {
                    rank: r as usize,
                    message: format!("announced {len} bytes, more than this machine addresses"),
                })?;
                let mut bytes = Vec::with_capacity(len);
                while bytes.len() < len {
                    let (chunk, _) = peer.receive_vec::<u8>();
                    bytes.extend_from_slice(&chunk);
                }
                all.push(bytes);
            }
            Ok(Some(all))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
                })
            } else {
                job(j)
            }
        };
        let err = simulated::<f64, _>(3, 10, run).unwrap_err();
        match err {
            CalibrationError::RunFailed { run, rank, message } => {
                assert_eq!((run.as_str(), rank), ("job 7", 1));
                assert!(
                    message.contains("flexure run recorded no peak"),
                    "{message}"
                );
            }
            e => panic!("unexpected {e:?}"),
        }
    }

    #[test]
    fn a_payload_with_a_foreign_or_missing_job_is_refused() {
        let mut payloads: Vec<Vec<u8>> = (0..2).map(|r| run_local(r, 2, 4, job).unwrap()).collect();
        // rank 1 claims rank 0's jobs
        payloads[1] = payloads[0].clone();
        let e = assemble::<f64>(&payloads, &labels(4)).unwrap_err();
        assert!(
            matches!(e, CalibrationError::Distribution { rank: 1, .. }),
            "{e:?}"
        );
        // rank 1 sends nothing
        payloads[1] = b"[]".to_vec();
        let e = assemble::<f64>(&payloads, &labels(4)).unwrap_err();
        assert!(
            matches!(e, CalibrationError::Distribution { rank: 1, .. }),
            "{e:?}"
        );
        payloads[1] = b"not json".to_vec();
        assert!(assemble::<f64>(&payloads, &labels(4)).is_err());
    }
}
