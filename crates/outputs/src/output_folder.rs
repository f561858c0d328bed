//! Writes a pipeline's output folder: `report.md`, `summary.json`, `curves/*.csv`, the SVG
//! figures, and `vtk/*.vtk` (the final particles, force networks and crack patterns, one
//! configuration per run); [`write_series`](crate::write_series) adds `vtk/<run>.pvd` time series of `.vtu`
//! frames. Every file is written to a temporary name and renamed into place, so an
//! interrupted run never leaves a truncated file. Layout and columns: `docs/guide.md`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use mesodem_indentation::plots::plot_c_alpha;

use mesodem_calibration::{EnsembleSummary, MixtureCalibration, MixtureSummary, RunRecord};

use crate::error::{OutputError, Result};
use crate::folder_files::{MixtureFiles, curves_csv, figure, plot, write};
use crate::lab_outputs::lab_outputs;
use crate::plots::{Reference, Series, percent_mpa};
use crate::report::{RunMeta, Summary, family_comparison_markdown, report_markdown};

/// Writes every output of `results` into `dir` (created if needed); returns the files written.
pub fn write_outputs(
    dir: &Path,
    results: &[MixtureCalibration],
    meta: &RunMeta,
) -> Result<Vec<PathBuf>> {
    write_ensemble_outputs(dir, results, None, meta)
}

