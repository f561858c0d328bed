//! Matching one model response to one target by a bracketing root finder: the problem and
//! its answer. The response is anything behind the tiny [`Response`] trait — a DEM flexure run
//! as a function of σ_t in the pipeline, an analytic stand-in in tests; [`RootFinderParams`]
//! are the tolerances, [`RootResult`] the answer with every evaluation in order (for the
//! report) and, over a narrow bracket, the response's measured noise band ([`noise_band`]).
//! The iteration is Brent's method (`brent_root.rs`, [`crate::find_root`]).

use mesodem_core::checks::{at_least, positive};
use serde::{Deserialize, Serialize};

use crate::error::Result;

/// A scalar model response to a scalar parameter (SI units on both sides).
pub trait Response {
    /// The response at parameter `x`.
    fn evaluate(&mut self, x: f64) -> Result<f64>;
}

impl<F: FnMut(f64) -> Result<f64>> Response for F {
    fn evaluate(&mut self, x: f64) -> Result<f64> {
        self(x)
    }
}

/// Settings of [`find_root`](crate::find_root).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RootFinderParams {
    /// Stop when |response − target| ≤ this (in the response's units, e.g. Pa).
    pub response_tolerance: f64,
    /// Stop when the bracket is narrower than this (in the parameter's units).
    pub parameter_tolerance: f64,
    /// Most Brent iterations after the two bracket evaluations.
    pub max_iterations: u64,
    /// Parameter window of the response's measured noise band: once the bracket is narrower
    /// than this, [`noise_band`] of the evaluations in the window of this width centred on
    /// the bracket also counts as a tolerance: the finder stops once
    /// |response − target| is within that band, the response being indistinguishable from
    /// the target at its own scatter. `None` (the default): the response tolerance alone.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_window: Option<f64>,
}

impl RootFinderParams {
    /// The settings of a stage matching `target`: its response tolerance a fraction
    /// `relative_tolerance` of the target, the rest as given.
    #[must_use]
    pub fn relative_to(
        target: f64,
        relative_tolerance: f64,
        parameter_tolerance: f64,
        max_iterations: u64,
        noise_window: Option<f64>,
    ) -> Self {
        Self {
            response_tolerance: relative_tolerance * target,
            parameter_tolerance,
            max_iterations,
            noise_window,
        }
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        positive("root.response_tolerance", self.response_tolerance)?;
        positive("root.parameter_tolerance", self.parameter_tolerance)?;
        at_least("root.max_iterations", self.max_iterations as f64, 1.0)?;
        if let Some(w) = self.noise_window {
            positive("root.noise_window", w)?;
        }
        Ok(())
    }
}

/// Why the root finder stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum RootStop {
    /// |response − target| within the response tolerance.
    ResponseTolerance,
    /// The bracket became narrower than the parameter tolerance (a response that jumps
    /// across the target stops here).
    ParameterTolerance,
    /// The iteration cap.
    MaxIterations,
    /// |response − target| within the response's measured noise band, wider than the
    /// response tolerance ([`RootFinderParams::noise_window`]).
    NoiseBand,
    /// A search from a coarse model's solution ([`find_root_from_coarse`](crate::find_root_from_coarse)) reached an end of
    /// its parameter range without bracketing the target: the end closest to it is kept.
    NotBracketed,
}

/// One evaluation of the response.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Parameter.
    pub parameter: f64,
    /// Response.
    pub response: f64,
}

/// Outcome of [`find_root`](crate::find_root).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RootResult {
    /// The parameter whose response is closest to the target.
    pub parameter: f64,
    /// Its response.
    pub response: f64,
    /// The target.
    pub target: f64,
    /// Why the iteration stopped.
    pub stop: RootStop,
    /// Every distinct evaluation, in the order it was made.
    pub evaluations: Vec<Evaluation>,
    /// The settings.
    pub params: RootFinderParams,
    /// The response's noise band measured when the finder stopped ([`noise_band`] of the
    /// evaluations in the noise window around its last bracket; `None`: no noise window, a
    /// bracket wider than it, or fewer than three evaluations in it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_band: Option<f64>,
}

/// The measured noise band of a response: the residual standard deviation of the
/// least-squares line through the evaluations whose parameters lie in `[lo, hi]`,
/// s = √(Σ rᵢ² / (n − 2)) (Draper & Smith, *Applied Regression Analysis*, 3rd ed., §1.4),
/// for n ≥ 3 evaluations at n distinct parameters; `None` otherwise. Over a bracket narrow
/// enough for the response's trend to be linear, s is its scatter about that trend: the
/// compressive strength of a few-thousand-grain prism jumps by several MPa for a cohesion
/// change of 1 MPa, as its sequence of first shear breaks changes.
#[must_use]
pub fn noise_band(evaluations: &[Evaluation], lo: f64, hi: f64) -> Option<f64> {
    let inside: Vec<Evaluation> = evaluations
        .iter()
        .copied()
        .filter(|e| e.parameter >= lo && e.parameter <= hi)
        .collect();
    let n = inside.len();
    if n < 3 {
        return None;
    }
    let mx = inside.iter().map(|e| e.parameter).sum::<f64>() / n as f64;
    let my = inside.iter().map(|e| e.response).sum::<f64>() / n as f64;
    let sxx: f64 = inside.iter().map(|e| (e.parameter - mx).powi(2)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = inside
        .iter()
        .map(|e| (e.parameter - mx) * (e.response - my))
        .sum();
    let slope = sxy / sxx;
    let ssr: f64 = inside
        .iter()
        .map(|e| (e.response - my - slope * (e.parameter - mx)).powi(2))
        .sum();
    Some((ssr / (n - 2) as f64).sqrt())
}

impl RootResult {
    /// `true` when the response is within the response tolerance of the target.
    #[must_use]
    pub fn within_tolerance(&self) -> bool {
        (self.response - self.target).abs() <= self.params.response_tolerance
    }

    /// `true` when the response is within the response tolerance of the target, or within
    /// the measured noise band when the finder stopped on it ([`RootStop::NoiseBand`]).
    #[must_use]
    pub fn within_tolerance_or_noise(&self) -> bool {
        self.within_tolerance()
            || self
                .noise_band
                .is_some_and(|b| (self.response - self.target).abs() <= b)
    }

    /// Two evaluations on either side of the target whose parameters lie within twice the
    /// parameter tolerance of each other, when the root finder stopped without meeting the
    /// response tolerance: the response jumps across the target there, so no parameter can
    /// meet it (the flexural peak of a beam a few grains deep, whose first-break sequence
    /// changes with σ_t, does this). `None` when the finder met its tolerance or found no jump.
    #[must_use]
    pub fn jump_across_target(&self) -> Option<[Evaluation; 2]> {
        if self.within_tolerance() {
            return None;
        }
        let below = self.evaluations.iter().filter(|e| e.response < self.target);
        let mut best: Option<[Evaluation; 2]> = None;
        for b in below {
            for a in self.evaluations.iter().filter(|e| e.response > self.target) {
                let gap = (a.parameter - b.parameter).abs();
                if gap <= 2.0 * self.params.parameter_tolerance
                    && best.is_none_or(|p| gap < (p[1].parameter - p[0].parameter).abs())
                {
                    best = Some([*b, *a]);
                }
            }
        }
        best
    }
}
