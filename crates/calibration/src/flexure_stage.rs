//! Stage (b) (Yang et al. 2026, §4.3.2): the bond tensile strength σ_t from the flexural
//! strength.
//!
//! Two modes on the same beam:
//! - the paper's **grid**: every chosen (c, φ) pair × σ_t ∈ {5, 10, 15, 20} MPa, run in
//!   parallel (rayon over runs, each run single-threaded, results in the fixed pair-major
//!   order, so they do not depend on the thread count);
//! - a **bracketing root finder** (Brent, [`crate::root_finding`]) on
//!   flexural strength(σ_t) = target at one pair (the paper keeps c fixed: the flexural peak
//!   does not depend on it, §4.3.2). The bracket comes from the grid when it was run (the two
//!   neighbouring grid values around the target, their runs reused), otherwise from
//!   `bracket`, widened by doubling when the target lies outside.
//!
//! Started from a coarser scale's σ_t ([`crate::multi_fidelity`]), the root finder runs the
//! fine beam at the coarse σ_t first and continues by the corrected coarse response (σ_t
//! between a quarter and four times the coarse value).

use mesodem_core::checks::positive;
use mesodem_packing::GeneratedSpecimen;
use serde::{Deserialize, Serialize};

use crate::brent_root::find_root;
use crate::error::{CalibrationError, Result};
use crate::multi_fidelity::{CoarseSolution, find_root_from_coarse};
use crate::progress::Progress;
use crate::root_finding::{Response, RootFinderParams, RootResult};
use crate::run_context::RunContext;
use crate::run_record::{RunOutcome, RunRecord};
use crate::specimens::MixtureSpecimens;
use crate::strengths::FamilyMember;
use crate::strengths::Strengths;
use mesodem_protocols::Protocol;

/// The paper's σ_t grid (Pa; §4.3.2): 5, 10, 15, 20 MPa at each (c, φ) pair.
pub const PAPER_GRID: [f64; 4] = [5e6, 10e6, 15e6, 20e6];

/// Settings of stage (b).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlexureStageParams {
    /// σ_t values of the grid (Pa; the paper's 5, 10, 15, 20 MPa are [`PAPER_GRID`]). Empty
    /// (the default): no grid, the root finder alone (its two bracket runs and a few Brent
    /// steps, against the grid's 20 runs; the grid adds no information the root needs, since
    /// the flexural peak rises monotonically with σ_t and does not depend on c, §4.3.2).
    pub grid_tensile_strengths: Vec<f64>,
    /// Initial bracket of the root finder on σ_t when no grid bracket exists (Pa; default
    /// 5–20 MPa, the paper's grid range: with the 0.2 d50 installation gap the ASTM flexural
    /// strength is 1.9–2.5 σ_t, so both the paper's reading (ASTM 16–20 MPa, σ_t near
    /// 7–17 MPa) and the total-load reading (8–10 MPa) lie inside).
    pub bracket: [f64; 2],
    /// Most doublings (or halvings) of the bracket when it does not contain the target.
    pub bracket_expansions: u32,
    /// Response tolerance as a fraction of the target flexural strength (default 0.02: two
    /// thirds of the 3 % the calibration must meet, and about the flexural peak's trajectory
    /// noise, 2.1 % on the quick beam in the work–precision study. A tighter tolerance chases
    /// that noise: at 0.01 the quick F17.5M7.5L5 beam took 9 runs, the last four at σ_t
    /// 16.31–16.37 MPa, within 0.4 %, giving 19.58–20.37 MPa, ±2 %, in no order).
    pub relative_tolerance: f64,
    /// Bracket-width tolerance on σ_t (Pa).
    pub parameter_tolerance: f64,
    /// Most Brent iterations.
    pub max_iterations: u64,
}

impl Default for FlexureStageParams {
    fn default() -> Self {
        Self {
            grid_tensile_strengths: Vec::new(),
            bracket: [5e6, 20e6],
            bracket_expansions: 3,
            relative_tolerance: 0.02,
            parameter_tolerance: 0.02e6,
            max_iterations: 10,
        }
    }
}

