//! Forward check against the paper's PFC2D model: the paper's calibrated strengths (σ_t, c, φ;
//! Yang et al. 2026 §4.3.2–4.3.4) on mesodem's specimens, with the deformability stage, for
//! several genesis seeds. What the strengths give is compared with the paper's numbers: it
//! judges the specimens and the contact law apart from any calibration.

use mesodem_core::checks::non_negative;
use mesodem_protocols::{CheckpointConfig, SupportKind};
use serde::{Deserialize, Serialize};

use crate::deformability_stage::{DeformabilityParams, calibrate_mixture_specimens};
use crate::dem_runs::{run_protocol, run_protocol_decomposed};
use crate::error::Result;
use crate::flexural_reading::FlexuralReading;
use crate::mixture_preset::MixturePreset;
use crate::rig_configs::RigConfigs;
use crate::specimens::mixture_specimens;
use mesodem_packing::SpecimenScale;
use mesodem_protocols::Protocol;
use mesodem_scene::RankComm;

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

/// Where a forward run keeps the checkpoints of its loading stages: one file per mixture,
/// seed and test in `dir`, written every `every_steps` steps and resumed from when present
/// (the specimens are regenerated bitwise from their seeds, so the fingerprint matches).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Checkpoints {
    /// Folder of the checkpoint files (the caller creates it).
    pub dir: std::path::PathBuf,
    /// Steps between two checkpoints (≥ 1).
    pub every_steps: u64,
}

/// What a forward run does besides the paper's strengths: the deformability stage, the tests,
/// the checkpoints, and the probes of the rigs' modelling choices.
#[derive(Debug, Clone, Copy, Default)]
pub struct ForwardOptions<'a> {
    /// The deformability stage's settings (`None`: the affine estimate of the contact moduli).
    pub deformability: Option<&'a DeformabilityParams>,
    /// The tests to run (any subset, run in the order flexure, compression, tension).
    pub protocols: &'a [Protocol],
    /// Where the loading stages keep their checkpoints (`None`: no checkpoints).
    pub checkpoints: Option<&'a Checkpoints>,
    /// Probe: Coulomb friction of the flexure beam's supports and punches (`None`: the rigs'
    /// [`mesodem_protocols::SUPPORT_FRICTION`], 0.5).
    pub support_friction: Option<f64>,
    /// Probe: seat the flexure beam on a pin and a roller
    /// ([`mesodem_protocols::SupportKind::PinAndRoller`]) instead of two frictional supports;
    /// the walls keep `support_friction` (0 makes the roller frictionless).
    pub pin_and_roller: bool,
    /// Worker threads of each DEM run's step (`None`: 1, the pipeline's rigs); the row does
    /// not depend on it, its wall time does ([`RigConfigs::with_run_threads`]).
    pub run_threads: Option<usize>,
}

