//! The table of a stage's runs: strengths, peak, particles, steps, wall time, the expected
//! error band of the work–precision study and the throughput of each run.

use std::fmt::Write as _;

use mesodem_calibration::RunRecord;
use mesodem_protocols::Protocol;

use super::mpa;

/// The expected error band of a run: peak stress, strain at peak and modulus errors, marked
/// when a knob lies outside the study's range; a quantity the study cannot bound (its errors
/// do not converge toward the reference, `ErrorBands::expected`) reads "unresolved".
fn band(r: &RunRecord) -> String {
    r.expected_error.map_or_else(
        || "– (not studied)".into(),
        |e| {
            let part = |name: &str, x: f64, unresolved: bool| {
                if unresolved {
                    format!("{name} unresolved")
                } else {
                    format!("{name} {:.1} %", 100.0 * x)
                }
            };
            let parts = [
                part("σ", e.peak_stress, e.unresolved[0]),
                part("ε", e.peak_strain, e.unresolved[1]),
                part("E", e.modulus, e.unresolved[2]),
            ]
            .join(", ");
            let mark = if e.extrapolated { " †" } else { "" };
            match e.resolved_headline() {
                Some(h) if e.unresolved.iter().any(|&u| u) => {
                    format!("{parts}{mark} (resolved ≤ {:.1} %)", 100.0 * h)
                }
                Some(h) => format!("≤ {:.1} % ({parts}){mark}", 100.0 * h),
                None => format!("{parts}{mark}"),
            }
        },
    )
}

/// The run table; `reasons`, when given, one per run, fills a "why" column.
pub(super) fn runs_table(s: &mut String, runs: &[RunRecord], reasons: Option<&[String]>) {
    s.push_str(if reasons.is_some() { "| why | " } else { "| " });
    s.push_str(if runs.iter().any(|r| r.protocol == Protocol::Flexure) {
        "σt (MPa) | c (MPa) | φ (°) | peak (MPa; flexure read with the total punch load) | strain at peak (%) |"
    } else {
        "σt (MPa) | c (MPa) | φ (°) | peak (MPa) | strain at peak (%) |"
    });
    s.push_str(" particles | steps | wall (s) | expected error (study) | particle-steps/s |\n");
    s.push_str(if reasons.is_some() { "|---|" } else { "|" });
    s.push_str("---|---|---|---|---|---|---|---|---|---|\n");
    for (i, r) in runs.iter().enumerate() {
        if let Some(why) = reasons {
            let _ = write!(s, "| {} ", why.get(i).map_or("", String::as_str));
        }
        let _ = writeln!(
            s,
            "| {} | {} | {:.2} | {} | {:.4} | {} | {} | {:.2} | {} | {:.3e} |",
            mpa(r.strengths.tensile_strength),
            mpa(r.strengths.cohesion),
            r.strengths.friction_angle.to_degrees(),
            mpa(r.peak_stress),
            100.0 * r.peak_strain,
            r.particles,
            r.steps + r.seating_cycles,
            r.wall_seconds,
            band(r),
            r.particle_steps_per_second
        );
    }
    if runs.iter().any(|r| r.expected_error.is_some()) {
        s.push_str("\nExpected error (study): relative errors of peak stress σ, strain at peak ε and secant modulus E of the run's numerical settings (time step, loading velocity, damping, particle scale; N_r is a model parameter and not counted) against the converged reference of the work–precision study (`docs/performance.md`), never below the protocol's trajectory noise (the study's reference repeated with a 0.1 % longer step); † a setting lies outside the studied range, the band is that of the nearest studied value and understates the error; *unresolved*: the study's errors for that quantity do not converge toward its reference, so it bounds nothing.");
        if runs.iter().any(|r| r.protocol == Protocol::Compression) {
            s.push_str(" The compressive peak and its strain are unresolved on the study's quick prisms (every knob value moves the peak by 6–40 % without a trend); their uncertainty is the seed scatter of `--seeds K` and of the convergence table in `docs/validation.md`.");
        }
        if runs.iter().any(|r| r.protocol == Protocol::Flexure) {
            s.push_str(" Flexure bands hold the numerical knobs only: the quick beam's resolution is not converged (a 1.4× finer beam has 2.2× its flexural strength).");
        }
        s.push('\n');
    }
}
