//! [`ThreadComm`]: the ranks of a decomposed run as threads of one process, one channel per
//! ordered pair of ranks (the transport of the tests; no MPI needed).
//!
//! Each channel delivers in order, and every rank makes the same sequence of calls, so the
//! k-th message from p to q is the one q expects at its k-th call involving p, as MPI's
//! non-overtaking rule gives. A rank that stops (returns an error or panics) drops its senders,
//! and a rank waiting for it gets [`SceneError::Communication`] instead of hanging.

use std::sync::mpsc::{Receiver, Sender, channel};

use super::RankComm;
use super::rank_comm::{check_exchange, comm_error};
use crate::SceneError;

/// Most ranks [`ThreadComm::world`] starts (one thread each, ranks² channels).
pub const MAX_THREAD_RANKS: usize = 256;

/// One rank of an in-process world ([`ThreadComm::world`], [`ThreadComm::run`]).
#[derive(Debug)]
pub struct ThreadComm {
    rank: usize,
    /// `to[q]`: the channel to rank q (`None` for this rank).
    to: Vec<Option<Sender<Vec<u8>>>>,
    /// `from[q]`: the channel from rank q (`None` for this rank).
    from: Vec<Option<Receiver<Vec<u8>>>>,
}

impl ThreadComm {
    /// The `ranks` communicators of a world, in rank order; each is to be moved to its own
    /// thread. `ranks` in 1..=[`MAX_THREAD_RANKS`].
    pub fn world(ranks: usize) -> Result<Vec<ThreadComm>, SceneError> {
        if ranks == 0 {
            return Err(SceneError::RankCount {
                ranks,
                limit: 1,
                reason: "a world needs at least one rank",
            });
        }
        if ranks > MAX_THREAD_RANKS {
            return Err(SceneError::RankCount {
                ranks,
                limit: MAX_THREAD_RANKS,
                reason: "too many in-process ranks",
            });
        }
        let mut to: Vec<Vec<Option<Sender<Vec<u8>>>>> = (0..ranks)
            .map(|_| (0..ranks).map(|_| None).collect())
            .collect();
        let mut from: Vec<Vec<Option<Receiver<Vec<u8>>>>> = (0..ranks)
            .map(|_| (0..ranks).map(|_| None).collect())
            .collect();
        for p in 0..ranks {
            for q in 0..ranks {
                if p != q {
                    let (s, r) = channel();
                    to[p][q] = Some(s);
                    from[q][p] = Some(r);
                }
            }
        }
        Ok(to
            .into_iter()
            .zip(from)
            .enumerate()
            .map(|(rank, (to, from))| ThreadComm { rank, to, from })
            .collect())
    }

    /// Runs `program` on `ranks` ranks, one scoped thread each, and returns each rank's result
    /// in rank order (what `mpirun -np ranks` does with processes). A panic on a rank is
    /// resumed on the calling thread once every rank has stopped.
    pub fn run<T: Send>(
        ranks: usize,
        program: impl Fn(ThreadComm) -> T + Sync,
    ) -> Result<Vec<T>, SceneError> {
        let world = Self::world(ranks)?;
        let program = &program;
        Ok(std::thread::scope(|scope| {
            let handles: Vec<_> = world
                .into_iter()
                .map(|comm| scope.spawn(move || program(comm)))
                .collect();
            let results: Vec<_> = handles.into_iter().map(|h| h.join()).collect();
            results
                .into_iter()
                .map(|r| r.unwrap_or_else(|e| std::panic::resume_unwind(e)))
                .collect()
        }))
    }

    fn error(&self, message: String) -> SceneError {
        comm_error(self.rank, message)
    }

    fn send(&self, peer: usize, bytes: Vec<u8>) -> Result<(), SceneError> {
        let Some(Some(tx)) = self.to.get(peer) else {
            return Err(self.error(format!("no channel to rank {peer}")));
        };
        tx.send(bytes)
            .map_err(|_| self.error(format!("rank {peer} has stopped")))
    }

    fn receive(&self, peer: usize) -> Result<Vec<u8>, SceneError> {
        let Some(Some(rx)) = self.from.get(peer) else {
            return Err(self.error(format!("no channel from rank {peer}")));
        };
        rx.recv()
            .map_err(|_| self.error(format!("rank {peer} stopped before sending")))
    }
}

impl RankComm for ThreadComm {
    fn rank(&self) -> usize {
        self.rank
    }

    fn ranks(&self) -> usize {
        self.to.len()
    }

    fn exchange(
        &mut self,
        peers: &[usize],
        send: Vec<Vec<u8>>,
    ) -> Result<Vec<Vec<u8>>, SceneError> {
        check_exchange(self.rank, peers, &send)?;
        // sends never block (unbounded channels): send everything, then receive
        for (&p, m) in peers.iter().zip(send) {
            self.send(p, m)?;
        }
        peers.iter().map(|&p| self.receive(p)).collect()
    }

    fn all_gather(&mut self, bytes: &[u8]) -> Result<Vec<Vec<u8>>, SceneError> {
        let n = self.ranks();
        for q in (0..n).filter(|&q| q != self.rank) {
            self.send(q, bytes.to_vec())?;
        }
        (0..n)
            .map(|q| {
                if q == self.rank {
                    Ok(bytes.to_vec())
                } else {
                    self.receive(q)
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn neighbours_exchange_and_everyone_gathers() {
        let out = ThreadComm::run(3, |mut c| {
            let r = c.rank();
            let peers: Vec<usize> = [r.checked_sub(1), (r + 1 < 3).then_some(r + 1)]
                .into_iter()
                .flatten()
                .collect();
            let send: Vec<Vec<u8>> = peers.iter().map(|&p| vec![r as u8, p as u8]).collect();
            let got = c.exchange(&peers, send).unwrap();
            for (&p, m) in peers.iter().zip(&got) {
                assert_eq!(m, &vec![p as u8, r as u8]);
            }
            c.all_gather(&[r as u8; 2]).unwrap()
        })
        .unwrap();
        for g in out {
            assert_eq!(g, vec![vec![0, 0], vec![1, 1], vec![2, 2]]);
        }
    }

    #[test]
    fn a_stopped_rank_is_an_error_not_a_hang() {
        let out = ThreadComm::run(2, |mut c| {
            if c.rank() == 0 {
                return Ok(Vec::new());
            }
            c.all_gather(&[1])
        })
        .unwrap();
        assert!(matches!(
            out[1],
            Err(SceneError::Communication { rank: 1, .. })
        ));
    }

    #[test]
    fn rank_counts_are_checked() {
        assert!(matches!(
            ThreadComm::world(0),
            Err(SceneError::RankCount {
                ranks: 0,
                limit: 1,
                ..
            })
        ));
        assert!(matches!(
            ThreadComm::world(MAX_THREAD_RANKS + 1),
            Err(SceneError::RankCount {
                limit: MAX_THREAD_RANKS,
                ..
            })
        ));
    }
}
