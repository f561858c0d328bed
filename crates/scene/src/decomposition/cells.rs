//! Cells: the domains of the ranks as a Pₓ × P_y tensor grid, fixed at the start from equal
//! particle counts along x and along y (docs/scale-out.md, "Decomposition").
//!
//! The x faces X₀ < … < X_{Pₓ−2} cut the centres into Pₓ columns of equal counts along x, the
//! y faces Y₀ < … < Y_{P_y−2} into P_y rows of equal counts along y, each exactly as
//! [`Slabs`] cuts (midpoint faces, computed once from the centres). The cell of column c and
//! row r is
//!
//!   X_{c−1} ≤ x < X_c,  Y_{r−1} ≤ y < Y_r   (X₋₁ = Y₋₁ = −∞, X_{Pₓ−1} = Y_{P_y−1} = +∞),
//!
//! so ownership is by centre and a centre on a face goes to the upper cell. **Numbering:**
//! the cell (c, r) is rank c · P_y + r (column-major: the ranks of one column are consecutive
//! and the ranks increase with x, as the slabs' do).
//!
//! **Neighbours** are the up to 8 cells (c ± 1, r ± 1): face and corner neighbours. With every
//! interior column at least `reach` wide and every interior row at least `reach` high
//! (reach = 2 R_max + range + skin, the farthest two candidates can be), two centres in cells
//! that are not neighbours lie more than `reach` apart in x or in y, so every ghost comes
//! from a neighbour ([`Cells::check_width`]).
//!
//! **Distance to a domain.** The distance of a centre p to the cell [x₀, x₁) × [y₀, y₁) is
//!
//!   d = |(dₓ, d_y)|,  dₓ = max(x₀ − pₓ, 0, pₓ − x₁),  d_y = max(y₀ − p_y, 0, p_y − y₁):
//!
//! the perpendicular distance to the face for a face neighbour, the Euclidean distance to the
//! corner for a corner neighbour ([`Cells::distance`]). It is at most the distance from p to
//! any centre in that cell, which is what the per-particle ghost rule needs (`ghost_layer`).
//!
//! **Slabs are the case P_y = 1**, bit for bit: the same faces, owners, neighbours (rank ± 1),
//! distances (|pₓ − face|) and errors as [`Slabs`].

use mesodem_core::{Real, Vec2};
use serde::{Deserialize, Serialize};

use super::Slabs;
use super::slabs::{at_most_one_rank_per_particle, equal_count_faces};
use crate::SceneError;

/// The shape of a cell grid: Pₓ columns along x by P_y rows along y (module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct CellGrid {
    /// Columns Pₓ (along x).
    pub columns: usize,
    /// Rows P_y (along y).
    pub rows: usize,
}

impl CellGrid {
    /// `ranks` slabs along x: `ranks` columns of one row.
    #[must_use]
    pub const fn slabs(ranks: usize) -> Self {
        Self {
            columns: ranks,
            rows: 1,
        }
    }

    /// `columns` × `rows` cells.
    #[must_use]
    pub const fn cells(columns: usize, rows: usize) -> Self {
        Self { columns, rows }
    }

    /// Pₓ · P_y, the ranks the grid needs (`None` when it overflows).
    #[must_use]
    pub fn ranks(&self) -> Option<usize> {
        self.columns.checked_mul(self.rows)
    }

    /// The rank of column `column`, row `row`: column · P_y + row.
    #[must_use]
    pub fn rank(&self, column: usize, row: usize) -> usize {
        column * self.rows + row
    }

    /// The grid itself when it has at least one column and one row; else
    /// [`SceneError::CellGrid`] with limit 1.
    pub fn with_cells(self) -> Result<Self, SceneError> {
        if self.columns == 0 || self.rows == 0 {
            return Err(SceneError::CellGrid {
                columns: self.columns,
                rows: self.rows,
                limit: 1,
                reason: "a cell grid needs at least one column and one row",
            });
        }
        Ok(self)
    }

    /// The (column, row) of `rank` (the inverse of [`CellGrid::rank`]; rows ≥ 1).
    #[must_use]
    pub fn cell(&self, rank: usize) -> (usize, usize) {
        let rows = self.rows.max(1);
        (rank / rows, rank % rows)
    }
}

impl std::str::FromStr for CellGrid {
    type Err = SceneError;

    /// The grid written `PxXPy`, columns by rows (`2x2`, `3x2`; `X` too): `Pₓ × P_y` cells.
    ///
    /// Errors: [`SceneError::CellGridSyntax`] for another form (`3`, `2x`, `2x2x2`, `-1x2`),
    /// [`SceneError::CellGrid`] for no column or no row (`0x2`; limit 1).
    fn from_str(text: &str) -> Result<Self, SceneError> {
        let syntax = || SceneError::CellGridSyntax {
            text: text.to_owned(),
        };
        let (columns, rows) = text.split_once(['x', 'X']).ok_or_else(syntax)?;
        let (columns, rows) = (
            columns.parse().map_err(|_| syntax())?,
            rows.parse().map_err(|_| syntax())?,
        );
        Self::cells(columns, rows).with_cells()
    }
}

