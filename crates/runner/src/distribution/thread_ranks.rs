//! [`ThreadRanks`]: R ranks as threads of one process, exchanging payloads through shared
//! memory (the transport of the multi-rank tests).

use mesodem_scene::{RankComm, ThreadComm};

use super::Executor;
use crate::error::{Result, RunnerError};

/// `ranks` ranks as threads of this process, exchanging their payloads through shared
/// memory: what `mpirun -np ranks` does with processes, for tests of the multi-rank paths.
/// [`ThreadRanks::run`] starts them.
#[derive(Debug)]
pub struct ThreadRanks {
    rank: usize,
    shared: std::sync::Arc<RankExchange>,
}

#[derive(Debug)]
struct RankExchange {
    ranks: usize,
    barrier: std::sync::Barrier,
    slots: std::sync::Mutex<Vec<Option<Vec<u8>>>>,
    /// Each rank's communicator of its run group, while [`Executor::run_group`] hands them out.
    groups: std::sync::Mutex<Vec<Option<ThreadComm>>>,
}

impl ThreadRanks {
    /// Runs `program` on `ranks` ranks (one thread each, `ranks` ≥ 1) and returns each rank's
    /// result, in rank order. Every rank must make the same collective calls in the same
    /// order, as under MPI.
    pub fn run<T: Send>(ranks: usize, program: impl Fn(&dyn Executor) -> T + Sync) -> Vec<T> {
        let ranks = ranks.max(1);
        let shared = std::sync::Arc::new(RankExchange {
            ranks,
            barrier: std::sync::Barrier::new(ranks),
            slots: std::sync::Mutex::new(vec![None; ranks]),
            groups: std::sync::Mutex::new(Vec::new()),
        });
        std::thread::scope(|scope| {
            let handles: Vec<_> = (0..ranks)
                .map(|rank| {
                    let me = ThreadRanks {
                        rank,
                        shared: shared.clone(),
                    };
                    let program = &program;
                    scope.spawn(move || program(&me))
                })
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
                .collect()
        })
    }

    fn slots(&self) -> std::sync::MutexGuard<'_, Vec<Option<Vec<u8>>>> {
        self.shared
            .slots
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }
}

impl Executor for ThreadRanks {
    fn rank(&self) -> usize {
        self.rank
    }
    fn ranks(&self) -> usize {
        self.shared.ranks
    }
    fn gather(&self, payload: Vec<u8>) -> Result<Option<Vec<Vec<u8>>>> {
        self.slots()[self.rank] = Some(payload);
        self.shared.barrier.wait();
        let all = (self.rank == 0).then(|| {
            let mut slots = self.slots();
            slots
                .iter_mut()
                .map(|s| s.take().unwrap_or_default())
                .collect()
        });
        self.shared.barrier.wait();
        Ok(all)
    }
    /// In-process communicators ([`ThreadComm`]) of `ranks_per_run` consecutive ranks, made
    /// by rank 0 for every group and handed out.
    fn run_group(&self, ranks_per_run: usize) -> Result<Box<dyn RankComm>> {
        let n = ranks_per_run.max(1);
        let lock = || {
            self.shared
                .groups
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
        };
        if self.rank == 0 {
            let mut comms = Vec::new();
            for _ in 0..self.shared.ranks / n {
                let world = ThreadComm::world(n).map_err(|e| RunnerError::Distribution {
                    rank: 0,
                    message: e.to_string(),
                })?;
                comms.extend(world.into_iter().map(Some));
            }
            *lock() = comms;
        }
        self.shared.barrier.wait();
        let mine = lock().get_mut(self.rank).and_then(Option::take);
        mine.map(|c| Box::new(c) as Box<dyn RankComm>)
            .ok_or_else(|| RunnerError::Distribution {
                rank: self.rank,
                message: format!("no run group of {n} for this rank"),
            })
    }
    fn broadcast(&self, payload: Option<Vec<u8>>) -> Result<Vec<u8>> {
        if self.rank == 0 {
            self.slots()[0] = payload;
        }
        self.shared.barrier.wait();
        let bytes = self.slots()[0].clone().unwrap_or_default();
        self.shared.barrier.wait();
        if self.rank == 0 {
            self.slots()[0] = None;
        }
        Ok(bytes)
    }
}
