//! Stage (c) (Yang et al. 2026, §4.3.3): the cohesion c (with the friction angle that goes
//! with it in the indentation family) from the compressive strength, σ_t fixed by stage (b).
//!
//! The admissible family, in increasing cohesion, is walked by one parameter s ∈ [0, 1]
//! (piecewise-linear between members, s·(n − 1) the fractional member index); Brent's method
//! (Brent 1973, ch. 4; [`crate::root_finding`]) finds compressive strength(s) = target. When the family's ends do
//! not bracket the target — the 2-D model cannot reach the measured strength with any
//! admissible pair — the stage does not fail: it keeps the end closer to the target and says
//! so ([`CompressionMatch::bracketed`] false).
//!
//! The highest-cohesion end is run first, alone: when its compressive strength is within
//! tolerance of the target it is the answer, and the lowest-cohesion end is not run. Otherwise
//! the lowest end is run and Brent starts on the two, as it would have with both ends run
//! first. The response is not monotone enough to skip more: at Standard scale the strength can
//! be higher at the lowest cohesion than at the highest (F17.5M7.5L5, seed 2026: the closest
//! end was the lowest), so an unreachable target still needs both ends. The one case where the
//! answer can differ from running both ends is when both are within tolerance; either is then
//! an answer (the highest-c end is kept).
//!
//! The compressive strength is noisy in c (at Standard scale c = 130 / 132 / 133 / 135 MPa
//! gave 128.0 / 135.8 / 146.0 / 147.0 MPa): once Brent's bracket is narrower than
//! [`CompressionStageParams::noise_window`] the stage also stops when the response is within
//! the measured noise band ([`crate::root_finding::noise_band`]), which the report states.
//!
//! Started from a coarser scale's solution ([`match_cohesion`] with a coarse solution,
//! [`crate::multi_fidelity`]), the stage runs the fine prism at the coarse choice first and
//! continues by the corrected coarse response, a secant and Brent.

use mesodem_core::checks::positive;
use mesodem_packing::GeneratedSpecimen;
use serde::{Deserialize, Serialize};

use crate::brent_root::find_root;
use crate::error::{CalibrationError, Result};
use crate::multi_fidelity::{CoarseSolution, find_root_from_coarse, reaches_target};
use crate::root_finding::{Evaluation, Response, RootFinderParams, RootResult, RootStop};
use crate::run_context::RunContext;
use crate::run_record::{RunOutcome, RunRecord};
use crate::strengths::FamilyMember;
use mesodem_protocols::Protocol;

/// Settings of stage (c).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CompressionStageParams {
    /// Response tolerance as a fraction of the target compressive strength (default 0.03:
    /// three fifths of the 5 % the calibration must meet; the compressive peak moves by 2.3 %
    /// for a 0.1 % longer time step on the quick prism (work–precision noise floor), so a 1 %
    /// tolerance is below what one run resolves).
    pub relative_tolerance: f64,
    /// Tolerance on the family parameter s ∈ [0, 1].
    pub parameter_tolerance: f64,
    /// Most Brent iterations.
    pub max_iterations: u64,
    /// Bracket width on s below which the measured noise band also stops the search
    /// ([`RootFinderParams::noise_window`]; default 0.1, a tenth of the family: 10 MPa of c
    /// on the paper's 100–200 MPa range, over which the trend of the compressive strength is
    /// linear within its scatter). `None`: the response tolerance alone.
    #[serde(default = "default_noise_window")]
    pub noise_window: Option<f64>,
}

fn default_noise_window() -> Option<f64> {
    Some(0.1)
}

impl Default for CompressionStageParams {
    fn default() -> Self {
        Self {
            relative_tolerance: 0.03,
            parameter_tolerance: 0.01,
            max_iterations: 8,
            noise_window: default_noise_window(),
        }
    }
}

/// Output of stage (c).
#[derive(Debug, Clone)]
pub struct CompressionMatch {
    /// σ_t used (from stage (b), Pa).
    pub tensile_strength: f64,
    /// The chosen (c, φ).
    pub chosen: FamilyMember,
    /// Family parameter of the choice.
    pub parameter: f64,
    /// `true` when the family's ends bracket the target.
    pub bracketed: bool,
    /// The root finder's result, when bracketed.
    pub root: Option<RootResult>,
    /// Every compression run, in order (their curves span the family, as in paper Fig. 11).
    pub runs: Vec<RunRecord>,
    /// The run at the choice.
    pub best: RunOutcome,
}

