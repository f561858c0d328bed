//! Multi-fidelity root finding: a costly fine model (the Paper-scale DEM) matched to a target
//! starting from a cheap coarse model's solution (the Standard-scale calibration).
//!
//! The coarse model's evaluations y_c(x) are a prior for the fine response y_f(x). The fine
//! model is first run at the coarse solution x₀, which measures the **scale correction**
//! k = y_f(x₀) / y_c(x₀) (a multiplicative correction, the simplest of the "corrected
//! low-fidelity" surrogates; Kennedy & O'Hagan 2000, *Biometrika* 87:1; Forrester, Sóbester &
//! Keane, *Engineering Design via Surrogate Modelling*, 2008, §8.1). The second fine run is at
//! the nearest root of the corrected prior k·y_c(x) = target (y_c piecewise linear between the
//! coarse evaluations); from then on a secant through the two fine evaluations closest to the
//! target, until two fine evaluations bracket the target, where Brent's method
//! ([`crate::root_finding`]) takes over with the same tolerances. When the response is
//! proportional to the parameter across scales (the flexural strength to σ_t, within the
//! scatter) the second run lands on the root: two fine runs per stage.
//!
//! Stops: |y_f − target| ≤ the response tolerance (or the noise band, [`crate::root_finding`]);
//! `max_iterations` fine runs after the first; an end of `bounds` reached without a bracket
//! ([`RootStop::NotBracketed`], the end closest to the target kept).

use mesodem_core::checks::finite;

use crate::brent_root::{Residual, brent_root};
use crate::error::Result;
use crate::root_finding::{Evaluation, Response, RootFinderParams, RootResult, RootStop};

/// A coarse model's solution: where its search ended and every evaluation it made.
#[derive(Debug, Clone, PartialEq)]
pub struct CoarseSolution {
    /// The coarse answer (parameter units).
    pub parameter: f64,
    /// Every coarse evaluation (any order).
    pub evaluations: Vec<Evaluation>,
}

/// The coarse response at `x`: piecewise-linear interpolation between the evaluations sorted
/// by parameter, constant beyond the ends; `None` without evaluations.
#[must_use]
pub fn coarse_at(evaluations: &[Evaluation], x: f64) -> Option<f64> {
    let sorted = sorted_by_parameter(evaluations);
    let (first, last) = (sorted.first()?, sorted.last()?);
    if x <= first.parameter {
        return Some(first.response);
    }
    if x >= last.parameter {
        return Some(last.response);
    }
    sorted.windows(2).find_map(|w| {
        let (a, b) = (w[0], w[1]);
        (x >= a.parameter && x <= b.parameter).then(|| {
            let t = (x - a.parameter) / (b.parameter - a.parameter);
            a.response + t * (b.response - a.response)
        })
    })
}

fn sorted_by_parameter(evaluations: &[Evaluation]) -> Vec<Evaluation> {
    let mut v: Vec<Evaluation> = evaluations
        .iter()
        .copied()
        .filter(|e| e.parameter.is_finite() && e.response.is_finite())
        .collect();
    v.sort_by(|a, b| a.parameter.total_cmp(&b.parameter));
    v.dedup_by(|a, b| a.parameter.to_bits() == b.parameter.to_bits());
    v
}

/// The root of the corrected prior k·y_c(x) = `target` nearest to `x0` inside `bounds`
/// (module doc); beyond the coarse evaluations the end segments are extended linearly, and
/// when neither reaches the target, the end of `bounds` on the side where the corrected prior
/// comes closest to it. `None` with fewer than two coarse
/// evaluations.
#[must_use]
pub fn corrected_prior_root(
    coarse: &[Evaluation],
    k: f64,
    target: f64,
    x0: f64,
    bounds: [f64; 2],
) -> Option<f64> {
    let sorted = sorted_by_parameter(coarse);
    if sorted.len() < 2 {
        return None;
    }
    let crossing = sorted
        .windows(2)
        .filter_map(|w| {
            let (a, b) = (w[0], w[1]);
            let (ra, rb) = (k * a.response - target, k * b.response - target);
            (ra * rb <= 0.0 && (ra - rb).abs() > 0.0)
                .then(|| a.parameter + ra / (ra - rb) * (b.parameter - a.parameter))
        })
        .min_by(|p, q| (p - x0).abs().total_cmp(&(q - x0).abs()));
    // beyond the coarse evaluations: the end segments extended linearly; where neither
    // reaches the target, the end of `bounds` on the side that comes closer to it
    let extended = || {
        let n = sorted.len();
        [(sorted[0], sorted[1]), (sorted[n - 2], sorted[n - 1])]
            .into_iter()
            .filter_map(|(a, b)| {
                let (ra, rb) = (k * a.response - target, k * b.response - target);
                let x = a.parameter + ra / (ra - rb) * (b.parameter - a.parameter);
                ((ra - rb).abs() > 0.0
                    && x.is_finite()
                    && (x <= sorted[0].parameter || x >= sorted[n - 1].parameter))
                    .then_some(x)
            })
            .min_by(|p, q| (p - x0).abs().total_cmp(&(q - x0).abs()))
    };
    let x = crossing.or_else(extended).unwrap_or_else(|| {
        let (first, last) = (sorted[0], sorted[sorted.len() - 1]);
        let miss = |e: Evaluation| (k * e.response - target).abs();
        if miss(first) <= miss(last) {
            bounds[0]
        } else {
            bounds[1]
        }
    });
    Some(x.clamp(bounds[0], bounds[1]))
}

