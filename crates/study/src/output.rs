//! CSV and SVG output of a work–precision study, both written atomically (temporary file, then
//! rename).

use std::fmt::Write as _;
use std::path::Path;

use plotters::prelude::*;

use mesodem_protocols::ProtocolError;

use crate::{Knob, SweepResults, SweepRow};

fn io_error(path: &Path, message: impl std::fmt::Display) -> ProtocolError {
    ProtocolError::Io {
        path: path.display().to_string(),
        message: message.to_string(),
    }
}

fn write(path: &Path, bytes: &[u8]) -> Result<(), ProtocolError> {
    mesodem_core::write_atomic(path, bytes).map_err(|e| io_error(path, e))
}

/// The CSV header of [`write_csv`].
pub const CSV_HEADER: &str = "protocol,knob,label,value,time_step_safety,velocity_factor,\
damping,elements,particle_scale,particles,time_step_s,steps,seat_steps,wall_time_s,\
particle_steps,particle_steps_per_s,stop,peak_stress_pa,peak_strain,modulus_pa,\
peak_stress_error,peak_strain_error,modulus_error,headline_error,energy_balance_error,\
kinetic_to_stored";

/// Writes `rows` as CSV (one line per run, [`CSV_HEADER`] first; missing values empty).
pub fn write_csv(path: &Path, rows: &[SweepRow]) -> Result<(), ProtocolError> {
    let opt = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x:e}"));
    let mut s = String::from(CSV_HEADER);
    s.push('\n');
    for r in rows {
        let st = &r.setting;
        // writing to a String cannot fail
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{:e},{},{},{:.4},{:e},{:e},{:?},{},{},{},{},{},{},{},{:e},{}",
            r.protocol.name(),
            r.knob.map_or("reference", Knob::name),
            r.label,
            r.value,
            st.time_step_safety,
            st.velocity_factor,
            st.damping,
            st.elements,
            st.particle_scale,
            r.particles,
            r.time_step,
            r.steps,
            r.seat_steps,
            r.wall_time,
            r.particle_steps,
            r.particle_steps_per_s,
            r.stop,
            opt(r.peak_stress),
            opt(r.peak_strain),
            opt(r.modulus),
            opt(r.peak_stress_error),
            opt(r.peak_strain_error),
            opt(r.modulus_error),
            opt(r.headline_error()),
            r.energy_balance_error,
            opt(r.kinetic_to_stored),
        );
    }
    write(path, s.as_bytes())
}

/// Smallest error drawn on the log axis (the reference's zero error is not drawn).
const ERROR_FLOOR: f64 = 1e-5;

/// A log–log plot of the headline error (the largest of the peak-stress, peak-strain and
/// modulus errors) against wall time, one polyline per knob, ordered by wall time.
pub fn write_svg(path: &Path, results: &SweepResults) -> Result<(), ProtocolError> {
    let series: Vec<(Knob, Vec<(f64, f64)>)> = Knob::ALL
        .iter()
        .map(|&k| {
            let mut pts: Vec<(f64, f64)> = results
                .rows
                .iter()
                .filter(|r| r.knob == Some(k))
                .filter_map(|r| Some((r.wall_time, r.headline_error()?.max(ERROR_FLOOR))))
                .filter(|p| p.0 > 0.0 && p.0.is_finite() && p.1.is_finite())
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            (k, pts)
        })
        .filter(|(_, p)| !p.is_empty())
        .collect();
    let all = series.iter().flat_map(|(_, p)| p.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, 0.0f64, f64::INFINITY, 0.0f64);
    for &(x, y) in all {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    if !(x0.is_finite() && y0.is_finite()) {
        (x0, x1, y0, y1) = (1e-3, 1.0, ERROR_FLOOR, 1.0);
    }
    let (x0, x1) = (x0 / 1.5, x1 * 1.5);
    let (y0, y1) = ((y0 / 2.0).min(5e-3), (y1 * 2.0).max(0.05));
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (720, 520)).into_drawing_area();
        let e = |m: String| io_error(path, m);
        root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
        let title = format!(
            "{}: headline error vs wall time (load avg {})",
            results.protocol.name(),
            results.load_average[0].map_or("n/a".to_owned(), |l| format!("{l:.1}"))
        );
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(42)
            .y_label_area_size(60)
            .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
            .map_err(|x| e(x.to_string()))?;
        chart
            .configure_mesh()
            .x_desc("wall time (s)")
            .y_desc("max relative error")
            .draw()
            .map_err(|x| e(x.to_string()))?;
        let tol = [(x0, 0.02), (x1, 0.02)];
        chart
            .draw_series(LineSeries::new(tol, BLACK.mix(0.4)))
            .map_err(|x| e(x.to_string()))?
            .label("2 % tolerance")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 16, y)], BLACK.mix(0.4)));
        for (i, (knob, pts)) in series.iter().enumerate() {
            let colour = Palette99::pick(i).to_rgba();
            chart
                .draw_series(LineSeries::new(pts.iter().copied(), colour.stroke_width(2)))
                .map_err(|x| e(x.to_string()))?
                .label(knob.name())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 16, y)], colour));
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled())))
                .map_err(|x| e(x.to_string()))?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|x| e(x.to_string()))?;
        root.present().map_err(|x| e(x.to_string()))?;
    }
    write(path, svg.as_bytes())
}