/// The family member at parameter `s` ∈ [0, 1] (module doc); `family` non-empty.
#[must_use]
pub fn family_at(family: &[FamilyMember], s: f64) -> FamilyMember {
    let n = family.len();
    if n < 2 {
        return family[0];
    }
    let x = s.clamp(0.0, 1.0) * (n - 1) as f64;
    let k = (x.floor() as usize).min(n - 2);
    FamilyMember::lerp(&family[k], &family[k + 1], x - k as f64)
}

struct CompressionResponse<'a> {
    prism: &'a GeneratedSpecimen,
    family: &'a [FamilyMember],
    tensile_strength: f64,
    ctx: &'a RunContext<'a>,
    stage: &'a str,
    runs: Vec<(f64, RunOutcome)>,
}

impl CompressionResponse<'_> {
    /// The compressive strength already run at family parameter `s` (bit for bit: a cache
    /// key).
    fn cached(&self, s: f64) -> Option<f64> {
        self.runs
            .iter()
            .find(|r| r.0.to_bits() == s.to_bits())
            .map(|r| r.1.record.peak_stress)
    }

    fn announce(&self, s: f64, o: &RunOutcome) {
        self.ctx.progress.advance(
            self.stage,
            &format!(
                "c {:.0} MPa → {:.1} MPa",
                family_at(self.family, s).cohesion / 1e6,
                o.record.peak_stress / 1e6
            ),
        );
    }
}

impl Response for CompressionResponse<'_> {
    fn evaluate(&mut self, s: f64) -> Result<f64> {
        if let Some(y) = self.cached(s) {
            return Ok(y);
        }
        let st = family_at(self.family, s).at_tensile_strength(self.tensile_strength);
        let o = self.ctx.run(Protocol::Compression, self.prism, &st)?;
        self.announce(s, &o);
        let y = o.record.peak_stress;
        self.runs.push((s, o));
        Ok(y)
    }
}

/// The stage's answer from the highest-cohesion end alone (module doc), as (parameter,
/// bracketed, root): that end when its strength is within tolerance of the target. `None`: the
/// lowest-cohesion end is needed too.
fn settled_by_upper_end(
    upper: f64,
    target: f64,
    params: &RootFinderParams,
) -> Option<(f64, bool, Option<RootResult>)> {
    if (upper - target).abs() <= params.response_tolerance {
        let root = RootResult {
            parameter: 1.0,
            response: upper,
            target,
            stop: RootStop::ResponseTolerance,
            evaluations: vec![Evaluation {
                parameter: 1.0,
                response: upper,
            }],
            params: *params,
            noise_band: None,
        };
        Some((1.0, true, Some(root)))
    } else {
        None
    }
}

/// The stage's (parameter, bracketed, root) (module doc): the one member of a one-member
/// family; else the highest-c end when it settles the stage, Brent on the two ends, or the
/// end closer to the target when they do not bracket it.
fn choose(
    resp: &mut CompressionResponse<'_>,
    members: usize,
    target: f64,
    root_params: &RootFinderParams,
) -> Result<(f64, bool, Option<RootResult>)> {
    if members == 1 {
        resp.evaluate(0.0)?;
        return Ok((0.0, false, None));
    }
    let upper = resp.evaluate(1.0)?;
    if let Some(settled) = settled_by_upper_end(upper, target, root_params) {
        return Ok(settled);
    }
    match find_root(resp, target, 0.0, 1.0, root_params) {
        Ok(r) => Ok((r.parameter, true, Some(r))),
        Err(CalibrationError::NotBracketed {
            response_lower,
            response_upper,
            ..
        }) => {
            let s = if (response_lower - target).abs() <= (response_upper - target).abs() {
                0.0
            } else {
                1.0
            };
            Ok((s, false, None))
        }
        Err(e) => Err(e),
    }
}

/// The family parameter s ∈ [0, 1] of cohesion `c` on `family` (increasing cohesion): the
/// inverse of [`family_at`] in c, clamped to the family's ends.
#[must_use]
pub fn family_parameter(family: &[FamilyMember], c: f64) -> f64 {
    let n = family.len();
    if n < 2 || c <= family[0].cohesion {
        return 0.0;
    }
    for k in 0..n - 1 {
        let (a, b) = (family[k].cohesion, family[k + 1].cohesion);
        if c <= b && b > a {
            return (k as f64 + (c - a) / (b - a)) / (n - 1) as f64;
        }
    }
    1.0
}

