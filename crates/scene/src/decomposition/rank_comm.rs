//! What the ranks of one decomposed run say to each other: a two-call trait, with an
//! in-process implementation ([`super::ThreadComm`], ranks as threads) and an MPI one
//! (`MpiComm`, feature `mpi`).
//!
//! The decomposed step needs two operations (docs/scale-out.md, "Ghost layers and their
//! width", "Migration", "Sums that stay deterministic"):
//!
//! * [`RankComm::exchange`]: each rank sends one message to each of a few peers (its face
//!   neighbours) and receives one from each of them: the ghost states every step, migrants and
//!   ghost lists at a neighbour rebuild;
//! * [`RankComm::all_gather`]: every rank contributes a message and every rank receives all of
//!   them in rank order: the step's exact sums and rebuild flag (one call per step), and the
//!   gathering of results.
//!
//! A communicator also names the grid its ranks form ([`RankComm::grid`]: slabs along x
//! unless it says otherwise, as [`super::GridComm`] does), as an MPI Cartesian communicator
//! carries its dimensions; the decomposition cuts the specimen to that grid.
//!
//! Both are collective in the MPI sense: every rank makes the same sequence of calls, and an
//! `exchange` naming peer q on rank p is matched by an `exchange` naming p on rank q. Messages
//! are bytes; the decomposition encodes them (`wire`).

use super::CellGrid;
use crate::SceneError;

/// Point-to-point and collective communication among the ranks of one decomposed run (see the
/// module doc). Errors are [`SceneError::Communication`]. Not `Send`: an MPI communicator
/// stays on the thread that made it, and the decomposed step calls it only from the thread
/// that steps (never from its rayon workers).
pub trait RankComm {
    /// This rank, in `0..ranks()`.
    fn rank(&self) -> usize;

    /// Number of ranks.
    fn ranks(&self) -> usize;

    /// Sends `send[k]` to rank `peers[k]` and returns the message each `peers[k]` sent to this
    /// rank, in the same order. Every peer must call `exchange` naming this rank, at the same
    /// point of the program; a rank never names itself.
    fn exchange(&mut self, peers: &[usize], send: Vec<Vec<u8>>)
    -> Result<Vec<Vec<u8>>, SceneError>;

    /// Every rank's `bytes`, in rank order (this rank's included). Every rank must call it.
    fn all_gather(&mut self, bytes: &[u8]) -> Result<Vec<Vec<u8>>, SceneError>;

    /// The grid of cells the ranks form (docs/scale-out.md, "Decomposition"): `ranks()`
    /// slabs along x unless the communicator says otherwise ([`super::GridComm`]).
    fn grid(&self) -> CellGrid {
        CellGrid::slabs(self.ranks())
    }
}

/// A borrowed communicator is one: several decomposed runs in turn on the same ranks.
impl<C: RankComm + ?Sized> RankComm for &mut C {
    fn rank(&self) -> usize {
        (**self).rank()
    }

    fn ranks(&self) -> usize {
        (**self).ranks()
    }

    fn exchange(
        &mut self,
        peers: &[usize],
        send: Vec<Vec<u8>>,
    ) -> Result<Vec<Vec<u8>>, SceneError> {
        (**self).exchange(peers, send)
    }

    fn all_gather(&mut self, bytes: &[u8]) -> Result<Vec<Vec<u8>>, SceneError> {
        (**self).all_gather(bytes)
    }

    fn grid(&self) -> CellGrid {
        (**self).grid()
    }
}

/// The [`SceneError::Communication`] of rank `rank`.
pub(super) fn comm_error(rank: usize, message: String) -> SceneError {
    SceneError::Communication { rank, message }
}

/// `Ok` when an [`RankComm::exchange`] on rank `rank` has one message for each peer.
pub(super) fn check_exchange(
    rank: usize,
    peers: &[usize],
    send: &[Vec<u8>],
) -> Result<(), SceneError> {
    if peers.len() == send.len() {
        Ok(())
    } else {
        let message = format!("{} peers but {} messages", peers.len(), send.len());
        Err(comm_error(rank, message))
    }
}