/// [`write_outputs`] with a seed ensemble's statistics in `summary.json` and `report.md`
/// (`results`: the ensemble's base-seed calibrations).
pub fn write_ensemble_outputs(
    dir: &Path,
    results: &[MixtureCalibration],
    ensemble: Option<&EnsembleSummary>,
    meta: &RunMeta,
) -> Result<Vec<PathBuf>> {
    let mut w = Vec::new();
    let (curves, vtk) = (dir.join("curves"), dir.join("vtk"));
    for d in [dir, curves.as_path(), vtk.as_path()] {
        std::fs::create_dir_all(d).map_err(|e| OutputError::write(d, e))?;
    }
    let summary = Summary {
        meta: meta.clone(),
        mixtures: results.iter().map(|r| r.summary.clone()).collect(),
        ensemble: ensemble.cloned(),
    };
    let json = serde_json::to_string_pretty(&summary).map_err(|e| OutputError::write(dir, e))?;
    write(&dir.join("summary.json"), &json, &mut w)?;
    write(&dir.join("report.md"), &report_markdown(&summary), &mut w)?;

    let mut fig5 = Vec::new();
    let (mut fig14, mut fig15) = (Vec::new(), Vec::new());
    for r in results {
        let m = &r.summary;
        let slug = m.preset.slug();
        let mut files = MixtureFiles {
            dir,
            curves: &curves,
            vtk: &vtk,
            slug: slug.clone(),
            written: &mut w,
        };
        let name = &m.preset.name;
        let t = &m.preset.targets;
        let ind = &m.indentation;
        let mut csv = String::from("modulus_Pa,hardness_Pa,synthetic\n");
        for v in &ind.values {
            let _ = writeln!(
                csv,
                "{:.6e},{:.6e},{}",
                v.modulus, v.hardness, ind.synthetic
            );
        }
        files.csv("indentation", &csv)?;
        let label = if ind.synthetic {
            format!("{name} (SYNTHETIC)")
        } else {
            name.clone()
        };
        fig5.push(Series::marked(
            label,
            ind.values
                .iter()
                .map(|v| (v.hardness / 1e9, v.modulus / 1e9))
                .collect(),
        ));
        plot(
            &dir.join(format!("c_alpha_{slug}.svg")),
            |p| plot_c_alpha(&ind.inversion, p).map_err(|e| OutputError::Calibration(e.into())),
            files.written,
        )?;

        let mut flex: Vec<RunRecord> = m.flexure_grid.clone();
        flex.extend(m.flexure_runs.iter().cloned());
        files.csv("flexure", &curves_csv(&flex))?;
        files.csv("compression", &curves_csv(&m.compression_runs))?;
        files.csv("tension", &curves_csv(std::slice::from_ref(&m.tension)))?;
        lab_outputs(&mut files, r)?;

        let pair_c = r.flexure.record.strengths.cohesion;
        // the flexure figure plots the reading the target uses, target line on the same reading
        let reading = m.flexural_reading;
        let read_flexure = |curve: &[[f64; 2]]| -> Vec<(f64, f64)> {
            let f = reading.load_fraction();
            percent_mpa(curve, 1.0)
                .into_iter()
                .map(|(e, y)| (e, f * y))
                .collect()
        };
        let flexure_axis = format!("flexural stress (MPa), {}", reading.label());
        let mut s10: Vec<Series> = m
            .flexure_grid
            .iter()
            .filter(|g| g.strengths.cohesion.to_bits() == pair_c.to_bits())
            .map(|g| {
                Series::line(
                    format!("σt {:.1} MPa (grid)", g.strengths.tensile_strength / 1e6),
                    read_flexure(&g.curve),
                )
            })
            .collect();
        s10.push(Series::line(
            format!(
                "σt {:.2} MPa (calibrated)",
                m.calibrated.tensile_strength / 1e6
            ),
            read_flexure(&r.flexure.record.curve),
        ));

        let s11: Vec<Series> = m
            .compression_runs
            .iter()
            .map(|c| {
                Series::line(
                    format!("c = {:.0} MPa", c.strengths.cohesion / 1e6),
                    percent_mpa(&c.curve, 1.0),
                )
            })
            .collect();
        // (file, title, axes, series, experiment's label, its strength): each with the
        // experimental strength as a reference line
        for (file, title, axes, series, experiment, strength) in [
            (
                format!("fig10b_flexure_{slug}.svg"),
                format!("{name}: flexural stress-strain (cf. paper Fig. 10b)"),
                ["equivalent flexural strain (%)", flexure_axis.as_str()],
                s10,
                "experiment ≈",
                t.flexural_strength,
            ),
            (
                format!("fig11_compression_{slug}.svg"),
                format!("{name}: uniaxial compression (cf. paper Fig. 11)"),
                ["axial strain (%)", "axial stress (MPa)"],
                s11,
                "experiment",
                t.compressive_strength,
            ),
        ] {
            let refs = [Reference::stress(experiment, strength, 0)];
            figure(&dir.join(file), &title, axes, &series, &refs, files.written)?;
        }

        fig14.push(Series::line(
            name.clone(),
            percent_mpa(&m.tension.curve, 1.0),
        ));
        fig15.push(Series::line(
            format!("{name} compression"),
            percent_mpa(&m.compression.curve, 1.0),
        ));
        fig15.push(Series::line(
            format!("{name} tension"),
            percent_mpa(&m.tension.curve, -1.0),
        ));

        files.vtk("flexure", &r.flexure)?;
        files.vtk("compression", &r.compression)?;
        files.vtk("tension", &r.tension)?;
    }
    figure(
        &dir.join("fig05_modulus_hardness.svg"),
        "Indentation modulus vs hardness (cf. paper Fig. 5)",
        ["hardness H (GPa)", "indentation modulus M (GPa)"],
        &fig5,
        &[],
        &mut w,
    )?;
    figure(
        &dir.join("fig14a_tension.svg"),
        "Direct tension, predicted (cf. paper Fig. 14a)",
        ["axial strain (%)", "axial stress (MPa)"],
        &fig14,
        &[],
        &mut w,
    )?;
    figure(
        &dir.join("fig15_uniaxial.svg"),
        "Compression (+) and tension (-) (cf. paper Fig. 15)",
        ["axial strain (%)", "axial stress (MPa)"],
        &fig15,
        &[],
        &mut w,
    )?;
    Ok(w)
}

/// Writes `families.md` into `dir`: the calibrations of the two families (`paper --family
/// both`) side by side ([`family_comparison_markdown`]); returns the file written.
pub fn write_family_comparison(
    dir: &Path,
    inversion: &[MixtureSummary],
    paper: &[MixtureSummary],
) -> Result<PathBuf> {
    let path = dir.join("families.md");
    let text = family_comparison_markdown(inversion, paper);
    mesodem_core::write_atomic(&path, text.as_bytes()).map_err(|e| OutputError::write(&path, e))?;
    Ok(path)
}
