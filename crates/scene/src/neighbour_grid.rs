//! Cell-list neighbour search with a Verlet skin (Allen & Tildesley 1987, §5.3), for
//! polydisperse disks.
//!
//! Cells are squares of side h = 2·R₉₀ + margin (R₉₀ the 90th percentile of the radii) over
//! the bounding box of the current positions; each particle sits in the cell of its centre.
//! A pair is found once, from its larger member i (radii ordered by (R, index)): every j with
//! R_j ≤ R_i and |x_i − x_j| ≤ R_i + R_j + margin has its centre within 2R_i + margin of
//! x_i, so i scans only the cells that square covers. Small particles scan a 3×3 block, the
//! few large ones a wider one, and a 40:1 size ratio costs no more than a monodisperse set
//! (a single grid sized for the largest disk would put thousands of small ones in a cell).
//! Cell ids are row-major (`cx + nx·cy`) and particles are counting-sorted by cell, so a
//! rebuild is O(N + cells) plus the sort of the pairs, and deterministic. If the box is so
//! large that there would be more than max(4N, 64) cells (a particle far away from the
//! rest), h grows until there are not: the search stays correct, only denser.

use mesodem_core::{Real, Vec2};

/// A reusable cell list. [`NeighbourGrid::pairs`] returns every candidate pair, sorted.
#[derive(Debug, Clone, Default)]
pub struct NeighbourGrid {
    cell_start: Vec<u32>,
    sorted: Vec<u32>,
    cell_of: Vec<u32>,
    scratch: Vec<u32>,
    radii_scratch: Vec<Real>,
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
        for x in positions {
            if x.is_finite() {
                lo = lo.min(*x);
                hi = hi.max(*x);
            }
        }
        if lo.x > hi.x {
            (lo, hi) = (Vec2::ZERO, Vec2::ZERO);
        }
        // R₉₀ by selection, O(N)
        self.radii_scratch.clear();
        self.radii_scratch.extend_from_slice(radii);
        let k90 = (9 * (n - 1)) / 10;
        let (_, r90, _) = self
            .radii_scratch
            .select_nth_unstable_by(k90, Real::total_cmp);
        let ext = hi - lo;
        let mut h = (2.0 * *r90 + margin).max(Real::MIN_POSITIVE);
        if !h.is_finite() {
            h = Real::MAX;
        }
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
        // each pair from its larger member: j smaller than i in the (R, index) order
        let smaller = |j: usize, i: usize| match radii[j].total_cmp(&radii[i]) {
            std::cmp::Ordering::Less => true,
            std::cmp::Ordering::Equal => j < i,
            std::cmp::Ordering::Greater => false,
        };
        for i in 0..n {
            let (xi, ri) = (positions[i], radii[i]);
            if !xi.is_finite() {
                continue;
            }
            let reach = 2.0 * ri + margin;
            let (x0, y0) = self.cell_coords(xi - Vec2::splat(reach));
            let (x1, y1) = self.cell_coords(xi + Vec2::splat(reach));
            for yy in y0..=y1 {
                for xx in x0..=x1 {
                    let cc = xx + self.nx * yy;
                    let (a, b) = (
                        self.cell_start[cc] as usize,
                        self.cell_start[cc + 1] as usize,
                    );
                    for &j in &self.sorted[a..b] {
                        let j = j as usize;
                        if !smaller(j, i) {
                            continue;
                        }
                        let reach = ri + radii[j] + margin;
                        if (positions[j] - xi).length_squared() <= reach * reach {
                            out.push((i.min(j) as u32, i.max(j) as u32));
                        }
                    }
                }
            }
        }
        out.sort_unstable();
    }

    /// Cell column and row of the point `x`, clamped to the grid.
    fn cell_coords(&self, x: Vec2) -> (usize, usize) {
        let d = (x - self.origin) / self.h;
        let cx = (d.x.floor().max(0.0) as usize).min(self.nx - 1);
        let cy = (d.y.floor().max(0.0) as usize).min(self.ny - 1);
        (cx, cy)
    }

    fn cell_index(&self, x: Vec2) -> usize {
        let (cx, cy) = self.cell_coords(x);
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
