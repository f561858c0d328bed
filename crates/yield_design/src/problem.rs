//! The indentation limit-analysis problem and its result.

use crate::criterion::StrengthCriterion;
use crate::mesh::{Indenter, MeshParams};

/// Plane strain (per unit thickness, half-model) or axisymmetry (about r = 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Symmetry {
    /// Plane strain in the (r, z) = (x, y) plane, symmetric about x = 0.
    PlaneStrain,
    /// Axisymmetric about the z axis.
    Axisymmetric,
}

/// A frictionless rigid indenter at contact radius a = 1 on a half-space of the given strength
/// (the yield-design hardness of Ganneau, Constantinides & Ulm 2006).
pub struct IndentationProblem<'a> {
    /// Plane strain or axisymmetric.
    pub symmetry: Symmetry,
    /// Indenter shape.
    pub indenter: Indenter,
    /// Strength of the half-space.
    pub criterion: &'a dyn StrengthCriterion,
    /// Mesh.
    pub mesh: MeshParams,
}

/// The limit load of one bound, as a mean contact pressure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundResult {
    /// Limit load over the projected contact area (2a per unit thickness, or πa²), Pa: the
    /// yield-design hardness.
    pub hardness: f64,
    /// Triangles in the mesh.
    pub triangles: usize,
    /// Variables of the conic program.
    pub variables: usize,
    /// Constraint rows of the conic program.
    pub rows: usize,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Wall time of the whole bound (assembly and solve), s.
    pub seconds: f64,
    /// Relative duality gap of the conic solution (≤ 1e-8 when fully solved).
    pub duality_gap: f64,
}

impl BoundResult {
    /// The result of a bound whose hardness is `hardness` (read from `sol` by the caller),
    /// on a mesh of `triangles`, solved as `prog`, started at `t0`.
    #[must_use]
    pub(crate) fn from_solution(
        hardness: f64,
        sol: &crate::conic::ConicSolution,
        triangles: usize,
        prog: &crate::conic::ConicProgram,
        t0: std::time::Instant,
    ) -> Self {
        Self {
            hardness,
            triangles,
            variables: prog.variables(),
            rows: prog.rows(),
            iterations: sol.iterations,
            seconds: t0.elapsed().as_secs_f64(),
            duality_gap: (sol.objective - sol.dual_objective).abs() / sol.objective.abs().max(1.0),
        }
    }
}
