//! Stage (e): the Markdown report — calibrated parameters and predicted strengths next to the
//! experimental values and the paper's, with relative errors; the indentation family; the
//! flexure grid and root-finder history; the compression runs; timings of every run.

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use mesodem_calibration::{EnsembleSummary, MixtureSummary, signed_relative_error};

use crate::ensemble_markdown::ensemble_markdown;

mod lab_tests_section;
mod mixture_section;
mod runs_table;

use mixture_section::mixture_section;

/// How the whole run was made (for the report header and the JSON summary).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunMeta {
    /// The command line.
    pub command: String,
    /// Worker threads of the rayon pool (of each rank).
    pub threads: usize,
    /// Processes (MPI ranks) the runs were spread over.
    #[serde(default = "one_rank")]
    pub ranks: usize,
    /// Total wall time (s).
    pub wall_seconds: f64,
    /// Crate version.
    pub version: String,
    /// Notices for the reader of the report, one line each ("Read this first"): what the
    /// run left out and how to get it (the VTK series not replayed at Paper scale,
    /// [`crate::SeriesPlan::notice`]); absent from the JSON when there are none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

fn one_rank() -> usize {
    1
}

/// The JSON summary: run metadata and each mixture's summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// How the run was made.
    pub meta: RunMeta,
    /// One per mixture.
    pub mixtures: Vec<MixtureSummary>,
    /// The seed ensemble (`--seeds K`, K > 1): every member and the statistics.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ensemble: Option<EnsembleSummary>,
}

fn rel(ours: f64, reference: f64) -> String {
    signed_relative_error(ours, reference)
        .map_or_else(|| "–".into(), |e| format!("{:+.1} %", 100.0 * e))
}

fn mpa(x: f64) -> String {
    format!("{:.2}", x / 1e6)
}

/// The report (Markdown).
#[must_use]
pub fn report_markdown(summary: &Summary) -> String {
    let mut s = String::from("# mesodem calibration report\n\n");
    let m = &summary.meta;
    let _ = writeln!(
        s,
        "Yang et al., Appl. Sci. 2026, 16, 1230, reproduced with mesodem {}: `{}`, {} worker thread(s){}, **total wall time {:.1} s ({:.1} min)**.\n",
        m.version,
        m.command,
        m.threads,
        if m.ranks > 1 {
            format!(" on each of {} MPI ranks", m.ranks)
        } else {
            String::new()
        },
        m.wall_seconds,
        m.wall_seconds / 60.0
    );
    s.push_str("Read this first:\n\n");
    if summary.mixtures.iter().any(|x| x.indentation.synthetic) {
        s.push_str("- The indentation data are **SYNTHETIC** (drawn from the paper's Table 3 means and standard deviations; the paper's raw curves are not public).\n");
    }
    if summary.mixtures.iter().any(|x| {
        x.indentation
            .inversion
            .coefficients_source
            .contains("UNCONFIRMED")
    }) {
        s.push_str("- The hardness-scaling coefficients of the inversion are a reconstruction (UNCONFIRMED); the (c, φ) family inherits that.\n");
    } else {
        s.push_str("- The hardness-scaling coefficients of the inversion are computed by mesodem limit analysis (bounds and fit error in their source line and in docs/indentation.md §\"Hardness by limit analysis\"); the (c, φ) family inherits their accuracy.\n");
    }
    s.push_str("- The specimens are 2-D and, below the `Paper` scale, smaller than the paper's (same aspect ratios); strengths are plane-stress values (force / (length · thickness)).\n");
    s.push_str("- Flexure supports and punches carry Coulomb friction (see `protocols.support_friction` in summary.json): frictionless circles let a random beam drift and its seating never balance.\n");
    s.push_str("- Every run table gives, next to the wall time, the expected error of the run's numerical settings from the work–precision study (`docs/performance.md`); compression bands are limited by the trajectory sensitivity of quick prisms (peaks move by 6–40 % with any knob) and the quick beam's resolution is not converged.\n");
    if summary
        .mixtures
        .iter()
        .any(|x| x.scale != mesodem_calibration::SpecimenScale::Paper)
    {
        s.push_str("- Below the `Paper` scale the flexural strength is not converged in specimen size: at the paper's strengths (three seeds per mixture), Quick → Standard lowers the UCS by 11–22 % and the flexural strength by 20–22 %, and Standard → Paper lowers the flexural strength by 11–14 % more, the direct tension by 1–8 % and the UCS by 0–3 % (`docs/validation.md`, convergence in specimen scale). The calibrated σt carries the flexure's bias.\n");
    }
    let resumed: Vec<&MixtureSummary> = summary
        .mixtures
        .iter()
        .filter(|x| {
            x.from_ledger.is_some() || x.coarse.as_ref().is_some_and(|c| c.from_ledger.is_some())
        })
        .collect();
    if !resumed.is_empty() {
        let names: Vec<&str> = resumed.iter().map(|x| x.preset.name.as_str()).collect();
        let _ = writeln!(
            s,
            "- This pipeline was resumed (`--resume`): runs of {} were read back from the ledger, made by an earlier stretch. The total wall time above and each stage's \"this stretch\" time are this process's only; the \"recorded\" column of each stage table is what the calibration cost.",
            names.join(", ")
        );
    }
    for note in &m.notes {
        let _ = writeln!(s, "- {note}");
    }
    s.push('\n');
    if let Some(e) = &summary.ensemble {
        s.push_str(&ensemble_markdown(e));
    }
    for x in &summary.mixtures {
        mixture_section(&mut s, x);
    }
    s
}

