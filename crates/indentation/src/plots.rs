//! SVG plots: the M–H cloud of a grid (paper Fig. 5) and the c–α family of the inversion.

use crate::error::{IndentationError, Result};
use crate::grid_analysis::{GridAnalysis, IndentStatus};
use crate::inversion::InversionResult;
use plotters::prelude::*;
use std::path::Path;

fn out<E: std::fmt::Display>(e: E) -> IndentationError {
    IndentationError::Output {
        message: e.to_string(),
    }
}

fn range(v: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    let lo = v.clone().fold(f64::INFINITY, f64::min);
    let hi = v.fold(f64::NEG_INFINITY, f64::max);
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    let pad = 0.05 * (hi - lo).max(1e-9 * hi.abs().max(1.0));
    (lo - pad, hi + pad)
}

/// M (GPa) against H (GPa) for accepted (blue) and rejected (red) indents; the SVG is drawn
/// in memory and written atomically ([`crate::grid_analysis::write_text`]).
pub fn plot_modulus_hardness(analysis: &GridAnalysis, path: &Path) -> Result<()> {
    let pts: Vec<(f64, f64, bool)> = analysis
        .rows
        .iter()
        .filter_map(|r| {
            Some((
                r.hardness? / 1e9,
                r.indentation_modulus? / 1e9,
                r.status == IndentStatus::Accepted,
            ))
        })
        .collect();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (640, 480)).into_drawing_area();
        root.fill(&WHITE).map_err(out)?;
        let (x0, x1) = range(pts.iter().map(|p| p.0));
        let (y0, y1) = range(pts.iter().map(|p| p.1));
        let mut chart = ChartBuilder::on(&root)
            .caption("Indentation modulus vs hardness", ("sans-serif", 20))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(out)?;
        chart
            .configure_mesh()
            .x_desc("H (GPa)")
            .y_desc("M (GPa)")
            .draw()
            .map_err(out)?;
        chart
            .draw_series(
                pts.iter()
                    .filter(|p| p.2)
                    .map(|p| Circle::new((p.0, p.1), 3, BLUE.filled())),
            )
            .map_err(out)?;
        chart
            .draw_series(
                pts.iter()
                    .filter(|p| !p.2)
                    .map(|p| Cross::new((p.0, p.1), 4, RED)),
            )
            .map_err(out)?;
        root.present().map_err(out)?;
    }
    crate::grid_analysis::write_text(path, &svg)
}

/// c_s (MPa) against α over the profile, admissible members highlighted; the title carries
/// the coefficients' provenance. Written atomically like [`plot_modulus_hardness`].
pub fn plot_c_alpha(inv: &InversionResult, path: &Path) -> Result<()> {
    let all: Vec<(f64, f64)> = inv
        .profile
        .iter()
        .map(|p| (p.alpha, p.cohesion / 1e6))
        .collect();
    let adm: Vec<(f64, f64)> = inv
        .admissible
        .iter()
        .map(|p| (p.alpha, p.cohesion / 1e6))
        .collect();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (640, 480)).into_drawing_area();
        root.fill(&WHITE).map_err(out)?;
        let (x0, x1) = range(all.iter().map(|p| p.0));
        let (y0, y1) = range(
            adm.iter()
                .chain(&all)
                .map(|p| p.1)
                .filter(|v| v.is_finite()),
        );
        let mut chart = ChartBuilder::on(&root)
            .caption(
                if inv.coefficients_source.contains("UNCONFIRMED") {
                    "c-alpha family (coefficients: reconstruction, UNCONFIRMED)"
                } else {
                    "c-alpha family (coefficients: mesodem limit analysis)"
                },
                ("sans-serif", 16),
            )
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(out)?;
        chart
            .configure_mesh()
            .x_desc("alpha (Drucker-Prager)")
            .y_desc("c_s (MPa)")
            .draw()
            .map_err(out)?;
        chart
            .draw_series(LineSeries::new(all, &BLACK))
            .map_err(out)?;
        chart
            .draw_series(adm.iter().map(|p| Circle::new(*p, 3, RED.filled())))
            .map_err(out)?;
        root.present().map_err(out)?;
    }
    crate::grid_analysis::write_text(path, &svg)
}