/// The faces of a cell decomposition: a partition of x into columns and one of y into rows
/// (module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct Cells {
    /// The columns: faces along x.
    columns: Slabs,
    /// The rows: faces along y (a [`Slabs`] partition of the y coordinate).
    rows: Slabs,
}

impl Cells {
    /// The cells of slabs along x: one row.
    #[must_use]
    pub fn of_slabs(slabs: Slabs) -> Self {
        Self {
            columns: slabs,
            rows: Slabs::single(),
        }
    }

    /// Cells of `grid`'s shape over the centres `positions`, the columns of equal counts along
    /// x and the rows of equal counts along y (module doc). One row gives
    /// [`Slabs::equal_counts`]'s slabs and errors.
    ///
    /// Errors (with more than one row): [`SceneError::CellGrid`] for no column or no row,
    /// [`SceneError::RankCount`] for more cells than particles, [`SceneError::EmptyCell`]
    /// when a cell holds no centre (ties, or a specimen that leaves a corner empty).
    pub fn equal_counts(positions: &[Vec2], grid: CellGrid) -> Result<Self, SceneError> {
        if grid.rows == 1 {
            return Ok(Self::of_slabs(Slabs::equal_counts(
                positions,
                grid.columns,
            )?));
        }
        grid.with_cells()?;
        let ranks = grid.ranks().unwrap_or(usize::MAX);
        at_most_one_rank_per_particle(ranks, positions.len())?;
        let cells = Self {
            columns: Slabs::from_faces(equal_count_faces(
                positions.iter().map(|p| p.x),
                grid.columns,
            )),
            rows: Slabs::from_faces(equal_count_faces(positions.iter().map(|p| p.y), grid.rows)),
        };
        let mut counts = vec![0usize; ranks];
        for &p in positions {
            counts[cells.owner(p)] += 1;
        }
        if let Some(rank) = counts.iter().position(|&c| c == 0) {
            let (column, row) = grid.cell(rank);
            return Err(SceneError::EmptyCell {
                rank,
                column,
                row,
                columns: grid.columns,
                rows: grid.rows,
            });
        }
        Ok(cells)
    }

    /// The grid's shape.
    #[must_use]
    pub fn grid(&self) -> CellGrid {
        CellGrid::cells(self.columns.ranks(), self.rows.ranks())
    }

    /// Number of cells (ranks).
    #[must_use]
    pub fn ranks(&self) -> usize {
        self.columns.ranks() * self.rows.ranks()
    }

    /// The columns (faces along x; the slabs when there is one row).
    #[must_use]
    pub fn columns(&self) -> &Slabs {
        &self.columns
    }

    /// The rows (faces along y).
    #[must_use]
    pub fn rows(&self) -> &Slabs {
        &self.rows
    }

    /// The rank whose cell holds a centre at `p` (a NaN coordinate goes to column or row 0).
    #[must_use]
    pub fn owner(&self, p: Vec2) -> usize {
        self.grid()
            .rank(self.columns.owner(p.x), self.rows.owner(p.y))
    }

    /// The corners (x₀, y₀) and (x₁, y₁) of `rank`'s cell [x₀, x₁) × [y₀, y₁), ±∞ at the
    /// edges of the grid.
    #[must_use]
    pub fn bounds(&self, rank: usize) -> (Vec2, Vec2) {
        let (c, r) = self.grid().cell(rank);
        let lower = Vec2::new(self.columns.lower(c), self.rows.lower(r));
        let upper = Vec2::new(self.columns.upper(c), self.rows.upper(r));
        (lower, upper)
    }

    /// The distance from `p` to `rank`'s cell (module doc): 0 inside, the perpendicular
    /// distance beside a face, the Euclidean distance to the nearest corner beyond one.
    #[must_use]
    pub fn distance(&self, rank: usize, p: Vec2) -> Real {
        let (lower, upper) = self.bounds(rank);
        let dx = gap(p.x, lower.x, upper.x);
        let dy = gap(p.y, lower.y, upper.y);
        // one of them 0 (face neighbours, and every slab) gives the other exactly
        if dy == 0.0 {
            dx
        } else if dx == 0.0 {
            dy
        } else {
            dx.hypot(dy)
        }
    }

