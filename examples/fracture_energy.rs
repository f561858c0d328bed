//! Fracture energy G_F against specimen size: direct tension at the paper's strengths, with the
//! deformability stage (as `forward_check`), continued into the softening branch down to 5 % of
//! the peak, for each mixture, scale and genesis seed. G_F = ∫σ dw over the crack opening w
//! across the most damaged section (`mesodem_protocols::crack_opening`, `fracture_energy`;
//! Hillerborg, Modéer & Petersson 1976 define G_F as that area).
//!
//! `cargo run --release --example fracture_energy -- [--scales quick,standard] [--seeds 5,7,11]
//! [--mixture M20L30|F17.5M7.5L5|both] [--out FILE]`: one JSON row per run in FILE (default
//! `fracture-energy.json`) and a table on stdout.

use clap::{Parser, ValueEnum};
use mesodem_calibration::{
    CalibrationError, DeformabilityParams, MixturePreset, RigConfigs, SpecimenScale,
    calibrate_mixture_specimens, material, mixture_specimens,
};
use mesodem_protocols::{TensionConfig, run_tension};
use mesodem_runner::RunnerError;
use rayon::prelude::*;

/// Direct tension into the softening branch: G_F at several scales and seeds.
#[derive(Debug, Parser)]
struct Args {
    /// Scales (comma-separated).
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "quick,standard"
    )]
    scales: Vec<Scale>,
    /// Genesis seeds (comma-separated), run in parallel.
    #[arg(long, value_delimiter = ',', default_value = "5,7,11")]
    seeds: Vec<u64>,
    /// M20L30, F17.5M7.5L5 or both.
    #[arg(long, default_value = "both")]
    mixture: String,
    /// Stop when the stress falls below this fraction of the peak.
    #[arg(long, default_value_t = 0.05)]
    post_peak_fraction: f64,
    /// JSON file for the rows.
    #[arg(long, default_value = "fracture-energy.json")]
    out: std::path::PathBuf,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum Scale {
    Quick,
    Standard,
    Paper,
}

impl Scale {
    fn specimen_scale(self) -> SpecimenScale {
        match self {
            Self::Quick => SpecimenScale::Quick,
            Self::Standard => SpecimenScale::Standard,
            Self::Paper => SpecimenScale::Paper,
        }
    }
}

/// One run's row (SI units): G_F and the opening are `null` when the run ended before the
/// softening branch.
struct Row {
    mixture: String,
    scale: SpecimenScale,
    seed: u64,
    particles: usize,
    tension: f64,
    fracture_energy: Option<f64>,
    final_opening: Option<f64>,
    final_stress_fraction: Option<f64>,
    gauge_length: Option<f64>,
    stop: String,
    steps: u64,
    seconds: f64,
}

impl Row {
    fn json(&self) -> serde_json::Value {
        serde_json::json!({
            "mixture": self.mixture,
            "scale": format!("{:?}", self.scale),
            "seed": self.seed,
            "particles": self.particles,
            "tension_Pa": self.tension,
            "fracture_energy_J_per_m2": self.fracture_energy,
            "final_opening_m": self.final_opening,
            "final_stress_fraction": self.final_stress_fraction,
            "gauge_length_m": self.gauge_length,
            "stop": self.stop,
            "steps": self.steps,
            "seconds": self.seconds,
        })
    }
}

fn one(
    preset: &MixturePreset,
    scale: SpecimenScale,
    seed: u64,
    post_peak_fraction: f64,
) -> Result<Row, CalibrationError> {
    let t = std::time::Instant::now();
    let s = preset.paper_strengths("fracture energy")?;
    let mut sp = mixture_specimens(preset, scale, seed)?;
    calibrate_mixture_specimens(preset, &mut sp, &DeformabilityParams::default())?;
    let prism = &sp.prism.specimen;
    let law = material(
        &prism.provenance.law,
        &s,
        preset.dem.friction,
        preset.dem.interface_strength_factor,
    )?;
    let settings = RigConfigs::paper(scale, preset.dem.damping, preset.dem.friction);
    let cfg = TensionConfig {
        post_peak_fraction,
        ..settings.tension
    };
    let r = run_tension(prism, law, &cfg)?;
    let g = r.crack_opening.as_ref().and_then(|c| c.fracture_energy);
    Ok(Row {
        mixture: preset.name.clone(),
        scale,
        seed,
        particles: prism.particles.len(),
        tension: r.measurements.peak.map_or(f64::NAN, |p| p.stress),
        fracture_energy: g.map(|g| g.value),
        final_opening: g.map(|g| g.final_opening),
        final_stress_fraction: g.map(|g| g.final_stress_fraction),
        gauge_length: r.crack_opening.as_ref().map(|c| c.gauge_length),
        stop: format!("{:?}", r.measurements.stop),
        steps: r.measurements.steps,
        seconds: t.elapsed().as_secs_f64(),
    })
}

fn run() -> Result<(), RunnerError> {
    let a = Args::parse();
    let presets: Vec<MixturePreset> = MixturePreset::paper_mixtures()
        .into_iter()
        .filter(|p| a.mixture == "both" || p.name == a.mixture)
        .collect();
    let scales: Vec<SpecimenScale> = a.scales.iter().map(|s| s.specimen_scale()).collect();
    let seeds = &a.seeds;
    let jobs: Vec<(&MixturePreset, SpecimenScale, u64)> = presets
        .iter()
        .flat_map(|p| {
            scales
                .iter()
                .flat_map(move |&sc| seeds.iter().map(move |&s| (p, sc, s)))
        })
        .collect();
    let rows = jobs
        .par_iter()
        .map(|&(p, sc, s)| one(p, sc, s, a.post_peak_fraction))
        .collect::<Result<Vec<_>, _>>()?;
    println!(
        "| mixture | scale | seed | particles | tension (MPa) | G_F (J/m²) | w end (µm) | σ end/peak | stop | s |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for r in &rows {
        let opt = |x: Option<f64>, k: f64| x.map_or("—".into(), |v| format!("{:.3}", k * v));
        println!(
            "| {} | {:?} | {} | {} | {:.2} | {} | {} | {} | {} | {:.0} |",
            r.mixture,
            r.scale,
            r.seed,
            r.particles,
            r.tension / 1e6,
            opt(r.fracture_energy, 1.0),
            opt(r.final_opening, 1e6),
            opt(r.final_stress_fraction, 1.0),
            r.stop,
            r.seconds
        );
    }
    let values: Vec<serde_json::Value> = rows.iter().map(Row::json).collect();
    Ok(mesodem_outputs::write_json(&a.out, &values)?)
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
