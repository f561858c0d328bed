//! Cell-list neighbour search with a Verlet skin (Allen & Tildesley 1987, §5.3).
//!
//! Cells are squares of side h ≥ 2·R_max + margin over the bounding box of the current
//! positions, so every pair with |x_i − x_j| ≤ R_i + R_j + margin lies in the same or in
//! adjacent cells. Cell ids are row-major (`cx + nx·cy`) and particles are counting-sorted by
//! cell, so a rebuild is O(N + cells) and deterministic. If the box is so large that there
//! would be more than max(4N, 64) cells (a particle far away from the rest), h grows until
//! there are not: the search stays correct, only denser.

use mesodem_core::{Real, Vec2};

/// A reusable cell list. [`NeighbourGrid::pairs`] returns every candidate pair, sorted.
#[derive(Debug, Clone, Default)]
pub struct NeighbourGrid {
    cell_start: Vec<u32>,
    sorted: Vec<u32>,
    cell_of: Vec<u32>,
    scratch: Vec<u32>,
    nx: usize,
    ny: usize,
    h: Real,
    origin: Vec2,
}

impl NeighbourGrid {
    /// An empty grid.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Cell side of the last build (m).
    #[must_use]
    pub fn cell_size(&self) -> Real {
        self.h
    }

    /// Number of cells (nx, ny) of the last build.
    #[must_use]
    pub fn cells(&self) -> (usize, usize) {
        (self.nx, self.ny)
    }

    /// Writes into `out` every pair (i, j), i < j, with |x_i − x_j| ≤ R_i + R_j + `margin`,
    /// sorted by (i, j); `margin` ≥ 0. A non-finite position pairs with nothing. O(N·k) for k
    /// candidates per particle; allocation-free once the buffers have grown.
    pub fn pairs(
        &mut self,
        positions: &[Vec2],
        radii: &[Real],
        margin: Real,
        out: &mut Vec<(u32, u32)>,
    ) {
        out.clear();
        let n = positions.len();
        if n < 2 {
            return;
        }
        // bounding box of the finite positions (a non-finite one lands in an edge cell and,
        // failing every distance test, pairs with nothing)
        let (mut lo, mut hi) = (Vec2::splat(Real::INFINITY), Vec2::splat(Real::NEG_INFINITY));
        let mut r_max: Real = 0.0;
        for (x, &r) in positions.iter().zip(radii) {
            if x.is_finite() {
                lo = lo.min(*x);
                hi = hi.max(*x);
            }
            r_max = r_max.max(r);
        }
        if lo.x > hi.x {
            (lo, hi) = (Vec2::ZERO, Vec2::ZERO);
        }
        let ext = hi - lo;
        let mut h = (2.0 * r_max + margin).max(Real::MIN_POSITIVE);
        let cap = (4 * n).max(64) as Real;
        let count = |h: Real| ((ext.x / h).floor() + 1.0) * ((ext.y / h).floor() + 1.0);
        while count(h) > cap {
            h *= 1.5;
        }
        self.h = h;
        self.origin = lo;
        self.nx = (ext.x / h).floor() as usize + 1;
        self.ny = (ext.y / h).floor() as usize + 1;
        let cells = self.nx * self.ny;
        // counting sort by cell
        self.cell_of.clear();
        self.cell_start.clear();
        self.cell_start.resize(cells + 1, 0);
        for x in positions {
            let c = self.cell_index(*x);
            self.cell_of.push(c as u32);
            self.cell_start[c + 1] += 1;
        }
        for c in 0..cells {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.sorted.clear();
        self.sorted.resize(n, 0);
        self.scratch.clear();
        self.scratch.extend_from_slice(&self.cell_start[..cells]);
        for (i, &c) in self.cell_of.iter().enumerate() {
            let slot = &mut self.scratch[c as usize];
            self.sorted[*slot as usize] = i as u32;
            *slot += 1;
        }
        // candidates of each i among j > i in the 3×3 block, sorted per i
        let mut near: Vec<u32> = std::mem::take(&mut self.scratch);
        for i in 0..n {
            near.clear();
            let c = self.cell_of[i] as usize;
            let (cx, cy) = (c % self.nx, c / self.nx);
            let (xi, ri) = (positions[i], radii[i]);
            for yy in cy.saturating_sub(1)..=(cy + 1).min(self.ny - 1) {
                for xx in cx.saturating_sub(1)..=(cx + 1).min(self.nx - 1) {
                    let cc = xx + self.nx * yy;
                    let (a, b) = (
                        self.cell_start[cc] as usize,
                        self.cell_start[cc + 1] as usize,
                    );
                    for &j in &self.sorted[a..b] {
                        if (j as usize) <= i {
                            continue;
                        }
                        let reach = ri + radii[j as usize] + margin;
                        if (positions[j as usize] - xi).length_squared() <= reach * reach {
                            near.push(j);
                        }
                    }
                }
            }
            near.sort_unstable();
            out.extend(near.iter().map(|&j| (i as u32, j)));
        }
        self.scratch = near;
    }

    fn cell_index(&self, x: Vec2) -> usize {
        let d = (x - self.origin) / self.h;
        let cx = (d.x.floor() as usize).min(self.nx - 1);
        let cy = (d.y.floor() as usize).min(self.ny - 1);
        cx + self.nx * cy
    }
}

/// Every pair (i, j), i < j, with |x_i − x_j| ≤ R_i + R_j + `margin`, sorted, by testing all
/// N(N−1)/2 pairs: the reference for tests of [`NeighbourGrid`].
#[must_use]
pub fn brute_force_pairs(positions: &[Vec2], radii: &[Real], margin: Real) -> Vec<(u32, u32)> {
    let mut out = Vec::new();
    for i in 0..positions.len() {
        for j in i + 1..positions.len() {
            let reach = radii[i] + radii[j] + margin;
            if (positions[j] - positions[i]).length_squared() <= reach * reach {
                out.push((i as u32, j as u32));
            }
        }
    }
    out
}