/// Matches `response` to `target` from `coarse` (module doc) inside `bounds`, with the
/// tolerances of `params` (`max_iterations`: fine evaluations after the first).
pub fn find_root_from_coarse<R: Response + ?Sized>(
    response: &mut R,
    target: f64,
    coarse: &CoarseSolution,
    bounds: [f64; 2],
    params: &RootFinderParams,
) -> Result<RootResult> {
    params.validate()?;
    finite("root target", target)?;
    finite("coarse solution", coarse.parameter)?;
    let tol = params.response_tolerance;
    let problem = Residual::new(response);
    let x0 = coarse.parameter.clamp(bounds[0], bounds[1]);
    let y0 = problem.eval(x0)?;
    if (y0 - target).abs() <= tol {
        return problem.finish(target, params, RootStop::ResponseTolerance, None, None);
    }
    let k = coarse_at(&coarse.evaluations, x0)
        .filter(|&yc| yc.is_finite() && yc != 0.0)
        .map_or(1.0, |yc| y0 / yc);
    let mut next = corrected_prior_root(&coarse.evaluations, k, target, x0, bounds)
        // a one-point prior: the proportional model y ∝ x through the first fine run
        .unwrap_or_else(|| (x0 * target / y0).clamp(bounds[0], bounds[1]));
    for _ in 0..params.max_iterations {
        if next.to_bits() == x0.to_bits() || !next.is_finite() {
            // the corrected prior puts the root beyond the end the first run sat on
            return problem.finish(target, params, RootStop::NotBracketed, None, None);
        }
        let y = problem.eval(next)?;
        if (y - target).abs() <= tol {
            return problem.finish(target, params, RootStop::ResponseTolerance, None, None);
        }
        let evals = problem.evaluations();
        if let Some([a, b]) = tightest_bracket(&evals, target) {
            let used = evals.len() as u64 - 1;
            let rest = RootFinderParams {
                max_iterations: params.max_iterations.saturating_sub(used).max(1),
                ..*params
            };
            let (stop, last, [lo, hi]) = brent_root(
                |x| Ok(problem.eval(x)? - target),
                (a.parameter, a.response - target),
                (b.parameter, b.response - target),
                &rest,
                &|lo, hi| problem.band(params, lo, hi),
            )?;
            let band = problem.band(params, lo, hi);
            return problem.finish(target, params, stop, Some(last), band);
        }
        // no bracket yet: secant through the two evaluations closest to the target
        let mut near = evals.clone();
        near.sort_by(|p, q| {
            (p.response - target)
                .abs()
                .total_cmp(&(q.response - target).abs())
        });
        let (p, q) = (near[0], near[1]);
        let at_end = |x: f64| {
            evals.iter().any(|e| e.parameter.to_bits() == x.to_bits())
                && (x.to_bits() == bounds[0].to_bits() || x.to_bits() == bounds[1].to_bits())
        };
        let secant = p.parameter
            - (p.response - target) * (q.parameter - p.parameter) / (q.response - p.response);
        let candidate = if secant.is_finite() {
            secant.clamp(bounds[0], bounds[1])
        } else {
            f64::NAN
        };
        if !candidate.is_finite() || at_end(candidate) {
            return problem.finish(target, params, RootStop::NotBracketed, None, None);
        }
        next = candidate;
    }
    problem.finish(target, params, RootStop::MaxIterations, None, None)
}

/// `true` when an evaluation is within `tolerance` of `target` or two evaluations lie on either
/// side of it: the search's range reaches the target.
#[must_use]
pub fn reaches_target(evals: &[Evaluation], target: f64, tolerance: f64) -> bool {
    evals
        .iter()
        .any(|e| (e.response - target).abs() <= tolerance)
        || tightest_bracket(evals, target).is_some()
}

