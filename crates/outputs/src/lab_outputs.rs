//! The lab tests' files (`paper --lab-tests`): the Brazilian splitting, the confined series
//! with its envelopes, the tension into the softening branch (σ–w, G_F) and the compression
//! under the servo, each a curves CSV and a figure from the summary's records and readings
//! (what a resumed pipeline reads back from its ledger), and the final-configuration VTK set
//! of each run. Columns and units: `docs/guide.md`.

use std::fmt::Write as _;

use mesodem_calibration::{
    LabRig, LabRunOutcomes, MixtureCalibration, MixtureSummary, RunOutcome, RunRecord, ServoRun,
    SofteningRun,
};

use crate::error::Result;
use crate::folder_files::{MixtureFiles, curves_csv};
use crate::plots::{Reference, Series, percent_mpa};

/// Writes the lab tests' files of `r` (nothing without the lab tests) into `files`.
pub(crate) fn lab_outputs(files: &mut MixtureFiles<'_>, r: &MixtureCalibration) -> Result<()> {
    let m = &r.summary;
    if let Some(s) = &m.splitting {
        splitting_outputs(files, m, s)?;
    }
    if !m.confined.is_empty() {
        confined_outputs(files, m)?;
    }
    if let Some(s) = &m.softening {
        softening_outputs(files, m, s)?;
    }
    if let Some(s) = &m.servo_compression {
        servo_outputs(files, m, s)?;
    }
    if let Some(lab) = &r.lab {
        for (kind, o, _) in named_lab_runs(lab) {
            files.vtk(&kind, o)?;
        }
    }
    Ok(())
}

/// The lab tests' runs in file order, each with its `<kind>` in the file names (`brazilian`,
/// `biaxial_<σ3>MPa` with σ3 in whole MPa, `softening`, `servo`) and its lab rig (`None`:
/// the pipeline's own rig); the VTK sets and the VTK series name them alike.
pub(crate) fn named_lab_runs(lab: &LabRunOutcomes) -> Vec<(String, &RunOutcome, Option<LabRig>)> {
    let mut runs = vec![("brazilian".to_string(), &lab.splitting, None)];
    for o in &lab.confined {
        let s3 = o.record.confined.map_or(0.0, |c| c.confining_stress);
        runs.push((format!("biaxial_{:.0}MPa", s3 / 1e6), o, None));
    }
    runs.push(("softening".into(), &lab.softening, Some(LabRig::Softening)));
    runs.push((
        "servo".into(),
        &lab.servo_compression,
        Some(LabRig::ServoCompression),
    ));
    runs
}

/// `curves/<slug>_brazilian.csv` (the long format: splitting stress 2P/(πDt) against δ/D)
/// and `<slug>_brazilian.svg`, with the direct tension strength for comparison.
fn splitting_outputs(
    files: &mut MixtureFiles<'_>,
    m: &MixtureSummary,
    s: &RunRecord,
) -> Result<()> {
    let csv = curves_csv(std::slice::from_ref(s));
    files.csv("brazilian", &csv)?;
    let series = [Series::line(
        format!("splitting strength {:.2} MPa", s.peak_stress / 1e6),
        percent_mpa(&s.curve, 1.0),
    )];
    let refs = [Reference::stress(
        "direct tension",
        m.tension.peak_stress,
        2,
    )];
    files.figure(
        "brazilian",
        &format!("{}: Brazilian splitting", m.preset.name),
        [
            "platen approach over the diameter δ/D (%)",
            "splitting stress 2P/(πDt) (MPa)",
        ],
        &series,
        &refs,
    )
}

