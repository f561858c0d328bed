#![doc = include_str!("../README.md")]

pub mod bracket;
pub mod conic;
pub mod criterion;
pub mod error;
pub mod lower_bound;
pub mod mesh;
pub mod porous;
pub mod problem;
pub mod upper_bound;

pub use bracket::Bracket;
pub use criterion::{DruckerPrager, StrengthCriterion, Tresca};
pub use error::{Result, YieldDesignError};
pub use mesh::{Indenter, MeshParams};
pub use porous::{Morphology, PorousDruckerPrager};
pub use problem::{BoundResult, IndentationProblem, Symmetry};
