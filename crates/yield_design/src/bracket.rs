//! The bracket of one problem: its static (lower) and kinematic (upper) bounds.

use crate::error::Result;
use crate::problem::{BoundResult, IndentationProblem};
use crate::{lower_bound, upper_bound};

/// Lower and upper bounds of one problem (static: Makrodimopoulos & Martin 2006; kinematic:
/// Makrodimopoulos & Martin 2007).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bracket {
    /// Static (lower) bound.
    pub lower: BoundResult,
    /// Kinematic (upper) bound.
    pub upper: BoundResult,
}

impl Bracket {
    /// Relative gap (upper − lower)/mean of the two.
    pub fn gap(&self) -> f64 {
        let (l, u) = (self.lower.hardness, self.upper.hardness);
        2.0 * (u - l) / (u + l)
    }
    /// Mean of the two bounds.
    pub fn mid(&self) -> f64 {
        0.5 * (self.lower.hardness + self.upper.hardness)
    }
}

impl IndentationProblem<'_> {
    /// Both bounds.
    pub fn bracket(&self) -> Result<Bracket> {
        Ok(Bracket {
            lower: lower_bound::solve(self)?,
            upper: upper_bound::solve(self)?,
        })
    }
}