    /// The neighbours of `rank`: the cells (c ± 1, r ± 1) that exist, face and corner, in
    /// increasing rank.
    #[must_use]
    pub fn neighbours(&self, rank: usize) -> Vec<usize> {
        let grid = self.grid();
        let (c, r) = grid.cell(rank);
        let near = |k: usize, n: usize| k.saturating_sub(1)..(k + 2).min(n);
        let mut out: Vec<usize> = near(c, grid.columns)
            .flat_map(|cc| near(r, grid.rows).map(move |rr| (cc, rr)))
            .filter(|&cell| cell != (c, r))
            .map(|(cc, rr)| grid.rank(cc, rr))
            .collect();
        out.sort_unstable();
        out
    }

    /// Checks that every interior column is at least `reach` wide and every interior row at
    /// least `reach` high (m), so that every ghost comes from a neighbour (module doc).
    ///
    /// Errors: with one row, [`Slabs::check_width`]'s [`SceneError::SlabTooNarrow`];
    /// otherwise [`SceneError::CellTooNarrow`], naming the column or row.
    pub fn check_width(&self, reach: Real) -> Result<(), SceneError> {
        if self.rows.ranks() == 1 {
            return self.columns.check_width(reach);
        }
        for (line, slabs) in [("column", &self.columns), ("row", &self.rows)] {
            if let Some((index, width)) = slabs.too_narrow(reach) {
                return Err(SceneError::CellTooNarrow {
                    line,
                    index,
                    width,
                    needed: reach,
                });
            }
        }
        Ok(())
    }
}

