//! One scene over several ranks (the design of `docs/scale-out.md`): the building blocks.
//!
//! * [`RankComm`]: what the ranks say to each other (a neighbour exchange and an all-gather),
//!   with [`ThreadComm`] (ranks as threads, for tests; no MPI) and `MpiComm` (feature `mpi`).
//! * [`ExactSum`]: fixed-point sums, exact and associative, for the global reductions
//!   ("Sums that stay deterministic").
//! * [`Slabs`]: slabs along x of equal particle counts, ownership by centre
//!   ("Decomposition").

mod exact_sum;
#[cfg(feature = "mpi")]
mod mpi_comm;
mod rank_comm;
mod slabs;
mod thread_comm;

pub use exact_sum::{EXACT_SUM_BYTES, ExactSum, FIXED_POINT_BITS};
#[cfg(feature = "mpi")]
pub use mpi;
#[cfg(feature = "mpi")]
pub use mpi_comm::MpiComm;
pub use rank_comm::RankComm;
pub use slabs::Slabs;
pub use thread_comm::{MAX_THREAD_RANKS, ThreadComm};
