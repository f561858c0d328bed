//! One scene over several ranks: slabs along x or a grid of cells, ghosts, migration, and
//! sums that make every rank count and grid give the same bits (the design of
//! `docs/scale-out.md`; its section names are cited below).
//!
//! A [`DecomposedScene`] is one rank's part of a [`crate::Scene`]. The rules it keeps:
//!
//! * **Slabs or cells, ownership by centre** ("Decomposition"): [`Slabs::equal_counts`] cuts
//!   the specimen along x into slabs of equal particle counts, [`Cells::equal_counts`] into a
//!   Pₓ × P_y grid of columns of equal counts along x by rows of equal counts along y (rank
//!   c · P_y + r for column c, row r), fixed for the run; a rank owns the particles whose
//!   centres lie in its domain and is the only one to integrate them. The communicator names
//!   the grid ([`RankComm::grid`]: slabs unless it is a [`GridComm`]).
//! * **Per-particle ghost widths** ("Ghost layers and their width"): a rank holds, as ghosts,
//!   the neighbours' particles within R_face + Rⱼ + range + skin of its domain (the distance
//!   to a face neighbour's domain perpendicular, to a corner neighbour's Euclidean), R_face
//!   the largest owned radius that can reach that domain (`ghost_layer`), plus the members of
//!   stateful pairs it shares. Between rebuilds the lists are fixed and each step sends only
//!   the ghosts' position, velocity, rotation and spin (48 bytes each).
//! * **Contacts across a face, no reverse communication** ("Contacts across a face,
//!   bonded-joint ownership"): a pair of an owned particle and a ghost is computed on both
//!   ranks from the same bits, body 1 being the smaller global id, so both get the same force
//!   and the same new joint state; each applies the force to its own particle only. The
//!   *owner of record* of a pair is the rank owning body 1: it alone counts the pair's
//!   energies, force, count and breaks.
//! * **Migration at neighbour rebuilds** ("Migration"): the rebuild rule is the plain scene's
//!   (any particle or wall moved more than skin/2), decided on a global maximum; a particle
//!   whose centre left its domain moves to the neighbour (face or corner) that now holds it,
//!   with its state, its stateful contacts and its wall contacts (`decomposed_rebuild`).
//! * **Sums that do not see the partition** ("Sums that stay deterministic"): an owned
//!   particle sums its contact forces in increasing partner global id, then its wall forces in
//!   increasing wall id (the rows of `rank_contacts`); wall reactions, the energy ledger's
//!   terms and the step stats' sums are fixed-point integers ([`ExactSum`]), exact and
//!   associative, reduced with one all-gather per step.
//!
//! What follows: 1, 2, 3 … ranks, as slabs or as cells, give bitwise the same particles,
//! forces, wall reactions, ledger and cracks, for any thread count per rank. Below
//! [`MIN_PARTICLES`](crate::particle_order::MIN_PARTICLES) particles the plain scene keeps
//! the caller's order, its rows are then also in increasing partner id, and the decomposed
//! particles and forces equal the plain [`crate::Scene::step`]'s bit for bit; above it the
//! plain scene sums in its Morton storage order and the two differ by rounding (the plain
//! step is unchanged). Its reactions and ledger always differ from the plain ones by rounding
//! (fixed point against floating-point chunk sums).
//!
//! Communication goes through [`RankComm`]: [`ThreadComm`] runs ranks as threads (tests, no
//! MPI), `MpiComm` over MPI (feature `mpi`).
//!
//! DOF constraints and grips ([`crate::Grips`]) are replicated in global ids and applied by
//! the owners; [`DecomposedScene::total_reaction`] reduces a grip's load cell exactly.
//!
//! Not yet: applied point loads, the strength witness, a rebalance of the domains.

mod cells;
mod decomposed_checkpoint;
mod decomposed_forces;
mod decomposed_gathers;
mod decomposed_rebuild;
mod decomposed_scene;
mod decomposed_step;
mod exact_sum;
mod ghost_layer;
mod grid_comm;
pub mod launch;
#[cfg(feature = "mpi")]
mod mpi_comm;
mod rank_comm;
mod rank_contacts;
mod slabs;
mod step_terms;
mod thread_comm;
mod wire;

pub use cells::{CellGrid, Cells};
pub use decomposed_checkpoint::{DECOMPOSED_STATE_FORMAT, DecomposedState, DecomposedStateOf};
pub use decomposed_scene::{ContactForce, DecomposedCrack, DecomposedScene, RankLaw, RankWalls};
pub use exact_sum::{EXACT_SUM_BYTES, ExactSum, FIXED_POINT_BITS};
pub use ghost_layer::SLACK as GHOST_SLACK;
pub use grid_comm::GridComm;
#[cfg(feature = "mpi")]
pub use mpi;
#[cfg(feature = "mpi")]
pub use mpi_comm::MpiComm;
pub use rank_comm::RankComm;
pub use slabs::Slabs;
pub use thread_comm::{MAX_THREAD_RANKS, ThreadComm};
