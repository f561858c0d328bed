//! Analyses a folder of indentation curves: Oliver–Pharr per indent, quality control, grid
//! statistics, Gaussian-mixture phases (k by BIC), microporomechanics inversion, and writes
//! `indents.csv`, `summary.json`, `modulus_hardness.svg`, `c_alpha.svg`.
//!
//! Usage: `cargo run --release --example indentation_folder -- [FOLDER] [OUTPUT_DIR]`.
//! Without a folder, a seeded synthetic 10 × 10 grid is written to a temporary directory.
//! The hardness-scaling coefficients are the reference note's reconstruction (UNCONFIRMED);
//! every output says so.

use mesodem_indentation::Error;
use mesodem_indentation::elastic_scaling::PorousScheme;
use mesodem_indentation::gaussian_mixture::{
    ComponentCount, GaussianMixtureParams, free_parameters,
};
use mesodem_indentation::grid_report::{GridParams, GridSummary, analyse_folder, write_text};
use mesodem_indentation::hardness_scaling::HardnessCoefficients;
use mesodem_indentation::homogenisation::{Scheme, paste_aggregate_3d};
use mesodem_indentation::inversion::{InversionParams, invert};
use mesodem_indentation::plots::{plot_c_alpha, plot_modulus_hardness};
use mesodem_indentation::synthetic::write_synthetic_grid;
use mesodem_indentation::{IdealBerkovich, elastic::Isotropic};
use std::path::PathBuf;

fn run() -> Result<(), Error> {
    let mut args = std::env::args().skip(1);
    let folder = match args.next() {
        Some(f) => PathBuf::from(f),
        None => {
            let dir = std::env::temp_dir().join("mesodem_indentation_synthetic_grid");
            write_synthetic_grid(&dir, 2026)?;
            println!(
                "no folder given: wrote a synthetic 10 x 10 grid to {}",
                dir.display()
            );
            dir
        }
    };
    let out = args
        .next()
        .map_or_else(|| folder.join("results"), PathBuf::from);
    std::fs::create_dir_all(&out).map_err(|e| Error::Io {
        path: out.display().to_string(),
        message: e.to_string(),
    })?;

    let report = analyse_folder(&folder, &IdealBerkovich, &GridParams::default())?;
    write_text(&out.join("indents.csv"), &report.to_csv())?;
    plot_modulus_hardness(&report, &out.join("modulus_hardness.svg"))?;
    let s = report.statistics;
    println!(
        "{} accepted, {} rejected ({:.1} % discarded)",
        s.accepted,
        s.rejected,
        100.0 * s.discarded_fraction()
    );
    if let (Some(m), Some(h)) = (s.indentation_modulus, s.hardness) {
        println!(
            "M = {:.2} ± {:.3} GPa, H = {:.3} ± {:.3} GPa",
            m.mean / 1e9,
            m.std / 1e9,
            h.mean / 1e9,
            h.std / 1e9
        );
        let paste = Isotropic::from_young_poisson(0.96 * m.mean, 0.2)?;
        let agg = Isotropic::from_young_poisson(70e9, 0.17)?;
        let mt = paste_aggregate_3d(paste, agg, 0.35, Scheme::MoriTanaka { matrix: 0 })?;
        println!(
            "paste E = {:.2} GPa (nu 0.2) + 35 % aggregate: MT composite E = {:.2} GPa",
            0.96 * m.mean / 1e9,
            mt.young() / 1e9
        );
    }
    for r in report.rows.iter().filter(|r| r.reason.is_some()) {
        println!(
            "  {}: {:?} ({})",
            r.name,
            r.status,
            r.reason.as_deref().unwrap_or("")
        );
    }

    let values = report.accepted_values();
    // Phases by BIC over k = 1..=3, where there are more indents than free parameters.
    let k_max = (1..=3).rev().find(|&k| values.len() > free_parameters(k));
    let phases = match k_max {
        Some(max) => Some(report.deconvolve_phases(&GaussianMixtureParams {
            components: ComponentCount::ByBic { max },
            ..Default::default()
        })?),
        None => None,
    };
    if let Some(g) = &phases {
        println!(
            "Gaussian mixture: {} phase(s) by BIC ({:?})",
            g.phases.len(),
            g.candidates
                .iter()
                .map(|c| (c.components, c.bic.round()))
                .collect::<Vec<_>>()
        );
        for p in &g.phases {
            println!(
                "  weight {:.3}: M = {:.2} ± {:.2} GPa, H = {:.3} ± {:.3} GPa, rho {:.2}",
                p.weight,
                p.modulus_mean / 1e9,
                p.modulus_std / 1e9,
                p.hardness_mean / 1e9,
                p.hardness_std / 1e9,
                p.correlation
            );
        }
    }

    let scaling = HardnessCoefficients::reconstruction(PorousScheme::SelfConsistent);
    let inversion = if values.len() >= 4 {
        let inv = invert(&values, &scaling, &InversionParams::default())?;
        plot_c_alpha(&inv, &out.join("c_alpha.svg"))?;
        println!("inversion ({}):", inv.coefficients_source);
        println!(
            "  best alpha {:.3}, c_s {:.1} MPa, m_s {:.2} GPa; {:?}",
            inv.best.alpha,
            inv.best.cohesion / 1e6,
            inv.best.solid_modulus / 1e9,
            inv.identifiability
        );
        println!(
            "  admissible family ({:?} angles):",
            inv.friction_convention
        );
        for p in inv.admissible.iter().step_by(2) {
            println!(
                "    alpha {:.2} (phi {:>5.2} deg)  c_s {:7.1} MPa  J {:.5}",
                p.alpha,
                p.friction_angle_deg.unwrap_or(f64::NAN),
                p.cohesion / 1e6,
                p.objective
            );
        }
        Some(inv)
    } else {
        None
    };
    let mut summary = GridSummary::new(&report, inversion);
    if let Some(g) = phases {
        summary = summary.with_phases(g);
    }
    write_text(&out.join("summary.json"), &summary.to_json()?)?;
    println!("outputs in {}", out.display());
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
