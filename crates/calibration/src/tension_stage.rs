//! Stage (d) (Yang et al. 2026, §4.3.4): the direct-tension response predicted with the
//! calibrated (σ_t, c, φ) on the prism — a prediction, nothing is fitted to it.

use mesodem_packing::GeneratedSpecimen;

use crate::error::Result;
use crate::run_context::RunContext;
use crate::run_record::RunOutcome;
use crate::strengths::Strengths;
use mesodem_protocols::Protocol;

/// Runs the tension test on `prism` with the calibrated strengths.
pub fn predict_tension(
    prism: &GeneratedSpecimen,
    strengths: &Strengths,
    ctx: &RunContext<'_>,
    stage: &str,
) -> Result<RunOutcome> {
    ctx.progress.begin(stage, 1);
    let o = ctx.run(Protocol::Tension, prism, strengths);
    if let Ok(o) = &o {
        ctx.progress.advance(
            stage,
            &format!(
                "{:.2} MPa at {:.4} %",
                o.record.peak_stress / 1e6,
                100.0 * o.record.peak_strain
            ),
        );
    }
    ctx.progress.end(stage);
    o
}