/// The distance from `v` to the interval [`lo`, `hi`]: `lo − v` below it, `v − hi` above it,
/// 0 inside (NaN for a NaN `v`).
fn gap(v: Real, lo: Real, hi: Real) -> Real {
    if v < lo {
        lo - v
    } else if v > hi {
        v - hi
    } else if v.is_nan() {
        v
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 6 × 4 lattice of centres at (i, j), i in 0..6, j in 0..4.
    fn lattice() -> Vec<Vec2> {
        (0..6)
            .flat_map(|i| (0..4).map(move |j| Vec2::new(f64::from(i), f64::from(j))))
            .collect()
    }

    #[test]
    fn faces_owners_and_column_major_ranks() {
        let c = Cells::equal_counts(&lattice(), CellGrid::cells(3, 2)).unwrap();
        assert_eq!(c.columns().faces(), &[1.5, 3.5]);
        assert_eq!(c.rows().faces(), &[1.5]);
        assert_eq!(c.grid(), CellGrid::cells(3, 2));
        assert_eq!(c.ranks(), 6);
        // rank = column · 2 + row; a centre on a face goes to the upper cell
        let at = |x: f64, y: f64| c.owner(Vec2::new(x, y));
        assert_eq!(
            [
                at(0.0, 0.0),
                at(0.0, 3.0),
                at(1.5, 0.0),
                at(2.0, 1.5),
                at(9.0, -9.0)
            ],
            [0, 1, 2, 3, 4]
        );
        let grid = c.grid();
        for rank in 0..6 {
            let (col, row) = grid.cell(rank);
            assert_eq!(grid.rank(col, row), rank);
        }
        let (lo, hi) = c.bounds(3);
        assert_eq!(
            (lo, hi),
            (Vec2::new(1.5, 1.5), Vec2::new(3.5, f64::INFINITY))
        );
        // every cell holds 4 centres
        let mut counts = [0; 6];
        for p in lattice() {
            counts[c.owner(p)] += 1;
        }
        assert_eq!(counts, [4; 6]);
    }

    #[test]
    fn neighbours_are_the_face_and_corner_cells() {
        let c = Cells::equal_counts(&lattice(), CellGrid::cells(3, 2)).unwrap();
        // (1, 0) sees both rows of columns 0 and 2 and (1, 1) above it
        assert_eq!(c.neighbours(2), vec![0, 1, 3, 4, 5]);
        // the corner (0, 0): (0, 1), (1, 0) and the corner neighbour (1, 1)
        assert_eq!(c.neighbours(0), vec![1, 2, 3]);
        assert_eq!(c.neighbours(5), vec![2, 3, 4]);
        let full = Cells::equal_counts(&lattice(), CellGrid::cells(3, 3)).unwrap();
        assert_eq!(full.neighbours(4), vec![0, 1, 2, 3, 5, 6, 7, 8]);
        let one = Cells::equal_counts(&lattice(), CellGrid::cells(1, 1)).unwrap();
        assert!(one.neighbours(0).is_empty());
    }

    #[test]
    fn distances_are_perpendicular_to_faces_and_euclidean_to_corners() {
        let c = Cells::equal_counts(&lattice(), CellGrid::cells(3, 2)).unwrap();
        let p = Vec2::new(1.0, 0.5); // in cell (0, 0), rank 0
        assert_eq!(c.distance(0, p).to_bits(), 0.0f64.to_bits());
        // face neighbours: (1, 0) across x = 1.5, (0, 1) across y = 1.5
        assert_eq!(c.distance(2, p).to_bits(), 0.5f64.to_bits());
        assert_eq!(c.distance(1, p).to_bits(), 1.0f64.to_bits());
        // corner neighbour (1, 1): to its corner (1.5, 1.5)
        assert_eq!(c.distance(3, p).to_bits(), 0.5f64.hypot(1.0).to_bits());
        // two columns away, beyond the corner (3.5, 1.5)
        assert_eq!(c.distance(5, p).to_bits(), 2.5f64.hypot(1.0).to_bits());
        assert!(c.distance(2, Vec2::new(f64::NAN, 0.5)).is_nan());
    }

    #[test]
    fn one_row_is_the_slabs_bit_for_bit() {
        let p = lattice();
        let slabs = Slabs::equal_counts(&p, 3).unwrap();
        let c = Cells::equal_counts(&p, CellGrid::slabs(3)).unwrap();
        assert_eq!(c.columns(), &slabs);
        assert!(c.rows().faces().is_empty());
        for &q in &p {
            assert_eq!(c.owner(q), slabs.owner(q.x));
        }
        assert_eq!(c.neighbours(0), vec![1]);
        assert_eq!(c.neighbours(1), vec![0, 2]);
        // the distance to a neighbour's slab is |x − face|
        let q = Vec2::new(2.25, 7.0);
        assert_eq!(
            c.distance(0, q).to_bits(),
            (q.x - slabs.upper(0)).abs().to_bits()
        );
        assert_eq!(
            c.distance(2, q).to_bits(),
            (q.x - slabs.lower(2)).abs().to_bits()
        );
        assert!(matches!(
            Cells::equal_counts(&p, CellGrid::slabs(0)),
            Err(SceneError::RankCount { ranks: 0, .. })
        ));
        assert!(matches!(
            c.check_width(2.5),
            Err(SceneError::SlabTooNarrow { rank: 1, .. })
        ));
    }

    #[test]
    fn bad_grids_empty_and_narrow_cells_are_refused() {
        let p = lattice();
        let refused = |grid| Cells::equal_counts(&p, grid).unwrap_err();
        assert!(matches!(
            refused(CellGrid::cells(0, 2)),
            SceneError::CellGrid {
                columns: 0,
                rows: 2,
                limit: 1,
                ..
            }
        ));
        assert!(matches!(
            refused(CellGrid::cells(3, 0)),
            SceneError::CellGrid { limit: 1, .. }
        ));
        assert!(matches!(
            refused(CellGrid::cells(5, 5)),
            SceneError::RankCount {
                ranks: 25,
                limit: 24,
                ..
            }
        ));
        assert!(matches!(
            refused(CellGrid::cells(usize::MAX, 2)),
            SceneError::RankCount { limit: 24, .. }
        ));
        // a diagonal: every column and row holds a centre, the off-diagonal cells none
        let diagonal: Vec<Vec2> = (0..4).map(|i| Vec2::splat(f64::from(i))).collect();
        assert!(matches!(
            Cells::equal_counts(&diagonal, CellGrid::cells(2, 2)),
            Err(SceneError::EmptyCell {
                rank: 1,
                column: 0,
                row: 1,
                columns: 2,
                rows: 2
            })
        ));
        // interior column 2 wide, interior row 1 high (3 × 3 cells of the 6 × 4 lattice)
        let c = Cells::equal_counts(&p, CellGrid::cells(3, 3)).unwrap();
        assert!(c.check_width(1.0).is_ok());
        assert!(matches!(
            c.check_width(1.5),
            Err(SceneError::CellTooNarrow {
                line: "row",
                index: 1,
                ..
            })
        ));
        assert!(matches!(
            c.check_width(2.5),
            Err(SceneError::CellTooNarrow {
                line: "column",
                index: 1,
                ..
            })
        ));
    }

    #[test]
    fn grids_are_read_as_columns_by_rows() {
        assert_eq!("2x2".parse::<CellGrid>(), Ok(CellGrid::cells(2, 2)));
        assert_eq!("3X2".parse::<CellGrid>(), Ok(CellGrid::cells(3, 2)));
        assert_eq!("4x1".parse::<CellGrid>(), Ok(CellGrid::slabs(4)));
        for text in ["3", "2x", "x2", "2x2x2", "-1x2", "2 x 2", ""] {
            assert_eq!(
                text.parse::<CellGrid>(),
                Err(SceneError::CellGridSyntax {
                    text: text.to_owned()
                }),
                "{text:?}"
            );
        }
        assert!(matches!(
            "0x2".parse::<CellGrid>(),
            Err(SceneError::CellGrid {
                columns: 0,
                rows: 2,
                limit: 1,
                ..
            })
        ));
        assert!(matches!(
            "3x0".parse::<CellGrid>(),
            Err(SceneError::CellGrid { limit: 1, .. })
        ));
    }
}