/// Runs the forward check of `preset` (one of the paper's mixtures) at `scale` for `seed`:
/// the tests in `options.protocols`; the values of a test not run are NaN (`null` in JSON,
/// "—" in the table). The Paper-scale compression is most of a Paper-scale row's cost
/// (docs/validation.md), so the cheaper tests can be run alone.
///
/// With `comm` the DEM runs step on decomposed scenes over its ranks (collective: every rank
/// of `comm` calls it with the same arguments and gets the same row;
/// [`run_protocol_decomposed`]); the specimens and the deformability stage are computed on
/// every rank alike. That row is the same bits for any rank count, its wall time aside, and
/// differs from the plain runs' (`None`) by the rounding of the decomposed sums.
pub fn forward_run(
    preset: &MixturePreset,
    scale: SpecimenScale,
    seed: u64,
    options: &ForwardOptions<'_>,
    mut comm: Option<&mut dyn RankComm>,
) -> Result<ForwardRow> {
    let t = std::time::Instant::now();
    let s = preset.paper_strengths("forward check")?;
    let mut sp = mixture_specimens(preset, scale, seed)?;
    let mut deform = [f64::NAN; 2];
    if let Some(params) = options.deformability {
        let d = calibrate_mixture_specimens(preset, &mut sp, params)?;
        deform = [d.modulus_factor, d.stiffness_ratio];
    }
    let supports = if options.pin_and_roller {
        SupportKind::PinAndRoller
    } else {
        SupportKind::Frictional
    };
    let friction = options
        .support_friction
        .map(|mu| non_negative("support_friction", mu))
        .transpose()?;
    let mut settings = RigConfigs::paper(scale, preset.dem.damping, preset.dem.friction)
        .with_interface_strength(preset.dem.interface_strength_factor)
        .with_supports(supports, friction);
    if let Some(threads) = options.run_threads {
        settings = settings.with_run_threads(threads);
    }
    if let Some(ck) = options.checkpoints {
        let file = |test: &str| CheckpointConfig {
            path: ck
                .dir
                .join(format!("{}-{scale:?}-{seed}-{test}.ckpt", preset.name)),
            every_steps: ck.every_steps,
            resume: true,
            every_seconds: None,
        };
        settings.flexure.run.checkpoint = Some(file("flexure"));
        settings.compression.run.checkpoint = Some(file("compression"));
        settings.tension.run.checkpoint = Some(file("tension"));
    }
    let mut run = |p: Protocol, specimen| match comm.as_deref_mut() {
        Some(c) => run_protocol_decomposed(p, specimen, &s, &settings, c),
        None => run_protocol(p, specimen, &s, &settings),
    };
    let wanted = |p: Protocol| options.protocols.contains(&p);
    let flex = wanted(Protocol::Flexure)
        .then(|| run(Protocol::Flexure, &sp.beam.specimen))
        .transpose()?;
    let comp = wanted(Protocol::Compression)
        .then(|| run(Protocol::Compression, &sp.prism.specimen))
        .transpose()?;
    let ten = wanted(Protocol::Tension)
        .then(|| run(Protocol::Tension, &sp.prism.specimen))
        .transpose()?;
    let comp_rec = comp.as_ref().map(|o| &o.record);
    let or_nan = |x: Option<f64>| x.unwrap_or(f64::NAN);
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
        flexure: or_nan(flex.map(|o| o.record.peak_stress)),
        compression: or_nan(comp_rec.map(|r| r.peak_stress)),
        compression_strain: or_nan(comp_rec.map(|r| r.peak_strain)),
        modulus: or_nan(comp_rec.and_then(|r| r.region_modulus)),
        platen_modulus: or_nan(comp_rec.and_then(|r| r.modulus)),
        poisson: or_nan(comp_rec.and_then(|r| r.poisson_ratio)),
        tension: or_nan(ten.map(|o| o.record.peak_stress)),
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

/// `x` with `precision` decimals, or "—" for a value not measured (NaN).
fn cell(x: f64, precision: usize) -> String {
    if x.is_nan() {
        "—".to_owned()
    } else {
        format!("{x:.precision$}")
    }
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
            "| | {} | {} / {} | {:.2} / {:.2} | {}, {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.0} |",
            r.seed,
            r.particles[0],
            r.particles[1],
            r.joints_per_particle[0],
            r.joints_per_particle[1],
            cell(r.deformability[0], 3),
            cell(r.deformability[1], 2),
            cell(r.flexure / 1e6, 2),
            cell(FlexuralReading::OnePunch.read(r.flexure) / 1e6, 2),
            cell(r.compression / 1e6, 1),
            cell(100.0 * r.compression_strain, 3),
            cell(r.modulus / 1e9, 1),
            cell(r.platen_modulus / 1e9, 1),
            cell(r.poisson, 3),
            cell(r.tension / 1e6, 2),
            r.seconds
        );
    }
    let col = |f: &dyn Fn(&ForwardRow) -> f64, precision: usize| {
        let (m, sd) = mean_sd(&rows.iter().map(f).collect::<Vec<_>>());
        if m.is_nan() {
            "—".to_owned()
        } else {
            format!("{m:.precision$} ± {sd:.precision$}")
        }
    };
    let _ = writeln!(
        s,
        "| | **mean ± sd** | | | | {} | **{}** | **{}** | {} | **{}** | {} | {} | **{}** | |",
        col(&|r| r.flexure / 1e6, 2),
        col(&|r| FlexuralReading::OnePunch.read(r.flexure) / 1e6, 2),
        col(&|r| r.compression / 1e6, 1),
        col(&|r| 100.0 * r.compression_strain, 3),
        col(&|r| r.modulus / 1e9, 1),
        col(&|r| r.platen_modulus / 1e9, 1),
        col(&|r| r.poisson, 3),
        col(&|r| r.tension / 1e6, 2),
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