/// "c_min–c_max, φ_min–φ_max" in MPa and degrees.
fn range_text(c: [f64; 2], f: [f64; 2]) -> String {
    format!(
        "{}–{}, {:.1}–{:.1}",
        mpa(c[0]),
        mpa(c[1]),
        f[0].to_degrees(),
        f[1].to_degrees()
    )
}

/// Both calibrations side by side (`paper --family both`): for each mixture, the run on the
/// inversion's (c, φ) family and the run on the paper's published ranges, beside the paper's
/// calibrated values and the targets. `inversion` and `paper` hold the same mixtures in the
/// same order.
#[must_use]
pub fn family_comparison_markdown(
    inversion: &[MixtureSummary],
    paper: &[MixtureSummary],
) -> String {
    let mut s =
        String::from("# Both calibrations: the inversion's family and the paper's ranges\n\n");
    s.push_str("| mixture | family | family range c (MPa), φ (°) | σt (MPa) | c (MPa) | φ (°) | flexure (MPa) | UCS (MPa) | ε at UCS (%) | E region (GPa) | tension (MPa) |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (a, b) in inversion.iter().zip(paper) {
        for (label, m) in [("inversion", a), ("paper's ranges", b)] {
            let range = match (m.family, m.inversion_family_range) {
                (mesodem_calibration::FamilySource::Paper, _) => m.preset.paper.map_or_else(
                    || "–".into(),
                    |q| range_text(q.cohesion_range, q.friction_angle_range),
                ),
                (_, Some([c, f])) => range_text(c, f),
                (_, None) => "–".into(),
            };
            let c = &m.calibrated;
            let _ = writeln!(
                s,
                "| {} | {label} | {range} | {} | {} | {:.2} | {} | {} | {:.3} | {:.2} | {} |",
                m.preset.name,
                mpa(c.tensile_strength),
                mpa(c.cohesion),
                c.friction_angle.to_degrees(),
                mpa(m.flexural_reading.read(m.flexural_strength)),
                mpa(m.compression.peak_stress),
                100.0 * m.compression.peak_strain,
                m.compression.region_modulus.unwrap_or(f64::NAN) / 1e9,
                mpa(m.tension.peak_stress)
            );
        }
        let t = &a.preset.targets;
        if let Some(q) = a.preset.paper {
            let _ = writeln!(
                s,
                "| {} | *the paper (PFC2D)* | | *{}* | *{}* | *{:.2}* | *{}* | *{}* | *{:.2}–{:.2}* | *{:.2}* | *{}* |",
                a.preset.name,
                mpa(q.strengths.tensile_strength),
                mpa(q.strengths.cohesion),
                q.strengths.friction_angle.to_degrees(),
                mpa(t.flexural_strength),
                mpa(t.compressive_strength),
                100.0 * t.failure_strain[0],
                100.0 * t.failure_strain[1],
                t.elastic_modulus / 1e9,
                mpa(q.tensile_prediction)
            );
        }
    }
    s.push_str("\nEach calibration's full report is in its sub-folder (`inversion/report.md`, `paper-family/report.md`).\n");
    s
}

#[cfg(test)]
mod tests {
    use super::mixture_section::flexure_reasons;
    use super::runs_table::runs_table;
    use mesodem_calibration::{Evaluation, RootFinderParams, RootResult, RootStop, RunRecord};
    use mesodem_protocols::Protocol;

    fn run(tensile_strength: f64) -> RunRecord {
        let (flexure, none) = (Protocol::Flexure, Vec::new());
        crate::test_record::test_record(flexure, tensile_strength, tensile_strength, none)
    }

    #[test]
    fn every_flexure_run_says_why_it_was_made() {
        // The target lay above the first bracket [5, 20] MPa, which was widened to [20, 40];
        // Brent then stepped to 30 and 27 MPa; the answer 27 MPa had a run already.
        let runs: Vec<RunRecord> = [5e6, 20e6, 40e6, 30e6, 27e6].map(run).to_vec();
        let evaluations = [20e6, 40e6, 30e6, 27e6]
            .map(|x| Evaluation {
                parameter: x,
                response: x,
            })
            .to_vec();
        let root = RootResult {
            parameter: 27e6,
            response: 27e6,
            target: 27e6,
            stop: RootStop::ResponseTolerance,
            evaluations,
            params: RootFinderParams {
                response_tolerance: 0.1e6,
                parameter_tolerance: 0.01e6,
                max_iterations: 10,
                noise_window: None,
            },
            noise_band: None,
        };
        assert_eq!(
            flexure_reasons(&runs, &root),
            [
                "bracket search (target outside the bracket)",
                "bracket end (lower)",
                "bracket end (upper)",
                "Brent step 1",
                "Brent step 2",
            ]
        );
        // A grid answer is run once more at the end for its network.
        let mut with_rerun = runs[1..3].to_vec();
        with_rerun.push(run(15e6));
        let grid_root = RootResult {
            parameter: 15e6,
            evaluations: vec![
                Evaluation {
                    parameter: 10e6,
                    response: 10e6,
                },
                Evaluation {
                    parameter: 20e6,
                    response: 20e6,
                },
            ],
            ..root
        };
        assert_eq!(
            flexure_reasons(&with_rerun, &grid_root)[2],
            "re-run at the answer (a grid value, for its network)"
        );
        let mut table = String::new();
        runs_table(&mut table, &runs, Some(&flexure_reasons(&runs, &root)));
        assert!(table.starts_with("| why | σt (MPa)"));
        assert!(table.contains("| Brent step 2 | 27.00 |"));
    }
}
