//! Brent's method for matching one model response to one target (Brent 1973, ch. 4, the
//! `zero` procedure; the same iteration as argmin 0.10's `BrentRoot`,
//! which this crate used before) on r(x) = response(x) − target.
//!
//! The response is anything behind the tiny [`Response`] trait — a DEM flexure run as a
//! function of σ_t in the pipeline, an analytic stand-in in tests. Evaluations are cached by
//! parameter value (a DEM run is deterministic, and Brent's initialisation re-evaluates the
//! bracket ends), and every evaluation is kept in order for the report.
//!
//! Termination: |r(x)| ≤ `response_tolerance`, or the bracket
//! shrinks below `parameter_tolerance`, or `max_iterations`; with a `noise_window`, also
//! |r(x)| ≤ the response's measured noise band once the bracket is that narrow
//! ([`noise_band`]). The answer is the evaluated
//! parameter with the smallest |r| (for a bracketed continuous response Brent's iterate). Cost:
//! at most `max_iterations + 2` distinct evaluations; superlinear convergence on smooth
//! responses, never worse than bisection.

use std::cell::RefCell;

use mesodem_core::checks::finite;
use mesodem_core::{Interval, InvalidValue};

use crate::error::{CalibrationError, Result};
use crate::root_finding::{
    Evaluation, Response, RootFinderParams, RootResult, RootStop, noise_band,
};

/// The evaluations of one search: each distinct parameter evaluated once (by bits), in order.
pub(crate) struct Residual<'a, R: Response + ?Sized> {
    response: RefCell<&'a mut R>,
    log: RefCell<Vec<Evaluation>>,
}

impl<'a, R: Response + ?Sized> Residual<'a, R> {
    pub(crate) fn new(response: &'a mut R) -> Self {
        Self {
            response: RefCell::new(response),
            log: RefCell::new(Vec::new()),
        }
    }

    /// The response at `x` (evaluated once; a non-finite response is an error).
    pub(crate) fn eval(&self, x: f64) -> Result<f64> {
        if let Some(e) = self
            .log
            .borrow()
            .iter()
            .find(|e| e.parameter.to_bits() == x.to_bits())
        {
            return Ok(e.response);
        }
        let y = self.response.borrow_mut().evaluate(x)?;
        if !y.is_finite() {
            return Err(CalibrationError::NonFiniteResponse {
                parameter: x,
                value: y,
            });
        }
        self.log.borrow_mut().push(Evaluation {
            parameter: x,
            response: y,
        });
        Ok(y)
    }

    /// The evaluations so far, in order.
    pub(crate) fn evaluations(&self) -> Vec<Evaluation> {
        self.log.borrow().clone()
    }

    /// The noise band of the bracket `[lo, hi]` under `params`
    /// ([`RootFinderParams::noise_window`]): over the window of that width centred on the
    /// bracket, once the bracket is narrower than the window; `None` without a window, over a
    /// wider bracket, or with fewer than three evaluations in the window.
    pub(crate) fn band(&self, params: &RootFinderParams, lo: f64, hi: f64) -> Option<f64> {
        let w = params.noise_window?;
        if hi - lo > w {
            return None;
        }
        let centre = 0.5 * (lo + hi);
        noise_band(&self.log.borrow(), centre - 0.5 * w, centre + 0.5 * w)
    }

    /// The search's result: the evaluation closest to `target` when it is within the
    /// tolerance (or the noise band `band`), otherwise the evaluation at `last` (Brent's last
    /// iterate, which sits at the jump when the response jumps across the target).
    pub(crate) fn finish(
        &self,
        target: f64,
        params: &RootFinderParams,
        stop: RootStop,
        last: Option<f64>,
        band: Option<f64>,
    ) -> Result<RootResult> {
        let log = self.evaluations();
        let tol = params.response_tolerance;
        let accept = tol.max(band.unwrap_or(0.0));
        let closest = log.iter().copied().min_by(|a, b| {
            (a.response - target)
                .abs()
                .total_cmp(&(b.response - target).abs())
        });
        let last = last.and_then(|x| {
            log.iter()
                .copied()
                .find(|e| e.parameter.to_bits() == x.to_bits())
        });
        let best = match (closest, last) {
            (Some(c), _) if (c.response - target).abs() <= accept => c,
            (_, Some(l)) => l,
            (Some(c), None) => c,
            (None, None) => {
                return Err(CalibrationError::MissingInput {
                    stage: "root finder",
                    what: "at least one evaluation",
                });
            }
        };
        let miss = (best.response - target).abs();
        let stop = if miss <= tol {
            RootStop::ResponseTolerance
        } else if miss <= accept {
            RootStop::NoiseBand
        } else {
            stop
        };
        Ok(RootResult {
            parameter: best.parameter,
            response: best.response,
            target,
            stop,
            evaluations: log,
            params: *params,
            noise_band: band,
        })
    }
}

