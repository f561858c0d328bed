//! Forward check against the paper's PFC2D model: the paper's calibrated strengths (σ_t, c, φ;
//! Yang et al. 2026 §4.3.2–4.3.4) on mesodem's specimens, with the deformability stage, for
//! several genesis seeds. What the strengths give is compared with the paper's numbers: it
//! judges the specimens and the contact law apart from any calibration.

use serde::{Deserialize, Serialize};

use crate::deformability_stage::{DeformabilityParams, calibrate_mixture_specimens};
use crate::dem_runs::{Protocol, ProtocolSettings, run_protocol};
use crate::error::{CalibrationError, Result};
use crate::flexural_reading::FlexuralReading;
use crate::mixture_preset::MixturePreset;
use crate::specimens::{SpecimenScale, Strengths, mixture_specimens};

/// One seed's forward run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ForwardRow {
    /// Mixture name.
    pub mixture: String,
    /// Specimen scale.
    pub scale: SpecimenScale,
    /// Genesis seed (beam; the prism uses seed + 1).
    pub seed: u64,
    /// Particles of the beam and the prism.
    pub particles: [usize; 2],
    /// Flat joints per particle of the beam and the prism.
    pub joints_per_particle: [f64; 2],
    /// Deformability: modulus factor a and κ* (NaN pair when not run).
    pub deformability: [f64; 2],
    /// Flexural strength (Pa), ASTM reading (total punch load); the paper's reading is half
    /// ([`FlexuralReading::OnePunch`]).
    pub flexure: f64,
    /// Compressive strength (Pa).
    pub compression: f64,
    /// Strain at the compressive peak (-).
    pub compression_strain: f64,
    /// Compression modulus of the central region (Pa, 2-D).
    pub modulus: f64,
    /// Compression modulus from the platens (Pa, 2-D).
    pub platen_modulus: f64,
    /// Poisson ratio from the side gauges.
    pub poisson: f64,
    /// Direct-tension strength (Pa).
    pub tension: f64,
    /// Wall time of the three runs and the genesis (s).
    pub seconds: f64,
}

/// Runs the forward check of `preset` (one of the paper's mixtures) at `scale` for `seed`.
pub fn forward_run(
    preset: &MixturePreset,
    scale: SpecimenScale,
    seed: u64,
    deformability: Option<&DeformabilityParams>,
) -> Result<ForwardRow> {
    let t = std::time::Instant::now();
    let paper = preset.paper.ok_or(CalibrationError::MissingInput {
        stage: "forward check",
        what: "one of the paper's mixtures (its calibrated strengths)",
    })?;
    let mut sp = mixture_specimens(preset, scale, seed)?;
    let mut deform = [f64::NAN; 2];
    if let Some(params) = deformability {
        let d = calibrate_mixture_specimens(preset, &mut sp, params)?;
        deform = [d.modulus_factor, d.stiffness_ratio];
    }
    let s = Strengths {
        tensile_strength: paper.tensile_strength,
        cohesion: paper.cohesion,
        friction_angle: paper.friction_angle,
    };
    let settings = ProtocolSettings::paper(scale, preset.dem.damping, preset.dem.friction);
    let flex = run_protocol(Protocol::Flexure, &sp.beam.specimen, &s, &settings)?;
    let comp = run_protocol(Protocol::Compression, &sp.prism.specimen, &s, &settings)?;
    let ten = run_protocol(Protocol::Tension, &sp.prism.specimen, &s, &settings)?;
    let jpp = |x: &mesodem_packing::GeneratedSpecimen| {
        mesodem_packing::joints_per_particle(&x.particles, &x.contacts)
    };
    Ok(ForwardRow {
        mixture: preset.name.clone(),
        scale,
        seed,
        particles: [
            sp.beam.specimen.particles.len(),
            sp.prism.specimen.particles.len(),
        ],
        joints_per_particle: [jpp(&sp.beam.specimen), jpp(&sp.prism.specimen)],
        deformability: deform,
        flexure: flex.record.peak_stress,
        compression: comp.record.peak_stress,
        compression_strain: comp.record.peak_strain,
        modulus: comp.record.region_modulus.unwrap_or(f64::NAN),
        platen_modulus: comp.record.modulus.unwrap_or(f64::NAN),
        poisson: comp.record.poisson_ratio.unwrap_or(f64::NAN),
        tension: ten.record.peak_stress,
        seconds: t.elapsed().as_secs_f64(),
    })
}