impl FlexureStageParams {
    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        for &s in &self.grid_tensile_strengths {
            positive("flexure.grid_tensile_strengths", s)?;
        }
        positive("flexure.bracket[0]", self.bracket[0])?;
        positive(
            "flexure.bracket[1] - bracket[0]",
            self.bracket[1] - self.bracket[0],
        )?;
        positive("flexure.relative_tolerance", self.relative_tolerance)?;
        Ok(())
    }

    /// Root-finder settings for `target` (Pa).
    #[must_use]
    pub fn root(&self, target: f64) -> RootFinderParams {
        RootFinderParams::relative_to(
            target,
            self.relative_tolerance,
            self.parameter_tolerance,
            self.max_iterations,
            None,
        )
    }
}

/// The grid's runs: each pair × each σ_t, pair-major in input order.
#[must_use]
pub fn grid_strengths(pairs: &[FamilyMember], tensile_strengths: &[f64]) -> Vec<Strengths> {
    pairs
        .iter()
        .flat_map(|p| {
            tensile_strengths
                .iter()
                .map(move |&t| p.at_tensile_strength(t))
        })
        .collect()
}

/// Runs the grid ([`grid_strengths`]) in parallel ([`RunContext::map_runs`]), results pair-major in input order. Each
/// run is [`grid_run`], so the records are those of the grid spread over ranks
/// (`mesodem-runner`'s `run_ensemble`).
pub fn flexure_grid(
    beam: &GeneratedSpecimen,
    pairs: &[FamilyMember],
    tensile_strengths: &[f64],
    ctx: &RunContext<'_>,
    stage: &str,
) -> Result<Vec<RunRecord>> {
    let progress = ctx.progress;
    let jobs = grid_strengths(pairs, tensile_strengths);
    progress.begin(stage, jobs.len() as u64);
    let out: Result<Vec<RunRecord>> = ctx
        .map_runs(&jobs, |k, s| {
            let r = grid_run(beam, s, &ctx.served_if_first(k));
            if let Ok(rec) = &r {
                progress.advance(stage, &describe(rec));
            }
            r
        })
        .into_iter()
        .collect();
    progress.end(stage);
    out
}

/// One grid run: the flexure test of `beam` at strengths `s`, its record (the run is never
/// the stage's answer, see [`match_tensile_strength`]: the watcher forgets it).
pub fn grid_run(
    beam: &GeneratedSpecimen,
    s: &Strengths,
    ctx: &RunContext<'_>,
) -> Result<RunRecord> {
    let record = ctx.run(Protocol::Flexure, beam, s)?.record;
    ctx.forget(&record);
    Ok(record)
}

/// One progress line of a flexure run, its peak read with the total punch load
/// (σ = PL/(bd²), the rig's own reading; [`FlexuralReading`](crate::FlexuralReading)).
#[must_use]
pub fn describe(r: &RunRecord) -> String {
    format!(
        "σt {:.2} MPa, c {:.0} MPa → {:.2} MPa (total punch load)",
        r.strengths.tensile_strength / 1e6,
        r.strengths.cohesion / 1e6,
        r.peak_stress / 1e6
    )
}

/// Output of the root-finding mode.
#[derive(Debug, Clone)]
pub struct FlexureMatch {
    /// The pair σ_t was matched at.
    pub pair: FamilyMember,
    /// The root finder's result (σ_t in Pa against the flexural strength in Pa).
    pub root: RootResult,
    /// The bracket the root finder started from (Pa).
    pub bracket: [f64; 2],
    /// Every flexure run of the matching (grid runs reused are not repeated), in order.
    pub runs: Vec<RunRecord>,
    /// The run at the matched σ_t (for the crack pattern and force network).
    pub best: RunOutcome,
}