/// Brent's root iteration on `f` from a bracket whose residuals `fa`, `fb` have opposite signs
/// (Brent 1973, ch. 4): inverse quadratic interpolation or the secant step when it stays well
/// inside the bracket, bisection otherwise. Stops when |f(b)| ≤ `response_tolerance`, when the
/// half-bracket is within 2ε|b| + tol/2 (`tol`: the parameter tolerance), or after
/// `max_iterations` steps; returns why, the last iterate b and the last bracket (ordered).
/// Each step costs one evaluation. `band(lo, hi)`: the noise band over the bracket [lo, hi], `None` when not measured: the
/// iteration also stops once the best |f| is within it ([`RootStop::NoiseBand`]).
pub(crate) fn brent_root(
    mut f: impl FnMut(f64) -> Result<f64>,
    (mut a, mut fa): (f64, f64),
    (mut b, mut fb): (f64, f64),
    params: &RootFinderParams,
    band: &dyn Fn(f64, f64) -> Option<f64>,
) -> Result<(RootStop, f64, [f64; 2])> {
    let tol = params.parameter_tolerance;
    let (mut c, mut fc) = (b, fb);
    let (mut d, mut e) = (f64::NAN, f64::NAN);
    let mut best = fb.abs();
    for _ in 0..params.max_iterations {
        if best <= params.response_tolerance {
            return Ok((RootStop::ResponseTolerance, b, [b.min(c), b.max(c)]));
        }
        if (fb > 0.0 && fc > 0.0) || (fb < 0.0 && fc < 0.0) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if band(b.min(c), b.max(c)).is_some_and(|w| best <= w) {
            return Ok((RootStop::NoiseBand, b, [b.min(c), b.max(c)]));
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let eff_tol = 2.0 * f64::EPSILON * b.abs() + 0.5 * tol;
        let mid = 0.5 * (c - b);
        if mid.abs() <= eff_tol || fb == 0.0 {
            return Ok((RootStop::ParameterTolerance, b, [b.min(c), b.max(c)]));
        }
        if e.abs() >= eff_tol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q) = if a.to_bits() == c.to_bits() {
                (2.0 * mid * s, 1.0 - s)
            } else {
                let q = fa / fc;
                let r = fb / fc;
                (
                    s * (2.0 * mid * q * (q - r) - (b - a) * (r - 1.0)),
                    (q - 1.0) * (r - 1.0) * (s - 1.0),
                )
            };
            if p > 0.0 {
                q = -q;
            }
            p = p.abs();
            let min1 = 3.0 * mid * q - (eff_tol * q).abs();
            let min2 = (e * q).abs();
            if 2.0 * p < min1.min(min2) {
                e = d;
                d = p / q;
            } else {
                d = mid;
                e = d;
            }
        } else {
            d = mid;
            e = d;
        }
        a = b;
        fa = fb;
        b += if d.abs() > eff_tol {
            d
        } else if mid >= 0.0 {
            eff_tol.abs()
        } else {
            -eff_tol.abs()
        };
        fb = f(b)?;
        best = best.min(fb.abs());
    }
    let stop = if best <= params.response_tolerance {
        RootStop::ResponseTolerance
    } else {
        RootStop::MaxIterations
    };
    Ok((stop, b, [b.min(c), b.max(c)]))
}

