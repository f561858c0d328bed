//! [`MpiComm`]: the ranks of a decomposed run as MPI processes (feature `mpi`, rsmpi).
//!
//! `exchange` posts one non-blocking send per peer (`MPI_Isend`), then receives one message from
//! each peer in turn (`MPI_Mprobe` + `MPI_Mrecv`, any length), then waits for the sends: no
//! ordering between the peers can deadlock. `all_gather` gathers the lengths (`MPI_Allgather`)
//! and then the bytes (`MPI_Allgatherv`). Messages travel under one tag in a communicator the
//! decomposition owns, so MPI's non-overtaking rule matches them call by call. Only the thread
//! that owns the communicator calls MPI (`MPI_THREAD_FUNNELED` suffices); rayon's workers never
//! do.
//!
//! An error on one rank (a failed rebuild, say) leaves the others waiting in their next call:
//! an MPI program should abort the world when a rank returns an error
//! (`world.abort(1)`), as `mpirun` expects.

use mpi::datatype::PartitionMut;
use mpi::topology::{Communicator, SimpleCommunicator};
use mpi::traits::{CommunicatorCollectives, Destination, Source};

use super::RankComm;
use super::rank_comm::{check_exchange, comm_error};
use crate::SceneError;

/// The tag of every message of the decomposition.
const TAG: mpi::Tag = 30;

/// One rank of an MPI world, over a duplicate of the communicator it was given (so the
/// decomposition's messages never meet the program's own).
pub struct MpiComm {
    comm: SimpleCommunicator,
}

impl std::fmt::Debug for MpiComm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MpiComm")
            .field("rank", &self.comm.rank())
            .field("size", &self.comm.size())
            .finish()
    }
}

impl MpiComm {
    /// The decomposition's communicator: a duplicate of `comm` (collective over `comm`).
    #[must_use]
    pub fn new(comm: &SimpleCommunicator) -> Self {
        Self {
            comm: comm.duplicate(),
        }
    }

    fn error(&self, message: String) -> SceneError {
        comm_error(self.rank(), message)
    }

    /// `len` as an MPI count, or an error naming the limit.
    fn count(&self, len: usize) -> Result<mpi::Count, SceneError> {
        mpi::Count::try_from(len).map_err(|_| {
            self.error(format!(
                "a message of {len} bytes exceeds MPI's count limit {}",
                mpi::Count::MAX
            ))
        })
    }
}

impl RankComm for MpiComm {
    fn rank(&self) -> usize {
        usize::try_from(self.comm.rank()).unwrap_or(0)
    }

    fn ranks(&self) -> usize {
        usize::try_from(self.comm.size()).unwrap_or(1)
    }

    fn exchange(
        &mut self,
        peers: &[usize],
        send: Vec<Vec<u8>>,
    ) -> Result<Vec<Vec<u8>>, SceneError> {
        check_exchange(self.rank(), peers, &send)?;
        let size = self.ranks();
        let mut targets = Vec::with_capacity(peers.len());
        for (&p, m) in peers.iter().zip(&send) {
            if p >= size || p == self.rank() {
                return Err(self.error(format!("cannot exchange with rank {p}")));
            }
            self.count(m.len())?;
            // p < size, and the size is an MPI int
            targets.push(self.comm.process_at_rank(p as mpi::Rank));
        }
        let received = mpi::request::scope(|scope| {
            let requests: Vec<_> = targets
                .iter()
                .zip(&send)
                .map(|(t, m)| t.immediate_send_with_tag(scope, &m[..], TAG))
                .collect();
            let received: Vec<Vec<u8>> = targets
                .iter()
                .map(|t| t.receive_vec_with_tag::<u8>(TAG).0)
                .collect();
            for r in requests {
                r.wait();
            }
            received
        });
        Ok(received)
    }

    fn all_gather(&mut self, bytes: &[u8]) -> Result<Vec<Vec<u8>>, SceneError> {
        let n = self.ranks();
        let mine = self.count(bytes.len())?;
        let mut counts: Vec<mpi::Count> = vec![0; n];
        self.comm.all_gather_into(&mine, &mut counts[..]);
        let mut displs: Vec<mpi::Count> = Vec::with_capacity(n);
        let mut total: usize = 0;
        for &c in &counts {
            displs.push(self.count(total)?);
            total += usize::try_from(c).unwrap_or(0);
        }
        self.count(total)?;
        let mut all = vec![0u8; total];
        {
            let mut partition = PartitionMut::new(&mut all[..], &counts[..], &displs[..]);
            self.comm.all_gather_varcount_into(bytes, &mut partition);
        }
        let mut out = Vec::with_capacity(n);
        let mut at = 0;
        for &c in &counts {
            let c = usize::try_from(c).unwrap_or(0);
            out.push(all[at..at + c].to_vec());
            at += c;
        }
        Ok(out)
    }
}