/// Flexural strength as a function of σ_t at one pair, with every run kept.
struct FlexureResponse<'a> {
    beam: &'a GeneratedSpecimen,
    pair: FamilyMember,
    ctx: &'a RunContext<'a>,
    known: Vec<(f64, f64)>,
    runs: Vec<RunOutcome>,
    progress: &'a dyn Progress,
    stage: &'a str,
}

impl FlexureResponse<'_> {
    /// Runs every σ_t of `xs` not run yet, in parallel ([`RunContext::map_runs`]; each run is the deterministic
    /// computation it would be alone, and the results are kept in the order of `xs`, so
    /// nothing depends on the thread count). The bracket's two ends are independent runs: on
    /// a free core they cost the wall time of one.
    fn prefetch(&mut self, xs: &[f64]) -> Result<()> {
        let todo: Vec<f64> = xs
            .iter()
            .copied()
            .filter(|x| self.cached(*x).is_none())
            .collect();
        let (beam, pair, ctx) = (self.beam, self.pair, self.ctx);
        let outcomes: Vec<Result<RunOutcome>> = ctx.map_runs(&todo, |k, &x| {
            ctx.served_if_first(k)
                .run(Protocol::Flexure, beam, &pair.at_tensile_strength(x))
        });
        for o in outcomes {
            let o = o?;
            self.progress.advance(self.stage, &describe(&o.record));
            self.runs.push(o);
        }
        Ok(())
    }

    /// The flexural strength already known at σ_t = `x`: a run of this stage, or a grid value
    /// (re-run only if it becomes the answer, see `match_tensile_strength`). Parameters are
    /// compared bit for bit: these are cache keys, not measurements.
    fn cached(&self, x: f64) -> Option<f64> {
        self.runs
            .iter()
            .find(|o| o.record.strengths.tensile_strength.to_bits() == x.to_bits())
            .map(|o| o.record.peak_stress)
            .or_else(|| {
                self.known
                    .iter()
                    .find(|k| k.0.to_bits() == x.to_bits())
                    .map(|k| k.1)
            })
    }
}

impl Response for FlexureResponse<'_> {
    fn evaluate(&mut self, x: f64) -> Result<f64> {
        if let Some(y) = self.cached(x) {
            return Ok(y);
        }
        let o = self.ctx.run(
            Protocol::Flexure,
            self.beam,
            &self.pair.at_tensile_strength(x),
        )?;
        self.progress.advance(self.stage, &describe(&o.record));
        let y = o.record.peak_stress;
        self.runs.push(o);
        Ok(y)
    }
}

/// Stage (b) whole: the grid (if configured) and the root finder at the middle pair. `grid`:
/// the grid's records when they were run elsewhere (over ranks, `mesodem-runner`'s
/// `run_pipelines`), in [`grid_strengths`] order; `None` runs the grid here. `coarse`: a
/// coarser scale's σ_t search, the multi-fidelity start ([`find_root_from_coarse`]; no grid).
#[allow(clippy::too_many_arguments)]
pub fn calibrate_flexure(
    specimens: &MixtureSpecimens,
    pairs: &[FamilyMember],
    target: f64,
    params: &FlexureStageParams,
    ctx: &RunContext<'_>,
    name: &str,
    grid: Option<Vec<RunRecord>>,
    coarse: Option<&CoarseSolution>,
) -> Result<(Vec<RunRecord>, FlexureMatch)> {
    let pair = pairs
        .get(pairs.len() / 2)
        .copied()
        .ok_or(CalibrationError::MissingInput {
            stage: "flexure",
            what: "at least one (c, phi) pair",
        })?;
    let beam = &specimens.beam.specimen;
    let grid = if let Some(grid) = grid {
        grid
    } else if params.grid_tensile_strengths.is_empty() || coarse.is_some() {
        Vec::new()
    } else {
        flexure_grid(
            beam,
            pairs,
            &params.grid_tensile_strengths,
            ctx,
            &format!("{name} flexure grid"),
        )?
    };
    let m = match_tensile_strength(
        beam,
        pair,
        target,
        &grid,
        params,
        ctx,
        &format!("{name} flexure → σt"),
        coarse,
    )?;
    Ok((grid, m))
}

