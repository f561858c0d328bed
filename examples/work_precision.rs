//! Work–precision study of the three protocols (Yang et al. 2026, mixture M20L30): a converged
//! reference, then time-step safety, loading velocity, damping, flat-joint elements N_r and
//! particle size swept one at a time; CSV, SVG, recommended defaults and error bands (JSON).
//! Specimens: the quick genesis presets (prisms 4 × 8 mm, beam 9 × 2 mm), floaters and islands
//! removed (largest joint-connected cluster); the beam's supports and punches have Coulomb
//! friction 0.5, as the calibration's rig.
//!
//! `cargo run --release --example work_precision` (quick study, minutes on 2 cores);
//! `--quick` smoke run; `--full` the fuller study; `--out DIR` (default target/work_precision).

use std::path::PathBuf;

use clap::Parser;
use mesodem_protocols::work_precision::{
    SpecimenCache, quick_test, recommended_extras, write_csv, write_svg,
};
use mesodem_protocols::*;

/// Work–precision study of flexure, compression and tension (M20L30).
#[derive(Parser)]
#[command(version)]
struct Args {
    /// Smoke run: coarse reference, few values, no resolution sweep.
    #[arg(long)]
    quick: bool,
    /// Fuller study: finer reference, wider sweeps (hours on 2 cores).
    #[arg(long, conflicts_with = "quick")]
    full: bool,
    /// Output folder.
    #[arg(long, default_value = "target/work_precision")]
    out: PathBuf,
    /// Protocols, comma-separated.
    #[arg(long, default_value = "tension,compression,flexure")]
    protocols: String,
}

#[derive(Debug, thiserror::Error)]
enum Error {
    #[error(transparent)]
    Protocol(#[from] ProtocolError),
    #[error("{0}")]
    Other(String),
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), Error> {
    let args = Args::parse();
    let level = match (args.quick, args.full) {
        (true, _) => StudyLevel::Smoke,
        (_, true) => StudyLevel::Full,
        _ => StudyLevel::Quick,
    };
    std::fs::create_dir_all(&args.out).map_err(|e| Error::Other(e.to_string()))?;
    let (mut reports, mut recs) = (Vec::new(), Vec::new());
    for name in args.protocols.split(',') {
        let (preset, test) =
            quick_test(name).ok_or_else(|| Error::Other(format!("unknown protocol `{name}`")))?;
        let mut cache = SpecimenCache::new(preset);
        let mut factory =
            |s: &Setting| cache.case(s, |scale, n| eprintln!("  scale {scale}: {n} particles"));
        let mut sweep = Sweep::standard(test, level);
        let mut report = run_sweep(&sweep, &mut factory, |r| eprintln!("{r}"))?;
        let noise = report.noise_floor().unwrap_or(0.0);
        let strict = recommend(&report, Tolerance::default());
        let tolerance = Tolerance {
            noise_floor: noise,
            ..Tolerance::default()
        };
        let rec = recommend(&report, tolerance);
        // damping and N_r are model choices (Table 4; strengths calibrated at N_r = 2): kept
        let paper = Setting {
            particle_scale: 2.0,
            ..Setting::PAPER
        };
        sweep.extra = recommended_extras(paper, &rec, &strict);
        extend_sweep(&sweep, &mut report, &sweep.extra, &mut factory, |r| {
            eprintln!("{r}")
        })?;
        for (label, value, why) in &report.skipped {
            println!("{name}: {label} = {value} skipped: {why}");
        }
        let stem = args.out.join(name);
        write_csv(&stem.with_extension("csv"), &report.rows)?;
        write_svg(&stem.with_extension("svg"), &report)?;
        println!(
            "{name}: noise floor {noise:.2e}; load average {:?}",
            report.load_average
        );
        for (r, s) in rec.iter().zip(&strict) {
            println!(
                "{name}: {} = {} (work ×{:.3}, headline {:.2e}, peak {:.2e}); strict 2 %/1 %: {}",
                r.knob.name(),
                r.value,
                r.work_ratio,
                r.headline_error,
                r.peak_stress_error,
                s.value
            );
        }
        recs.extend(rec);
        reports.push(report);
    }
    let bands = ErrorBands::from_reports(&reports, &format!("examples/work_precision {level:?}"));
    let json =
        serde_json::to_string_pretty(&(bands, recs)).map_err(|e| Error::Other(e.to_string()))?;
    mesodem_packing::write_atomic(&args.out.join("error_bands.json"), json.as_bytes())
        .map_err(|e| Error::Other(e.to_string()))?;
    println!("wrote {}", args.out.display());
    Ok(())
}