/// `curves/<slug>_softening.csv` (`strain,stress_Pa,crack_opening_m`, one row per sample,
/// full precision: G_F is the trapezoidal ∫σ dw from the first row at the peak stress) and
/// `<slug>_softening.svg` (σ against w, G_F in the legend; not drawn without an opening).
fn softening_outputs(
    files: &mut MixtureFiles<'_>,
    m: &MixtureSummary,
    s: &SofteningRun,
) -> Result<()> {
    let opening = &s.reading.opening;
    let csv = softening_csv(s);
    files.csv("softening", &csv)?;
    if !s.reading.fits(s.record.curve.len()) {
        return Ok(());
    }
    let gf = s.reading.fracture_energy.map_or_else(
        || "no G_F".to_string(),
        |g| format!("G_F = {:.1} J/m²", g.value),
    );
    let gauge = s
        .reading
        .gauge_length
        .map_or_else(String::new, |l| format!(", gauge L_g = {:.1} mm", 1e3 * l));
    let series = [Series::line(
        format!("σ–w, {gf}{gauge}"),
        opening
            .iter()
            .zip(&s.record.curve)
            .map(|(o, p)| (1e6 * o, p[1] / 1e6))
            .collect(),
    )];
    let refs = [Reference::stress("peak", s.record.peak_stress, 2)];
    files.figure(
        "softening",
        &format!(
            "{}: direct tension into the softening branch ({gf})",
            m.preset.name
        ),
        ["crack opening w (µm)", "axial stress (MPa)"],
        &series,
        &refs,
    )
}

/// `curves/<slug>_servo.csv` (columns in `docs/guide.md`) and `<slug>_servo.svg`: the stress
/// against the axial strain (+) and the lateral strain (−), the peak and the switch to the
/// servo marked, the axial-control peak as a reference.
fn servo_outputs(files: &mut MixtureFiles<'_>, m: &MixtureSummary, s: &ServoRun) -> Result<()> {
    let curve = &s.record.curve;
    let series = s.reading.series.as_ref().filter(|x| x.fits(curve.len()));
    let switch = s.reading.tracking.as_ref().map(|t| t.gains.switch_index);
    let csv = servo_csv(s);
    files.csv("servo", &csv)?;

    let axial = |k: usize| (100.0 * curve[k][0], curve[k][1] / 1e6);
    let mut plotted = vec![Series::line("axial strain", percent_mpa(curve, 1.0))];
    if let Some(x) = series {
        plotted.push(Series::line(
            "lateral strain (−)",
            x.lateral_strain
                .iter()
                .zip(curve)
                .map(|(l, p)| (-100.0 * l, p[1] / 1e6))
                .collect(),
        ));
    }
    let marks = |k: usize| {
        let mut v = vec![axial(k)];
        if let Some(x) = series {
            v.push((-100.0 * x.lateral_strain[k], curve[k][1] / 1e6));
        }
        v
    };
    let peak = curve
        .iter()
        .position(|p| p[1].to_bits() == s.record.peak_stress.to_bits());
    if let Some(k) = peak {
        plotted.push(Series::marked(
            format!("peak {:.1} MPa", s.record.peak_stress / 1e6),
            marks(k),
        ));
    }
    if let Some(k) = switch.filter(|&k| k < curve.len()) {
        plotted.push(Series::marked(
            format!("switch to lateral control at {:.1} MPa", curve[k][1] / 1e6),
            marks(k),
        ));
    }
    let refs = [Reference::stress(
        "axial control peak",
        m.compression.peak_stress,
        1,
    )];
    files.figure(
        "servo",
        &format!(
            "{}: compression under the lateral-strain-rate servo",
            m.preset.name
        ),
        ["strain (%): axial (+), lateral (−)", "axial stress (MPa)"],
        &plotted,
        &refs,
    )
}

/// The softening CSV of `s`: `strain,stress_Pa,crack_opening_m` per sample, full precision
/// (`{:e}` reads back bit for bit); w empty where the reading has none.
fn softening_csv(s: &SofteningRun) -> String {
    let mut csv = String::from("strain,stress_Pa,crack_opening_m\n");
    for (k, p) in s.record.curve.iter().enumerate() {
        let _ = write!(csv, "{:e},{:e},", p[0], p[1]);
        if let Some(o) = s.reading.opening.get(k) {
            let _ = write!(csv, "{o:e}");
        }
        csv.push('\n');
    }
    csv
}