/// Matches σ_t to `target` (Pa) at `pair` (module doc). `grid`: the grid's records, whose
/// runs at `pair` give the bracket and are not repeated. `coarse`: a coarser scale's root
/// finder (σ_t, flexural strength), the multi-fidelity start (module doc); the grid then
/// gives no bracket.
#[allow(clippy::too_many_arguments)]
pub fn match_tensile_strength(
    beam: &GeneratedSpecimen,
    pair: FamilyMember,
    target: f64,
    grid: &[RunRecord],
    params: &FlexureStageParams,
    ctx: &RunContext<'_>,
    stage: &str,
    coarse: Option<&CoarseSolution>,
) -> Result<FlexureMatch> {
    let progress = ctx.progress;
    params.validate()?;
    positive("flexure target", target)?;
    let mut known: Vec<(f64, f64)> = grid
        .iter()
        .filter(|r| r.strengths.cohesion.to_bits() == pair.cohesion.to_bits())
        .map(|r| (r.strengths.tensile_strength, r.peak_stress))
        .collect();
    known.sort_by(|a, b| a.0.total_cmp(&b.0));
    progress.begin(stage, params.max_iterations + 2);
    let mut resp = FlexureResponse {
        beam,
        pair,
        ctx,
        known: known.clone(),
        runs: Vec::new(),
        progress,
        stage,
    };
    let from_grid = known
        .windows(2)
        .find(|w| (w[0].1 - target) * (w[1].1 - target) <= 0.0)
        .map(|w| [w[0].0, w[1].0]);
    if let Some(coarse) = coarse {
        let x0 = coarse.parameter;
        let bounds = [0.25 * x0, 4.0 * x0];
        let root = find_root_from_coarse(&mut resp, target, coarse, bounds, &params.root(target));
        progress.end(stage);
        return finish_match(beam, pair, root?, bounds, resp.runs, ctx);
    }
    let mut bracket = from_grid.unwrap_or(params.bracket);
    if from_grid.is_none() {
        for _ in 0..params.bracket_expansions {
            resp.prefetch(&bracket)?;
            let (lo, hi) = (resp.evaluate(bracket[0])?, resp.evaluate(bracket[1])?);
            if lo > target && hi > target {
                bracket = [0.5 * bracket[0], bracket[0]];
            } else if lo < target && hi < target {
                bracket = [bracket[1], 2.0 * bracket[1]];
            } else {
                break;
            }
        }
    }
    let root = find_root(
        &mut resp,
        target,
        bracket[0],
        bracket[1],
        &params.root(target),
    );
    progress.end(stage);
    finish_match(beam, pair, root?, bracket, resp.runs, ctx)
}

/// The match from the root finder's result: the run at its σ_t (made once more when it was a
/// grid point) and every run of the stage.
fn finish_match(
    beam: &GeneratedSpecimen,
    pair: FamilyMember,
    root: RootResult,
    bracket: [f64; 2],
    mut runs: Vec<RunOutcome>,
    ctx: &RunContext<'_>,
) -> Result<FlexureMatch> {
    // The answer may be a grid point: run it once more to keep its network (deterministic,
    // so the same peak).
    let best = match runs
        .iter()
        .position(|o| o.record.strengths.tensile_strength.to_bits() == root.parameter.to_bits())
    {
        Some(k) => runs[k].clone(),
        None => {
            let o = ctx.run(
                Protocol::Flexure,
                beam,
                &pair.at_tensile_strength(root.parameter),
            )?;
            runs.push(o.clone());
            o
        }
    };
    ctx.keep_only(runs.iter().map(|o| &o.record), &best.record);
    Ok(FlexureMatch {
        pair,
        root,
        bracket,
        runs: runs.into_iter().map(|o| o.record).collect(),
        best,
    })
}
