//! [`GridComm`]: a communicator whose ranks form a Pₓ × P_y grid of cells, the way to choose
//! cells instead of slabs (docs/scale-out.md, "Decomposition"; the idea of MPI's Cartesian
//! communicators, which carry their dimensions).
//!
//! A decomposed scene cuts the specimen to its communicator's [`RankComm::grid`]: slabs along
//! x for a plain communicator, Pₓ × P_y cells ([`super::Cells`]) for `GridComm::new(comm,
//! CellGrid::cells(Pₓ, P_y))`. Everything else goes to the wrapped communicator unchanged,
//! so every caller generic over [`RankComm`] (the decomposed protocols, checkpoint restores,
//! a decomposition of another scene on the same ranks through
//! [`super::DecomposedScene::into_comm`]) runs on cells without a change.

use super::{CellGrid, RankComm};
use crate::SceneError;

/// A communicator with the grid of cells its ranks form (module doc).
#[derive(Debug)]
pub struct GridComm<C> {
    comm: C,
    grid: CellGrid,
}

impl<C: RankComm> GridComm<C> {
    /// `comm` with its ranks as `grid`'s cells, rank c · P_y + r the cell of column c and
    /// row r ([`CellGrid::rank`]).
    ///
    /// Errors: [`SceneError::CellGrid`] when Pₓ · P_y is not `comm`'s rank count.
    pub fn new(comm: C, grid: CellGrid) -> Result<Self, SceneError> {
        check_grid(grid, comm.ranks())?;
        Ok(Self { comm, grid })
    }

    /// The communicator, its grid given up.
    pub fn into_inner(self) -> C {
        self.comm
    }
}

/// `Ok` when `grid` has one cell for each of `ranks` ranks: [`SceneError::CellGrid`]
/// otherwise.
pub(super) fn check_grid(grid: CellGrid, ranks: usize) -> Result<(), SceneError> {
    if grid.ranks() == Some(ranks) {
        return Ok(());
    }
    Err(SceneError::CellGrid {
        columns: grid.columns,
        rows: grid.rows,
        limit: ranks,
        reason: "a grid needs one cell for each rank of the communicator",
    })
}

impl<C: RankComm> RankComm for GridComm<C> {
    fn rank(&self) -> usize {
        self.comm.rank()
    }

    fn ranks(&self) -> usize {
        self.comm.ranks()
    }

    fn exchange(
        &mut self,
        peers: &[usize],
        send: Vec<Vec<u8>>,
    ) -> Result<Vec<Vec<u8>>, SceneError> {
        self.comm.exchange(peers, send)
    }

    fn all_gather(&mut self, bytes: &[u8]) -> Result<Vec<Vec<u8>>, SceneError> {
        self.comm.all_gather(bytes)
    }

    fn grid(&self) -> CellGrid {
        self.grid
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ThreadComm;

    #[test]
    fn a_grid_needs_one_cell_per_rank() {
        let out = ThreadComm::run(4, |comm| {
            let plain = comm.grid();
            let grid = GridComm::new(comm, CellGrid::cells(2, 2)).unwrap();
            (plain, grid.grid(), grid.rank())
        })
        .unwrap();
        for (rank, (plain, grid, r)) in out.into_iter().enumerate() {
            assert_eq!(plain, CellGrid::slabs(4));
            assert_eq!(grid, CellGrid::cells(2, 2));
            assert_eq!(r, rank);
        }
        let refused =
            ThreadComm::run(4, |comm| GridComm::new(comm, CellGrid::cells(3, 2)).err()).unwrap();
        for e in refused {
            assert!(matches!(
                e,
                Some(SceneError::CellGrid {
                    columns: 3,
                    rows: 2,
                    limit: 4,
                    ..
                })
            ));
        }
    }
}