/// The servo CSV of `s` (columns in `docs/guide.md`), full precision; the time, lateral
/// strain and platen speed empty without the reading's series.
fn servo_csv(s: &ServoRun) -> String {
    let curve = &s.record.curve;
    let series = s.reading.series.as_ref().filter(|x| x.fits(curve.len()));
    let tracking = s.reading.tracking.as_ref();
    let switch = tracking.map(|t| t.gains.switch_index);
    let mut csv = String::from(
        "time_s,axial_strain,lateral_strain,stress_Pa,platen_speed_m_per_s,control,window_rate_per_s,set_point_error,window_quiet\n",
    );
    for (k, p) in curve.iter().enumerate() {
        match series {
            Some(x) => {
                let _ = write!(
                    csv,
                    "{:e},{:e},{:e},{:e},",
                    x.time[k], p[0], x.lateral_strain[k], p[1]
                );
                // each platen's mean speed over the interval ending at the sample
                if k > 0 && x.time[k] > x.time[k - 1] {
                    let v = 0.5 * x.initial_height * (p[0] - curve[k - 1][0])
                        / (x.time[k] - x.time[k - 1]);
                    let _ = write!(csv, "{v:e}");
                }
            }
            None => {
                let _ = write!(csv, ",{:e},,{:e},", p[0], p[1]);
            }
        }
        let lateral = switch.is_some_and(|i| k >= i);
        csv.push_str(if lateral { ",lateral," } else { ",axial," });
        let window = tracking.and_then(|t| t.windows.iter().find(|x| x.end == k).map(|x| (t, x)));
        if let Some((t, x)) = window {
            let error = x.rate / t.gains.set_point - 1.0;
            let _ = write!(csv, "{:e},{error:e},{}", x.rate, u8::from(x.quiet));
        } else {
            csv.push_str(",,");
        }
        csv.push('\n');
    }
    csv
}