/// Finds x in `[lower, upper]` with response(x) = `target` (module doc). The bracket ends are
/// evaluated first; [`CalibrationError::NotBracketed`] when their residuals have the same sign
/// (neither within the response tolerance).
pub fn find_root<R: Response + ?Sized>(
    response: &mut R,
    target: f64,
    lower: f64,
    upper: f64,
    params: &RootFinderParams,
) -> Result<RootResult> {
    params.validate()?;
    finite("root target", target)?;
    if !(lower.is_finite() && upper.is_finite() && lower < upper) {
        // the bracket's width upper − lower, positive between finite ends
        return Err(InvalidValue {
            name: "root bracket",
            value: upper - lower,
            range: Interval::POSITIVE,
        }
        .into());
    }
    let problem = Residual::new(response);
    let (ya, yb) = (problem.eval(lower)?, problem.eval(upper)?);
    let tol = params.response_tolerance;
    if (ya - target).abs() <= tol || (yb - target).abs() <= tol {
        return problem.finish(target, params, RootStop::ResponseTolerance, None, None);
    }
    if (ya - target) * (yb - target) > 0.0 {
        return Err(CalibrationError::NotBracketed {
            lower,
            upper,
            target,
            response_lower: ya,
            response_upper: yb,
        });
    }
    let (stop, last, [lo, hi]) = brent_root(
        |x| Ok(problem.eval(x)? - target),
        (lower, ya - target),
        (upper, yb - target),
        params,
        &|lo, hi| problem.band(params, lo, hi),
    )?;
    let band = problem.band(params, lo, hi);
    problem.finish(target, params, stop, Some(last), band)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> RootFinderParams {
        RootFinderParams {
            response_tolerance: 1e3,
            parameter_tolerance: 1e-3,
            max_iterations: 50,
            noise_window: None,
        }
    }

    /// An analytic stand-in for the flexure response: strength(σ_t) = 0.6 σ_t − 5e-9 σ_t²
    /// (Pa), monotone on [5, 20] MPa; the target 8 MPa has its root at x = (0.6 − √0.2)/1e-8.
    #[test]
    fn hits_an_analytic_target_within_tolerance() {
        let mut calls = 0;
        let mut f = |x: f64| -> Result<f64> {
            calls += 1;
            Ok(0.6 * x - 5e-9 * x * x)
        };
        let target = 8e6;
        let r = find_root(&mut f, target, 5e6, 20e6, &params()).unwrap();
        let exact = (0.6 - (0.36 - 4.0 * 5e-9 * target).sqrt()) / (2.0 * 5e-9);
        assert_eq!(r.stop, RootStop::ResponseTolerance);
        assert!(r.within_tolerance());
        assert!((r.response - target).abs() <= 1e3);
        // |Δx| ≤ tol / min slope on the bracket (slope ≥ 0.6 − 1e-8·20e6 = 0.4)
        assert!(
            (r.parameter - exact).abs() <= 1e3 / 0.4,
            "{} vs {exact}",
            r.parameter
        );
        assert_eq!(calls, r.evaluations.len(), "no evaluation repeated");
        assert!(
            r.evaluations.len() <= 12,
            "{} evaluations",
            r.evaluations.len()
        );
    }

    /// A response with a step across the target (the flexural peak of a tiny beam): no
    /// parameter meets the tolerance, and the finder pins the step to within its parameter
    /// tolerance on either side.
    #[test]
    fn a_jump_across_the_target_is_located_and_reported() {
        let step = 10.5e6;
        let mut f = |x: f64| -> Result<f64> { Ok(if x < step { 0.7 * x } else { 0.7 * x + 1e6 }) };
        let target = 0.7 * step + 0.5e6;
        let r = find_root(&mut f, target, 5e6, 20e6, &params()).unwrap();
        assert!(!r.within_tolerance());
        let [below, above] = r.jump_across_target().expect("the step is found");
        assert!(below.parameter < step && above.parameter >= step);
        assert!(above.parameter - below.parameter <= 2.0 * r.params.parameter_tolerance);
        // a smooth response met its tolerance: no jump to report
        let mut g = |x: f64| -> Result<f64> { Ok(0.7 * x) };
        let r = find_root(&mut g, 8e6, 5e6, 20e6, &params()).unwrap();
        assert!(r.within_tolerance() && r.jump_across_target().is_none());
    }

    /// A response whose trend crosses the target but that jumps about it by ±3 (a prism's
    /// compressive strength in c): with a noise window the finder stops once a response is
    /// within the band it measured, and reports the band; the band of exact data on a line is
    /// zero; without a window it iterates to its parameter tolerance.
    #[test]
    fn a_noisy_response_stops_within_its_measured_noise_band() {
        // deterministic scatter: ±3 by the parity of the parameter's 1e-2 digit
        let noisy = |x: f64| {
            100.0
                + 40.0 * x
                + if ((x * 100.0) as i64) % 2 == 0 {
                    3.0
                } else {
                    -3.0
                }
        };
        let p = RootFinderParams {
            response_tolerance: 0.5,
            parameter_tolerance: 1e-4,
            max_iterations: 30,
            noise_window: Some(0.5),
        };
        let mut f = |x: f64| -> Result<f64> { Ok(noisy(x)) };
        let r = find_root(&mut f, 121.37, 0.0, 1.0, &p).unwrap();
        let band = r
            .noise_band
            .unwrap_or_else(|| panic!("a band over the last bracket: {r:?}"));
        assert_eq!(r.stop, RootStop::NoiseBand, "{r:?}");
        assert!(band > 0.5 && band < 6.0, "band {band}");
        assert!((r.response - 121.37).abs() <= band && r.within_tolerance_or_noise());
        assert!(!r.within_tolerance());
        let mut g = |x: f64| -> Result<f64> { Ok(noisy(x)) };
        let none = find_root(
            &mut g,
            121.37,
            0.0,
            1.0,
            &RootFinderParams {
                noise_window: None,
                ..p
            },
        )
        .unwrap();
        assert_ne!(none.stop, RootStop::NoiseBand);
        assert!(
            none.evaluations.len() > r.evaluations.len(),
            "{} vs {}",
            none.evaluations.len(),
            r.evaluations.len()
        );
        let line: Vec<Evaluation> = (0..4)
            .map(|k| Evaluation {
                parameter: f64::from(k),
                response: 2.0 * f64::from(k) + 1.0,
            })
            .collect();
        assert!(noise_band(&line, 0.0, 3.0).unwrap() < 1e-12);
        assert_eq!(noise_band(&line[..2], 0.0, 3.0), None);
    }

    #[test]
    fn a_non_bracketing_interval_is_a_typed_error() {
        let mut f = |x: f64| -> Result<f64> { Ok(0.5 * x) };
        let e = find_root(&mut f, 50e6, 5e6, 20e6, &params()).unwrap_err();
        assert!(matches!(
            e,
            CalibrationError::NotBracketed {
                response_lower,
                response_upper,
                ..
            } if (response_lower - 2.5e6).abs() < 1.0 && (response_upper - 10e6).abs() < 1.0
        ));
    }

    #[test]
    fn a_jump_across_the_target_stops_on_the_parameter_tolerance() {
        let mut f = |x: f64| -> Result<f64> { Ok(if x < 12e6 { 1e6 } else { 9e6 }) };
        let p = RootFinderParams {
            parameter_tolerance: 1e3,
            ..params()
        };
        let r = find_root(&mut f, 4e6, 5e6, 20e6, &p).unwrap();
        assert_eq!(r.stop, RootStop::ParameterTolerance);
        assert!(!r.within_tolerance());
        assert!((r.parameter - 12e6).abs() < 2e3, "{r:?}");
    }

    #[test]
    fn response_errors_and_bad_settings_are_typed() {
        let mut f = |_x: f64| -> Result<f64> { Ok(f64::NAN) };
        assert!(matches!(
            find_root(&mut f, 1.0, 0.0, 1.0, &params()),
            Err(CalibrationError::NonFiniteResponse { .. })
        ));
        let mut g = |x: f64| -> Result<f64> {
            if x > 0.7 {
                Err(CalibrationError::NoPeak { protocol: "test" })
            } else {
                Ok(x - 0.1)
            }
        };
        // bracket [0, 0.6] → ok; [0, 1] → the error of the evaluation at 1, typed
        assert!(find_root(&mut g, 0.3, 0.0, 0.6, &params()).is_ok());
        assert!(matches!(
            find_root(&mut g, 0.3, 0.0, 1.0, &params()),
            Err(CalibrationError::NoPeak { .. })
        ));
        let bad = RootFinderParams {
            max_iterations: 0,
            ..params()
        };
        assert!(matches!(
            find_root(&mut g, 0.3, 0.0, 0.6, &bad),
            Err(CalibrationError::Invalid(_))
        ));
        assert!(find_root(&mut g, 0.3, 0.6, 0.0, &params()).is_err());
    }
}
