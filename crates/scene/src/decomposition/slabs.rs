//! Slabs along x: the domain of each rank, fixed at the start from equal particle counts
//! (docs/scale-out.md, "Decomposition").
//!
//! The particles are sorted by (x, global id) and cut into `ranks` runs of ⌊N/P⌋ or ⌈N/P⌉;
//! the face between runs k−1 and k is the midpoint of the last centre of one and the first of
//! the next. Ownership is by centre alone, rank k owning `faces[k−1] ≤ x < faces[k]` (the end
//! slabs reach to ∓∞), so centres that tie at a face all go to the upper slab and the counts
//! may differ a little from N/P. The faces stay where they are for the whole run (a rebalance
//! belongs to a checkpoint).

use mesodem_core::{Real, Vec2};

use crate::SceneError;

/// The faces of a slab decomposition along x.
#[derive(Debug, Clone, PartialEq)]
pub struct Slabs {
    /// `ranks − 1` increasing face positions x (m).
    faces: Vec<Real>,
}

/// The `parts − 1` faces that cut the coordinates `values` into runs of equal counts (the
/// module doc): sorted by (value, index), cut after every ⌊k N / parts⌋-th, each face the
/// midpoint of the two centres it separates (the upper one when the midpoint rounds down onto
/// the lower). Needs `1 ≤ parts ≤ N`.
pub(super) fn equal_count_faces(values: impl Iterator<Item = Real>, parts: usize) -> Vec<Real> {
    let mut xs: Vec<(Real, usize)> = values.enumerate().map(|(i, x)| (x, i)).collect();
    xs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let n = xs.len();
    (1..parts)
        .map(|k| {
            let cut = k * n / parts;
            let (lo, hi) = (xs[cut - 1].0, xs[cut].0);
            // the midpoint, kept above `lo` so that `lo` stays below the face
            let mid = 0.5 * (lo + hi);
            if mid > lo { mid } else { hi }
        })
        .collect()
}

/// [`SceneError::RankCount`] when `ranks` domains would outnumber the `particles` centres
/// (every domain must own at least one centre).
pub(super) fn at_most_one_rank_per_particle(
    ranks: usize,
    particles: usize,
) -> Result<(), SceneError> {
    if ranks > particles {
        return Err(SceneError::RankCount {
            ranks,
            limit: particles,
            reason: "at most one rank per particle",
        });
    }
    Ok(())
}

impl Slabs {
    /// The one slab of a single rank (no face).
    #[must_use]
    pub fn single() -> Self {
        Self { faces: Vec::new() }
    }

    /// The slabs of the increasing `faces` along one coordinate (a partition of y serves as
    /// the rows of [`super::Cells`]).
    pub(super) fn from_faces(faces: Vec<Real>) -> Self {
        Self { faces }
    }

    /// Slabs of equal particle counts over the centres `positions` (see the module doc).
    ///
    /// Errors: [`SceneError::RankCount`] for no rank or more ranks than particles,
    /// [`SceneError::EmptySlab`] when ties of x leave a slab without a centre.
    pub fn equal_counts(positions: &[Vec2], ranks: usize) -> Result<Self, SceneError> {
        if ranks == 0 {
            return Err(SceneError::RankCount {
                ranks,
                limit: 1,
                reason: "a decomposition needs at least one rank",
            });
        }
        at_most_one_rank_per_particle(ranks, positions.len())?;
        let slabs = Self {
            faces: equal_count_faces(positions.iter().map(|x| x.x), ranks),
        };
        let mut counts = vec![0usize; ranks];
        for x in positions {
            counts[slabs.owner(x.x)] += 1;
        }
        if let Some(rank) = counts.iter().position(|&c| c == 0) {
            return Err(SceneError::EmptySlab { rank, ranks });
        }
        Ok(slabs)
    }

    /// Number of slabs (ranks).
    #[must_use]
    pub fn ranks(&self) -> usize {
        self.faces.len() + 1
    }

    /// The `ranks − 1` faces, increasing (m).
    #[must_use]
    pub fn faces(&self) -> &[Real] {
        &self.faces
    }

    /// The rank whose slab holds a centre at `x` (a NaN goes to rank 0).
    #[must_use]
    pub fn owner(&self, x: Real) -> usize {
        self.faces.partition_point(|&f| f <= x)
    }

    /// The lower face of `rank`'s slab (−∞ for rank 0).
    #[must_use]
    pub fn lower(&self, rank: usize) -> Real {
        rank.checked_sub(1)
            .and_then(|k| self.faces.get(k).copied())
            .unwrap_or(Real::NEG_INFINITY)
    }

    /// The upper face of `rank`'s slab (+∞ for the last).
    #[must_use]
    pub fn upper(&self, rank: usize) -> Real {
        self.faces.get(rank).copied().unwrap_or(Real::INFINITY)
    }

    /// Checks that every interior slab is at least `reach` wide (m), the farthest two centres
    /// can be and still be a contact candidate, so that every ghost comes from a face
    /// neighbour: [`SceneError::SlabTooNarrow`] otherwise.
    pub fn check_width(&self, reach: Real) -> Result<(), SceneError> {
        match self.too_narrow(reach) {
            Some((rank, width)) => Err(SceneError::SlabTooNarrow {
                rank,
                width,
                needed: reach,
            }),
            None => Ok(()),
        }
    }

    /// The first interior slab narrower than `reach` (m, a NaN width counting as narrower)
    /// and its width; `None` when there is none.
    pub(super) fn too_narrow(&self, reach: Real) -> Option<(usize, Real)> {
        (1..self.ranks().saturating_sub(1))
            .map(|rank| (rank, self.upper(rank) - self.lower(rank)))
            .find(|&(_, width)| width.is_nan() || width < reach)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(xs: &[f64]) -> Vec<Vec2> {
        xs.iter().map(|&x| Vec2::new(x, 0.0)).collect()
    }

    #[test]
    fn equal_counts_and_midpoint_faces() {
        let s = Slabs::equal_counts(&row(&[5.0, 0.0, 3.0, 1.0, 4.0, 2.0]), 3).unwrap();
        assert_eq!(s.faces(), &[1.5, 3.5]);
        assert_eq!(
            [0.0, 1.4, 1.5, 3.4, 3.5, 9.0].map(|x| s.owner(x)),
            [0, 0, 1, 1, 2, 2]
        );
        assert!(s.lower(0).is_infinite() && s.lower(0) < 0.0);
        assert!(s.upper(2).is_infinite() && s.upper(2) > 0.0);
        assert!(s.check_width(2.0).is_ok());
        assert!(matches!(
            s.check_width(2.5),
            Err(SceneError::SlabTooNarrow { rank: 1, .. })
        ));
    }

    #[test]
    fn bad_rank_counts_and_empty_slabs_are_refused() {
        let p = row(&[0.0, 1.0]);
        assert!(matches!(
            Slabs::equal_counts(&p, 0),
            Err(SceneError::RankCount {
                ranks: 0,
                limit: 1,
                ..
            })
        ));
        assert!(matches!(
            Slabs::equal_counts(&p, 3),
            Err(SceneError::RankCount {
                ranks: 3,
                limit: 2,
                ..
            })
        ));
        // every centre at the same x: all go to the upper slab
        assert!(matches!(
            Slabs::equal_counts(&row(&[1.0; 4]), 2),
            Err(SceneError::EmptySlab { rank: 0, ranks: 2 })
        ));
        assert_eq!(Slabs::equal_counts(&p, 1).unwrap().ranks(), 1);
    }
}