/// Mean and sample standard deviation of `x` (sd 0 for one value).
#[must_use]
pub fn mean_sd(x: &[f64]) -> (f64, f64) {
    let n = x.len().max(1) as f64;
    let m = x.iter().sum::<f64>() / n;
    let v = if x.len() > 1 {
        x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (n - 1.0)
    } else {
        0.0
    };
    (m, v.sqrt())
}

/// The Markdown table of `rows` (one mixture and scale), per seed and as mean ± sd, beside the
/// paper's numbers.
#[must_use]
pub fn forward_table(preset: &MixturePreset, rows: &[ForwardRow]) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let t = &preset.targets;
    let p = preset.paper;
    let _ = writeln!(
        s,
        "| {} | seed | particles (beam / prism) | joints per particle | a, κ* | flexure, ASTM (MPa) | flexure, one punch (MPa) | UCS (MPa) | ε at peak (%) | E region (GPa) | E platens (GPa) | ν | tension (MPa) | wall (s) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
        preset.name
    );
    for r in rows {
        let _ = writeln!(
            s,
            "| | {} | {} / {} | {:.2} / {:.2} | {:.3}, {:.2} | {:.2} | {:.2} | {:.1} | {:.3} | {:.1} | {:.1} | {:.3} | {:.2} | {:.0} |",
            r.seed,
            r.particles[0],
            r.particles[1],
            r.joints_per_particle[0],
            r.joints_per_particle[1],
            r.deformability[0],
            r.deformability[1],
            r.flexure / 1e6,
            FlexuralReading::OnePunch.read(r.flexure) / 1e6,
            r.compression / 1e6,
            100.0 * r.compression_strain,
            r.modulus / 1e9,
            r.platen_modulus / 1e9,
            r.poisson,
            r.tension / 1e6,
            r.seconds
        );
    }
    let col = |f: &dyn Fn(&ForwardRow) -> f64| mean_sd(&rows.iter().map(f).collect::<Vec<_>>());
    let (f, fs) = col(&|r| r.flexure / 1e6);
    let (f1, f1s) = col(&|r| FlexuralReading::OnePunch.read(r.flexure) / 1e6);
    let (c, cs) = col(&|r| r.compression / 1e6);
    let (e, es) = col(&|r| 100.0 * r.compression_strain);
    let (m, ms) = col(&|r| r.modulus / 1e9);
    let (mp, mps) = col(&|r| r.platen_modulus / 1e9);
    let (nu, nus) = col(&|r| r.poisson);
    let (tn, tns) = col(&|r| r.tension / 1e6);
    let _ = writeln!(
        s,
        "| | **mean ± sd** | | | | {f:.2} ± {fs:.2} | **{f1:.2} ± {f1s:.2}** | **{c:.1} ± {cs:.1}** | {e:.3} ± {es:.3} | **{m:.1} ± {ms:.1}** | {mp:.1} ± {mps:.1} | {nu:.3} ± {nus:.3} | **{tn:.2} ± {tns:.2}** | |"
    );
    let _ = writeln!(
        s,
        "| | **paper** | | | | | {:.1} | {:.0} | {:.2}–{:.2} | {:.2} | | {:.2} | {:.2} (PFC2D) | |",
        t.flexural_strength / 1e6,
        t.compressive_strength / 1e6,
        100.0 * t.failure_strain[0],
        100.0 * t.failure_strain[1],
        t.elastic_modulus / 1e9,
        t.poisson_ratio,
        p.map_or(f64::NAN, |q| q.tensile_prediction / 1e6)
    );
    s
}