/// The two evaluations adjacent in parameter order whose residuals have opposite signs and
/// whose parameters are closest together, lower parameter first; `None` without a bracket.
fn tightest_bracket(evals: &[Evaluation], target: f64) -> Option<[Evaluation; 2]> {
    let sorted = sorted_by_parameter(evals);
    sorted
        .windows(2)
        .filter(|w| (w[0].response - target) * (w[1].response - target) < 0.0)
        .min_by(|p, q| {
            (p[1].parameter - p[0].parameter).total_cmp(&(q[1].parameter - q[0].parameter))
        })
        .map(|w| [w[0], w[1]])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(tol: f64) -> RootFinderParams {
        RootFinderParams {
            response_tolerance: tol,
            parameter_tolerance: 1e-6,
            max_iterations: 10,
            noise_window: None,
        }
    }

    fn coarse_of(f: impl Fn(f64) -> f64, xs: &[f64], answer: f64) -> CoarseSolution {
        CoarseSolution {
            parameter: answer,
            evaluations: xs
                .iter()
                .map(|&x| Evaluation {
                    parameter: x,
                    response: f(x),
                })
                .collect(),
        }
    }

    /// Fine = 0.86 × coarse (the flexural strength from Standard to Paper scale, both
    /// proportional to σ_t): the corrected prior is exact, so the second fine run is the root.
    #[test]
    fn a_proportional_scale_correction_takes_two_fine_runs() {
        let coarse_model = |x: f64| 1.07 * x;
        let target = 20e6;
        let coarse = coarse_of(coarse_model, &[5e6, 20e6, 18.69e6], target / 1.07);
        let mut calls = 0;
        let mut fine = |x: f64| -> Result<f64> {
            calls += 1;
            Ok(0.86 * coarse_model(x))
        };
        let r =
            find_root_from_coarse(&mut fine, target, &coarse, [1e6, 80e6], &params(0.4e6)).unwrap();
        assert_eq!(calls, 2, "{r:?}");
        assert_eq!(r.stop, RootStop::ResponseTolerance);
        assert!((r.parameter - target / (0.86 * 1.07)).abs() < 1.0, "{r:?}");
    }

    /// A fine response with another slope and an offset: the corrected prior misses, the
    /// secant and then Brent finish, within the tolerance and in a handful of runs.
    #[test]
    fn a_changed_slope_is_found_by_the_secant_and_brent() {
        let coarse_model = |x: f64| 2.0 + 3.0 * x - 0.2 * x * x;
        let fine_model = |x: f64| 1.2 + 2.1 * x - 0.12 * x * x;
        let target = 5.0;
        let coarse = coarse_of(coarse_model, &[0.0, 1.0, 2.0, 3.0], 1.0);
        let mut calls = 0;
        let mut fine = |x: f64| -> Result<f64> {
            calls += 1;
            Ok(fine_model(x))
        };
        let r =
            find_root_from_coarse(&mut fine, target, &coarse, [0.0, 5.0], &params(1e-3)).unwrap();
        assert_eq!(r.stop, RootStop::ResponseTolerance);
        assert!((fine_model(r.parameter) - target).abs() <= 1e-3);
        assert!(calls <= 5, "{calls} fine runs: {r:?}");
    }

    /// The fine model stays below the target over the whole range: the search walks to the
    /// end and keeps it, flagged as not bracketed (the compression stage's family end).
    #[test]
    fn an_unreachable_target_ends_at_the_closest_bound() {
        let coarse = coarse_of(|x| 100.0 + 20.0 * x, &[0.0, 1.0], 1.0);
        let mut fine = |x: f64| -> Result<f64> { Ok(80.0 + 15.0 * x) };
        let r = find_root_from_coarse(&mut fine, 140.0, &coarse, [0.0, 1.0], &params(1.0)).unwrap();
        assert_eq!(r.stop, RootStop::NotBracketed);
        assert_eq!(r.parameter.to_bits(), 1.0f64.to_bits());
        assert!(r.evaluations.len() <= 2, "{r:?}");
    }

    #[test]
    fn coarse_interpolation_and_prior_root() {
        let e = |x: f64, y: f64| Evaluation {
            parameter: x,
            response: y,
        };
        let ev = [e(1.0, 10.0), e(0.0, 0.0), e(2.0, 30.0)];
        assert_eq!(coarse_at(&ev, 0.5), Some(5.0));
        assert_eq!(coarse_at(&ev, 1.5), Some(20.0));
        assert_eq!(coarse_at(&ev, -1.0), Some(0.0));
        assert_eq!(coarse_at(&ev, 9.0), Some(30.0));
        assert_eq!(coarse_at(&[], 1.0), None);
        // k = 2: 2·y_c = 30 at y_c = 15, x = 1.25
        let x = corrected_prior_root(&ev, 2.0, 30.0, 1.0, [0.0, 2.0]).unwrap();
        assert!((x - 1.25).abs() < 1e-12);
        // beyond the evaluations: the last segment extended (y = 30 + 20 (x − 2) = 40 at 2.5)
        let x = corrected_prior_root(&ev, 1.0, 40.0, 1.0, [0.0, 9.0]).unwrap();
        assert!((x - 2.5).abs() < 1e-12);
        // ... clamped to the bounds
        assert_eq!(
            corrected_prior_root(&ev, 1.0, 99.0, 1.0, [0.0, 2.0]),
            Some(2.0)
        );
        // a flat prior that never reaches the target: the bound on the closer side
        let flat = [e(0.0, 5.0), e(1.0, 5.0)];
        assert_eq!(
            corrected_prior_root(&flat, 1.0, 9.0, 0.5, [0.0, 1.0]),
            Some(0.0)
        );
        assert_eq!(
            corrected_prior_root(&ev[..1], 1.0, 5.0, 1.0, [0.0, 2.0]),
            None
        );
    }
}