/// The coarse stage (c) as a prior on the family parameter s ([`find_root_from_coarse`](crate::find_root_from_coarse)):
/// the coarse root finder's parameter and evaluations when it ran (s exactly as the coarse
/// stage evaluated it), else the coarse choice and the coarse runs, s from each cohesion by
/// [`family_parameter`].
#[must_use]
pub fn coarse_compression(
    family: &[FamilyMember],
    root: Option<&RootResult>,
    chosen_cohesion: f64,
    runs: &[RunRecord],
) -> CoarseSolution {
    match root {
        Some(r) => CoarseSolution {
            parameter: r.parameter,
            evaluations: r.evaluations.clone(),
        },
        None => CoarseSolution {
            parameter: family_parameter(family, chosen_cohesion),
            evaluations: runs
                .iter()
                .map(|r| Evaluation {
                    parameter: family_parameter(family, r.strengths.cohesion),
                    response: r.peak_stress,
                })
                .collect(),
        },
    }
}

/// Runs stage (c) on `prism` with σ_t = `tensile_strength` against `target` (Pa); started
/// from a coarser scale's stage (c) when `coarse` is given (module doc: the fine prism is first
/// run at the coarse choice).
#[allow(clippy::too_many_arguments)]
pub fn match_cohesion(
    prism: &GeneratedSpecimen,
    family: &[FamilyMember],
    tensile_strength: f64,
    target: f64,
    params: &CompressionStageParams,
    ctx: &RunContext<'_>,
    stage: &str,
    coarse: Option<&CoarseSolution>,
) -> Result<CompressionMatch> {
    positive("compression target", target)?;
    positive("tensile strength", tensile_strength)?;
    if family.is_empty() {
        return Err(CalibrationError::MissingInput {
            stage: "compression",
            what: "a non-empty (c, phi) family from stage (a)",
        });
    }
    ctx.progress.begin(stage, params.max_iterations + 2);
    let mut resp = CompressionResponse {
        prism,
        family,
        tensile_strength,
        ctx,
        stage,
        runs: Vec::new(),
    };
    let root_params = RootFinderParams::relative_to(
        target,
        params.relative_tolerance,
        params.parameter_tolerance,
        params.max_iterations,
        params.noise_window,
    );
    let chosen = match coarse {
        Some(coarse) if family.len() > 1 => {
            match find_root_from_coarse(&mut resp, target, coarse, [0.0, 1.0], &root_params) {
                Ok(r) => {
                    let bracketed = r.within_tolerance_or_noise()
                        || reaches_target(&r.evaluations, target, root_params.response_tolerance);
                    Ok((r.parameter, bracketed, bracketed.then_some(r)))
                }
                Err(e) => Err(e),
            }
        }
        _ => choose(&mut resp, family.len(), target, &root_params),
    };
    ctx.progress.end(stage);
    let (parameter, bracketed, root) = chosen?;
    let best = resp
        .runs
        .iter()
        .find(|r| r.0.to_bits() == parameter.to_bits())
        .map(|r| r.1.clone())
        .ok_or(CalibrationError::MissingInput {
            stage: "compression",
            what: "the run at the chosen parameter",
        })?;
    ctx.keep_only(resp.runs.iter().map(|r| &r.1.record), &best.record);
    Ok(CompressionMatch {
        tensile_strength,
        chosen: family_at(family, parameter),
        parameter,
        bracketed,
        root,
        runs: resp.runs.into_iter().map(|r| r.1.record).collect(),
        best,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn family_parameter_walks_the_members_in_order() {
        let m = |c: f64, phi: f64| FamilyMember {
            cohesion: c,
            friction_angle: phi,
            alpha: 0.0,
            dp_cohesion: c,
            objective: 0.0,
        };
        let fam = [m(100.0, 0.3), m(150.0, 0.2), m(200.0, 0.1)];
        assert!((family_at(&fam, 0.0).cohesion - 100.0).abs() < 1e-12);
        assert!((family_at(&fam, 0.5).cohesion - 150.0).abs() < 1e-12);
        assert!((family_at(&fam, 0.75).friction_angle - 0.15).abs() < 1e-12);
        assert!((family_at(&fam, 1.0).cohesion - 200.0).abs() < 1e-12);
        assert!((family_at(&fam[..1], 0.7).cohesion - 100.0).abs() < 1e-12);
    }
}
