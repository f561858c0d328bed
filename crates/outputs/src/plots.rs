//! SVG plots (plotters) in the spirit of the paper's figures: Fig. 5 (M–H cloud), Fig. 10b
//! (flexural stress–strain), Fig. 11b–c (compression), Fig. 14a (tension), Fig. 15 (both).
//! One generic chart of labelled series and horizontal reference lines.

use std::path::Path;

use plotters::prelude::*;

use crate::error::{OutputError, Result};

/// One labelled series.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// (x, y) in plot units.
    pub points: Vec<(f64, f64)>,
    /// Draw as markers instead of a line.
    pub markers: bool,
}

impl Series {
    /// The series `label` of `points` drawn as a line.
    #[must_use]
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            markers: false,
        }
    }

    /// The series `label` of `points` drawn as markers.
    #[must_use]
    pub fn marked(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            markers: true,
        }
    }
}

/// A horizontal reference line (an experimental value).
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    /// Legend text.
    pub label: String,
    /// y value.
    pub y: f64,
}

impl Reference {
    /// The line at the stress `pa` (Pa) drawn in MPa, labelled `"{name} {MPa} MPa"` with
    /// `decimals` decimals.
    #[must_use]
    pub fn stress(name: &str, pa: f64, decimals: usize) -> Self {
        Self {
            label: format!("{name} {:.*} MPa", decimals, pa / 1e6),
            y: pa / 1e6,
        }
    }
}

fn bounds(series: &[Series], refs: &[Reference]) -> ((f64, f64), (f64, f64)) {
    let xs = series.iter().flat_map(|s| s.points.iter().map(|p| p.0));
    let ys = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .chain(refs.iter().map(|r| r.y));
    let span = |v: &mut dyn Iterator<Item = f64>| {
        let (lo, hi) = v
            .filter(|x| x.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x), b.max(x))
            });
        if !(lo.is_finite() && hi.is_finite()) {
            return (0.0, 1.0);
        }
        let pad = 0.05 * (hi - lo).max(1e-12 * hi.abs().max(1.0));
        (lo - pad, hi + pad)
    };
    let (mut xs, mut ys) = (xs, ys);
    (span(&mut xs), span(&mut ys))
}

/// Writes an SVG chart of `series` and `refs` to `path`: drawn in memory, then written
/// atomically (temporary file and rename), so a failed or interrupted run leaves no partial
/// file.
pub fn chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    refs: &[Reference],
) -> Result<()> {
    let e = |message: String| OutputError::write(path, message);
    let ((x0, x1), (y0, y1)) = bounds(series, refs);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (760, 520)).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
        let mut c = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(42)
            .y_label_area_size(62)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|x| e(x.to_string()))?;
        c.configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .draw()
            .map_err(|x| e(x.to_string()))?;
        for (k, s) in series.iter().enumerate() {
            let colour = Palette99::pick(k).to_rgba();
            if s.markers {
                c.draw_series(s.points.iter().map(|&p| Circle::new(p, 3, colour.filled())))
                    .map_err(|x| e(x.to_string()))?
                    .label(s.label.clone())
                    .legend(move |(x, y)| Circle::new((x + 10, y), 3, colour.filled()));
            } else {
                c.draw_series(LineSeries::new(
                    s.points.iter().copied(),
                    colour.stroke_width(2),
                ))
                .map_err(|x| e(x.to_string()))?
                .label(s.label.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                });
            }
        }
        for (k, r) in refs.iter().enumerate() {
            let colour = Palette99::pick(series.len() + k).to_rgba();
            let y = r.y;
            c.draw_series(DashedLineSeries::new(
                vec![(x0, y), (x1, y)],
                8,
                5,
                colour.stroke_width(1),
            ))
            .map_err(|x| e(x.to_string()))?
            .label(r.label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
        }
        c.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperLeft)
            .draw()
            .map_err(|x| e(x.to_string()))?;
        root.present().map_err(|x| e(x.to_string()))?;
    }
    mesodem_core::write_atomic(path, svg.as_bytes()).map_err(|x| e(x.to_string()))
}

/// (strain %, stress MPa) of a (strain, stress) curve in SI, `sign` = ±1.
#[must_use]
pub fn percent_mpa(curve: &[[f64; 2]], sign: f64) -> Vec<(f64, f64)> {
    curve
        .iter()
        .map(|p| (100.0 * sign * p[0], sign * p[1] / 1e6))
        .collect()
}
