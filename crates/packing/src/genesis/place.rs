//! Stage 1 of the genesis: sizes per phase, random placement largest first with bounded
//! overlap, a geometric separation of the deepest overlaps, and Morton order.

use std::time::Instant;

use mesodem_core::{Particles, Phase, Vec2};
use mesodem_scene::NeighbourGrid;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{GenesisParams, GenesisStageRecord};
use crate::error::PackingError;
use crate::{Geometry, Mixture, sample_diameters};

/// Largest overlap over the smaller diameter left by the geometric separation: below the calming
/// limit, since the first dynamic steps push some small disks deeper again.
const SEPARATED_OVERLAP: f64 = 0.1;

/// The particles of `mixture` (the capped mixture of `params`) placed in the outline and
/// separated, in Morton order, with the separation's stage record.
pub(super) fn place_mixture(
    params: &GenesisParams,
    mixture: &Mixture,
) -> Result<(Particles, GenesisStageRecord), PackingError> {
    let g = params.geometry;
    let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
    let solid = params.solid_fraction * g.area();
    let mut disks: Vec<(f64, Phase, f64)> = Vec::new();
    for p in mixture.phases() {
        for d in sample_diameters(
            &p.sizes,
            p.volume_fraction * solid,
            params.sampling,
            &mut rng,
        )? {
            disks.push((0.5 * d, p.phase, p.density));
        }
    }
    disks.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut positions = place(&disks, g, params.placement_attempts, &mut rng);
    let radii: Vec<f64> = disks.iter().map(|d| d.0).collect();
    let separate_t = Instant::now();
    let sweeps = separate_overlaps(&mut positions, &radii, g, SEPARATED_OVERLAP, 2000);
    // neighbours in space become neighbours in memory (spatial_order.rs)
    let mean_d = 2.0 * radii.iter().sum::<f64>() / radii.len().max(1) as f64;
    let order = crate::spatial_order::morton_order(&positions, mean_d);
    let disks: Vec<(f64, Phase, f64)> = order.iter().map(|&k| disks[k]).collect();
    let positions: Vec<Vec2> = order.iter().map(|&k| positions[k]).collect();
    let mut particles = Particles::new(params.thickness);
    for ((r, phase, rho), x) in disks.iter().zip(&positions) {
        particles.push_disk(*x, *r, *rho, *phase)?;
    }
    let record = GenesisStageRecord {
        stage: "geometric separation".into(),
        cycles: sweeps,
        ratio: max_overlap_of(&particles),
        seconds: separate_t.elapsed().as_secs_f64(),
    };
    Ok((particles, record))
}

/// Random placement, largest first, fully inside the outline: of `attempts` uniform candidate
/// spots the one with the smallest overlap relative to the particle's radius is kept (the
/// first spot with none is taken at once). A uniform cell grid keeps it O(N).
fn place<R: Rng>(
    disks: &[(f64, Phase, f64)],
    g: Geometry,
    attempts: u32,
    rng: &mut R,
) -> Vec<Vec2> {
    let rmax = disks.iter().map(|d| d.0).fold(0.0, f64::max);
    let rmin = disks.iter().map(|d| d.0).fold(f64::INFINITY, f64::min);
    // cells sized for the small particles; large ones are registered in every cell they cover
    let cell = (4.0 * rmin).max(rmax / 8.0);
    let nx = ((g.width / cell).ceil() as usize).max(1);
    let ny = ((g.height / cell).ceil() as usize).max(1);
    let mut grid: Vec<Vec<u32>> = vec![Vec::new(); nx * ny];
    let cell_of = |x: f64, y: f64| {
        let cx = ((x / cell) as usize).min(nx - 1);
        let cy = ((y / cell) as usize).min(ny - 1);
        (cx, cy)
    };
    let mut out: Vec<Vec2> = Vec::with_capacity(disks.len());
    for (k, &(r, _, _)) in disks.iter().enumerate() {
        let mut best = (f64::INFINITY, Vec2::new(0.5 * g.width, 0.5 * g.height));
        for _ in 0..attempts {
            let x = Vec2::new(
                r + rng.r#gen::<f64>() * (g.width - 2.0 * r),
                r + rng.r#gen::<f64>() * (g.height - 2.0 * r),
            );
            let reach = r + rmax;
            let (x0, y0) = cell_of((x.x - reach).max(0.0), (x.y - reach).max(0.0));
            let (x1, y1) = cell_of(x.x + reach, x.y + reach);
            let mut overlap = 0.0f64;
            for cy in y0..=y1 {
                for cx in x0..=x1 {
                    for &o in &grid[cy * nx + cx] {
                        let o = o as usize;
                        let d = (out[o] - x).length();
                        overlap = overlap.max((r + disks[o].0 - d) / r);
                    }
                }
            }
            if overlap < best.0 {
                best = (overlap, x);
            }
            if overlap <= 0.0 {
                break;
            }
        }
        let x = best.1;
        let (x0, y0) = cell_of((x.x - r).max(0.0), (x.y - r).max(0.0));
        let (x1, y1) = cell_of(x.x + r, x.y + r);
        for cy in y0..=y1 {
            for cx in x0..=x1 {
                grid[cy * nx + cx].push(k as u32);
            }
        }
        out.push(x);
    }
    out
}