/// The lab tests' confined series of `m` (`paper --lab-tests`): `curves/<slug>_biaxial.csv`
/// (q = σ₁ − σ₃ against the axial strain, one run per σ₃), `curves/<slug>_envelope.csv` (σ₃,
/// σ₁ at each peak) and the figures `<slug>_biaxial.svg` (the curves) and
/// `<slug>_envelope.svg` (the peaks with the fitted Mohr–Coulomb and Hoek–Brown envelopes,
/// where they fit).
fn confined_outputs(files: &mut MixtureFiles<'_>, m: &MixtureSummary) -> Result<()> {
    use mesodem_protocols::{fit_hoek_brown, fit_mohr_coulomb};
    let name = &m.preset.name;
    files.csv("biaxial", &curves_csv(&m.confined))?;
    let points: Vec<[f64; 2]> = m
        .confined
        .iter()
        .filter_map(|r| r.confined.and_then(|c| c.strength_point))
        .collect();
    let mut csv = String::from("sigma3_Pa,sigma1_Pa\n");
    for [s3, s1] in &points {
        let _ = writeln!(csv, "{s3:.9e},{s1:.9e}");
    }
    files.csv("envelope", &csv)?;
    let series: Vec<Series> = m
        .confined
        .iter()
        .filter_map(|r| {
            let c = r.confined?;
            Some(Series::line(
                format!("σ3 = {:.0} MPa", c.confining_stress / 1e6),
                percent_mpa(&r.curve, 1.0),
            ))
        })
        .collect();
    files.figure(
        "biaxial",
        &format!("{name}: confined (biaxial) compression"),
        ["axial strain (%)", "deviatoric stress σ1 − σ3 (MPa)"],
        &series,
        &[],
    )?;
    let top = points.iter().fold(0.0f64, |a, p| a.max(p[0]));
    let line = |f: &dyn Fn(f64) -> f64| -> Vec<(f64, f64)> {
        (0..=40)
            .map(|k| {
                let x = top * f64::from(k) / 40.0;
                (x / 1e6, f(x) / 1e6)
            })
            .collect()
    };
    let mut env = vec![Series::marked(
        "DEM peaks",
        points.iter().map(|p| (p[0] / 1e6, p[1] / 1e6)).collect(),
    )];
    if let Ok(f) = fit_mohr_coulomb(&points, 0.95) {
        env.push(Series::line(
            format!(
                "Mohr–Coulomb: c = {:.1} MPa, φ = {:.1}°",
                f.cohesion / 1e6,
                f.friction_angle.to_degrees()
            ),
            line(&|x| f.strength(x)),
        ));
    }
    if let Ok(h) = fit_hoek_brown(&points) {
        env.push(Series::line(
            format!(
                "Hoek–Brown: σc = {:.1} MPa, m = {:.2}",
                h.uniaxial_strength / 1e6,
                h.m
            ),
            line(&|x| h.strength(x)),
        ));
    }
    files.figure(
        "envelope",
        &format!("{name}: strength envelope (peaks of the confined runs)"),
        [
            "confining stress σ3 (MPa)",
            "axial stress σ1 at the peak (MPa)",
        ],
        &env,
        &[],
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesodem_calibration::{
        KineticRatios, ServoPostPeak, ServoReading, ServoSeries, SofteningReading,
    };
    use mesodem_protocols::Protocol;

    fn record(protocol: Protocol, curve: Vec<[f64; 2]>) -> RunRecord {
        let peak = curve.iter().map(|p| p[1]).fold(f64::MIN, f64::max);
        crate::test_record::test_record(protocol, 8e6, peak, curve)
    }

    fn servo(series: Option<ServoSeries>) -> ServoRun {
        let record = record(
            Protocol::Compression,
            vec![[0.0, 0.0], [1e-3, 40e6], [3e-3, 20e6]],
        );
        ServoRun {
            post_peak: ServoPostPeak::of(&record),
            record,
            reading: ServoReading {
                tracking: None,
                tracking_around_peak: None,
                post_peak_energy: None,
                kinetic_ratio: KineticRatios {
                    at_peak: 0.0,
                    max_after_peak: None,
                    max_quiet_after_peak: None,
                },
                series,
            },
        }
    }

    /// The rows read back bit for bit; without the reading's series (a ledger entry written
    /// before them) their cells are empty and the record's are still there.
    #[test]
    fn lab_csvs_hold_the_records_and_leave_missing_series_empty() {
        let curve = vec![[0.0, 0.0], [1e-4, 8.25e6], [2e-4, 1e6]];
        let mut soft = SofteningRun {
            record: record(Protocol::Tension, curve),
            reading: SofteningReading {
                post_peak_fraction: 0.05,
                gauge_length: None,
                fracture_energy: None,
                opening: vec![0.0, 1e-6 / 3.0, 2e-5],
            },
        };
        let csv = softening_csv(&soft);
        let row: Vec<f64> = csv
            .lines()
            .nth(2)
            .unwrap()
            .split(',')
            .map(|c| c.parse().unwrap())
            .collect();
        assert_eq!(
            row.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            [1e-4, 8.25e6, 1e-6 / 3.0].map(f64::to_bits)
        );
        assert!(soft.reading.fits(3) && !soft.reading.fits(2));
        soft.reading.opening.clear();
        assert!(!soft.reading.fits(3));
        assert_eq!(softening_csv(&soft).lines().nth(2), Some("1e-4,8.25e6,"));

        assert_eq!(
            servo_csv(&servo(None)).lines().collect::<Vec<_>>(),
            [
                "time_s,axial_strain,lateral_strain,stress_Pa,platen_speed_m_per_s,control,window_rate_per_s,set_point_error,window_quiet",
                ",0e0,,0e0,,axial,,,",
                ",1e-3,,4e7,,axial,,,",
                ",3e-3,,2e7,,axial,,,",
            ]
        );
        let series = ServoSeries {
            initial_height: 0.1,
            time: vec![0.0, 1e-3, 2e-3],
            lateral_strain: vec![0.0, 2e-4, 1e-3],
        };
        let csv = servo_csv(&servo(Some(series)));
        let rows: Vec<&str> = csv.lines().collect();
        assert_eq!(rows[1], "0e0,0e0,0e0,0e0,,axial,,,");
        // each platen: ½·0.1 m·(2e-3)/(1e-3 s) = 0.1 m/s
        let cells: Vec<&str> = rows[3].split(',').collect();
        assert_eq!(cells[..4], ["2e-3", "3e-3", "1e-3", "2e7"]);
        assert!((cells[4].parse::<f64>().unwrap() - 0.1).abs() < 1e-15);
    }
}
