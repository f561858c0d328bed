//! Work–precision study of the three protocols (Yang et al. 2026, mixture M20L30): a converged
//! reference, then time-step safety, loading velocity, damping, flat-joint elements N_r and
//! particle size swept one at a time; CSV, SVG, recommended defaults and error bands (JSON).
//! Prisms: quick genesis presets, floaters and islands removed (largest joint-connected
//! cluster). Flexure: a disordered lattice beam of the quick size (9 × 2 mm, R = 0.05 mm ×
//! scale) with the genesis law, because quick genesis beams do not seat yet (the rough bottom
//! rocks on the supports).
//!
//! `cargo run --release --example work_precision` (quick study, minutes on 2 cores);
//! `--quick` smoke run; `--full` the fuller study; `--out DIR` (default target/work_precision).

use std::collections::HashMap;
use std::path::PathBuf;

use clap::Parser;
use mesodem_contact::{FlatJointedMaterial, LinearLaw, MaterialContact};
use mesodem_packing::{Geometry, Paste, Specimen, SpecimenPreset, generate, paper_mixture};
use mesodem_protocols::work_precision::{write_csv, write_svg};
use mesodem_protocols::*;

#[derive(Parser)]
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

type Prepared = (Specimen<MaterialContact>, FlatJointedMaterial);

/// The specimen of `preset` at particle scale `scale` (paste median = scale × PASTE_MEDIAN).
fn specimen(preset: SpecimenPreset, scale: f64) -> Result<Prepared, ProtocolError> {
    let bad = |e: mesodem_packing::PackingError| ProtocolError::InvalidSpecimen {
        message: e.to_string(),
    };
    let mut g = preset.genesis(Paste::M20L30, 7).map_err(bad)?;
    g.mixture = paper_mixture(
        Paste::M20L30,
        mesodem_packing::presets::PASTE_MEDIAN * scale,
    )
    .map_err(bad)?;
    let made = generate(&g).map_err(bad)?;
    let law = made.provenance.law;
    if preset != SpecimenPreset::QuickFlexure {
        return Ok((largest_joint_cluster(&made), law));
    }
    let r = 0.05e-3 * scale;
    let beam = HexLattice {
        columns: (9e-3 / (2.0 * r)).round() as usize,
        rows: (2e-3 / (3f64.sqrt() * r)).round() as usize,
        radius: r,
        density: 2100.0,
        thickness: 1.0,
        symmetric: true,
    };
    Ok((disordered_lattice(&beam, &law, 7)?, law))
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
        let (preset, test) = match name {
            "compression" => (
                SpecimenPreset::QuickCompression,
                LabTest::Compression(Default::default()),
            ),
            "tension" => (
                SpecimenPreset::QuickTension,
                LabTest::Tension(Default::default()),
            ),
            "flexure" => {
                let f = Geometry::QUICK_FLEXURE.width / Geometry::FLEXURE.width;
                let c = FlexureConfig {
                    seat_damping: Some(0.7),
                    seat_tolerance: 1e-4,
                    ..FlexureConfig::default().scaled(f)
                };
                (SpecimenPreset::QuickFlexure, LabTest::Flexure(c))
            }
            other => return Err(Error::Other(format!("unknown protocol `{other}`"))),
        };
        let mut made: HashMap<u64, Prepared> = HashMap::new();
        let mut factory = |s: &Setting| -> Result<Case<_, LinearLaw, _>, ProtocolError> {
            let key = s.particle_scale.to_bits();
            if let std::collections::hash_map::Entry::Vacant(e) = made.entry(key) {
                let p = e.insert(specimen(preset, s.particle_scale)?);
                eprintln!(
                    "  scale {}: {} particles",
                    s.particle_scale,
                    p.0.particles.len()
                );
            }
            let (sp, law) = &made[&key];
            let (specimen, law) = with_flat_joint_elements(sp, law, s.elements)?;
            Ok(Case {
                specimen,
                law,
                wall_law: law.linear,
            })
        };
        let mut sweep = Sweep::standard(test, level);
        let mut report = run_sweep(&sweep, &mut factory, |r| eprintln!("{r}"))?;
        let noise = report.noise_floor().unwrap_or(0.0);
        let strict = recommend(&report, Tolerance::default());
        let rec = recommend(
            &report,
            Tolerance {
                noise_floor: noise,
                ..Tolerance::default()
            },
        );
        // damping and N_r are model choices (Table 4; strengths calibrated at N_r = 2): kept
        let paper = Setting {
            particle_scale: 2.0,
            ..Setting::PAPER
        };
        let chosen = |rs: &[Recommendation]| {
            let pick = |k: Knob| {
                rs.iter()
                    .find(|r| r.knob == k)
                    .map_or(paper.value(k), |r| r.value)
            };
            paper
                .with(Knob::TimeStepSafety, pick(Knob::TimeStepSafety))
                .with(Knob::LoadingVelocity, pick(Knob::LoadingVelocity))
        };
        sweep.extra = vec![
            ("paper".into(), paper),
            ("recommended".into(), chosen(&rec)),
        ];
        if chosen(&strict) != chosen(&rec) {
            sweep
                .extra
                .push(("recommended_strict".into(), chosen(&strict)));
        }
        extend_sweep(&sweep, &mut report, &sweep.extra, &mut factory, |r| {
            eprintln!("{r}")
        })?;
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