/// Geometric overlap reduction before any dynamics (a Jacobi projection, as in position-based
/// dynamics, Müller et al. 2007; CHOSEN, `docs/theory.md §"Genesis"`, step 2): each sweep pushes
/// every overlapping pair apart along its centre line by half its overlap δ, shared in inverse
/// proportion to the disks' areas (the small disk moves), sums the pushes, moves the disks and
/// keeps them inside the outline; until the largest δ/(2R_min) is ≤ `limit` or after `max_sweeps`.
/// Placement at a high solid fraction leaves late, small disks deep inside others; removing that
/// overlap by calming (steps of a few hundred nanoseconds with the velocities zeroed) costs
/// thousands of cycles, by projection a few dozen sweeps. Returns the sweeps made.
fn separate_overlaps(
    x: &mut [Vec2],
    radii: &[f64],
    g: Geometry,
    limit: f64,
    max_sweeps: u64,
) -> u64 {
    let mut grid = NeighbourGrid::new();
    let mut pairs = Vec::new();
    let mut push = vec![Vec2::ZERO; x.len()];
    for sweep in 0..max_sweeps {
        grid.pairs(x, radii, 0.0, &mut pairs);
        push.fill(Vec2::ZERO);
        let mut worst: f64 = 0.0;
        for &(i, j) in &pairs {
            let (i, j) = (i as usize, j as usize);
            let (ri, rj) = (radii[i], radii[j]);
            let d = x[j] - x[i];
            let l = d.length();
            let overlap = ri + rj - l;
            if overlap <= 0.0 {
                continue;
            }
            worst = worst.max(overlap / (2.0 * ri.min(rj)));
            // coincident centres: split along x
            let n = if l > 0.0 { d / l } else { Vec2::X };
            let (ai, aj) = (ri * ri, rj * rj);
            push[i] -= n * (0.5 * overlap * aj / (ai + aj));
            push[j] += n * (0.5 * overlap * ai / (ai + aj));
        }
        if worst <= limit {
            return sweep;
        }
        for (k, xk) in x.iter_mut().enumerate() {
            let r = radii[k];
            let moved = *xk + push[k];
            *xk = Vec2::new(
                moved.x.clamp(r, g.width - r),
                moved.y.clamp(r, g.height - r),
            );
        }
    }
    max_sweeps
}

/// Largest overlap over the smaller diameter of any two disks of `p` (0 when none touch).
fn max_overlap_of(p: &Particles) -> f64 {
    let mut pairs = Vec::new();
    NeighbourGrid::new().pairs(&p.position, &p.radius, 0.0, &mut pairs);
    pairs.iter().fold(0.0, |m: f64, &(i, j)| {
        let (i, j) = (i as usize, j as usize);
        let overlap = p.radius[i] + p.radius[j] - (p.position[j] - p.position[i]).length();
        m.max(overlap / (2.0 * p.radius[i].min(p.radius[j])))
    })
}
