//! Analyses a folder of indentation curves: Oliver–Pharr per indent (with the fit's quality
//! numbers and standard uncertainties), quality control, grid statistics, Gaussian-mixture
//! phases (k by BIC), microporomechanics inversion; writes `indents.csv`, `summary.json`,
//! `modulus_hardness.svg`, `c_alpha.svg`.
//!
//! Usage: `cargo run --release --example indentation_folder -- [FOLDER] [OUTPUT_DIR]
//! [--area-function C0,C1,…] [--poisson NU] [--fit-window LO,HI]` (`--help` lists them).
//! Without a folder, a seeded synthetic 10 × 10 grid is written to a temporary directory.
//! The hardness-scaling coefficients are mesodem's reconstruction (UNCONFIRMED);
//! every output names them in `coefficients_source` (the computed limit-analysis table,
//! `HardnessCoefficients::limit_analysis`, is not yet the default:
//! `docs/indentation.md §"Hardness by limit analysis"`).

use clap::Parser;
use mesodem_indentation::elastic_scaling::PorousScheme;
use mesodem_indentation::grid_analysis::{GridParams, GridSummary, analyse_folder, write_text};
use mesodem_indentation::hardness_scaling::HardnessCoefficients;
use mesodem_indentation::homogenisation::{Scheme, paste_aggregate_3d};
use mesodem_indentation::inversion::{InversionParams, invert};
use mesodem_indentation::plots::{plot_c_alpha, plot_modulus_hardness};
use mesodem_indentation::synthetic::write_synthetic_grid;
use mesodem_indentation::{AreaFunction, CalibratedSeries, IdealBerkovich, IndentationError};
use mesodem_indentation::{OliverPharrParams, elastic::Isotropic};
use std::path::PathBuf;

/// Oliver–Pharr analysis of a folder of instrument exports (.txt, .csv, .tsv, .dat).
#[derive(Parser)]
#[command(version)]
struct Args {
    /// Folder of curve files; without it a seeded synthetic grid is written and analysed.
    folder: Option<PathBuf>,
    /// Output folder [default: FOLDER/results].
    out: Option<PathBuf>,
    /// Calibrated tip area A = C0 h² + C1 h + C2 h^(1/2) + C3 h^(1/4) + …, coefficients for h
    /// in nm and A in nm² as the vendor gives them [default: ideal Berkovich, 24.5].
    #[arg(
        long,
        value_name = "C0,C1,…",
        value_delimiter = ',',
        allow_negative_numbers = true
    )]
    area_function: Vec<f64>,
    /// Sample Poisson ratio ν: adds E = (1 − ν²) M and u(E) to the outputs.
    #[arg(long, value_name = "NU")]
    poisson: Option<f64>,
    /// Unloading fit window, fractions of P_max.
    #[arg(
        long,
        value_name = "LO,HI",
        value_delimiter = ',',
        default_value = "0.4,0.98"
    )]
    fit_window: Vec<f64>,
}

fn run(args: Args) -> Result<(), IndentationError> {
    let folder = match args.folder {
        Some(f) => f,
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
    let out = args.out.unwrap_or_else(|| folder.join("results"));
    let area: Box<dyn AreaFunction> = if args.area_function.is_empty() {
        Box::new(IdealBerkovich)
    } else {
        Box::new(CalibratedSeries::from_nm(&args.area_function)?)
    };
    let params = GridParams {
        oliver_pharr: OliverPharrParams {
            sample_poisson_ratio: args.poisson,
            ..Default::default()
        }
        .with_fit_window(&args.fit_window)?,
        ..Default::default()
    };
    std::fs::create_dir_all(&out).map_err(|e| IndentationError::Io {
        path: out.display().to_string(),
        message: e.to_string(),
    })?;

    let analysis = analyse_folder(&folder, &*area, &params)?;
    write_text(&out.join("indents.csv"), &analysis.to_csv())?;
    plot_modulus_hardness(&analysis, &out.join("modulus_hardness.svg"))?;
    print!("{}", analysis.text_summary());
    if let Some(m) = analysis.statistics.indentation_modulus {
        let paste = Isotropic::from_young_poisson(0.96 * m.mean, 0.2)?;
        let agg = Isotropic::from_young_poisson(70e9, 0.17)?;
        let mt = paste_aggregate_3d(paste, agg, 0.35, Scheme::MoriTanaka { matrix: 0 })?;
        println!(
            "paste + 35 % aggregate: MT composite E = {:.2} GPa",
            mt.young() / 1e9
        );
    }

    let phases = analysis.phases_by_bic(3)?;
    if let Some(g) = &phases {
        println!("Gaussian mixture: {} phase(s) by BIC", g.phases.len());
        for p in &g.phases {
            println!(
                "  weight {:.3}: M = {:.2} ± {:.2} GPa, H = {:.3} ± {:.3} GPa",
                p.weight,
                p.modulus_mean / 1e9,
                p.modulus_std / 1e9,
                p.hardness_mean / 1e9,
                p.hardness_std / 1e9
            );
        }
    }
    let values = analysis.accepted_values();
    let scaling = HardnessCoefficients::reconstruction(PorousScheme::SelfConsistent);
    let inversion = if values.len() >= 4 {
        let inv = invert(&values, &scaling, &InversionParams::default())?;
        plot_c_alpha(&inv, &out.join("c_alpha.svg"))?;
        println!("inversion ({}):", inv.coefficients_source);
        println!(
            "  best alpha {:.3}, c_s {:.1} MPa, m_s {:.2} GPa; {:?}; {} admissible",
            inv.best.alpha,
            inv.best.cohesion / 1e6,
            inv.best.solid_modulus / 1e9,
            inv.identifiability,
            inv.admissible.len()
        );
        Some(inv)
    } else {
        None
    };
    let mut summary = GridSummary::new(&analysis, inversion);
    if let Some(g) = phases {
        summary = summary.with_phases(g);
    }
    write_text(&out.join("summary.json"), &summary.to_json()?)?;
    println!("outputs in {}", out.display());
    Ok(())
}

fn main() {
    if let Err(e) = run(Args::parse()) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
