//! One DEM test run as the calibration sees it: the protocol call (from `mesodem-protocols`),
//! its wall time, steps and particle-steps per second, and the compact record the report,
//! the CSV files and the plots use.

use std::time::Instant;

use mesodem_contact::{FlatJointedMaterial, MaterialContact};
use mesodem_packing::presets::PASTE_MEDIAN;
use mesodem_packing::{GeneratedSpecimen, GenesisRecord, Specimen, SpecimenContact};
pub(crate) use mesodem_protocols::Protocol;
use mesodem_protocols::{
    BiaxialConfig, BrazilianConfig, CompressionConfig, FlexureConfig, ForceSegment, Measurements,
    ProtocolError, ReuseError, StopReason, TensionConfig, TrajectoryStore, run_biaxial_observed,
    run_brazilian_observed, run_compression_observed, run_compression_reusing,
    run_flexure_observed, run_flexure_reusing, run_tension_observed, run_tension_reusing,
};
use mesodem_scene::{Crack, Observer};
use mesodem_study::{ErrorBands, ExpectedError, Setting};
use serde::{Deserialize, Serialize};

use crate::error::{CalibrationError, Result};
use crate::recorder::{FrameRecorder, LastParticles, RecordedFrames};
use crate::specimens::{Strengths, material, wall_law};
use crate::stage_reuse::StageStores;
use mesodem_packing::SpecimenScale;

/// Protocol settings of the pipeline.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProtocolSettings {
    /// Flexure rig (lengths scaled to the beam).
    pub flexure: FlexureConfig,
    /// Compression rig.
    pub compression: CompressionConfig,
    /// Tension rig.
    pub tension: TensionConfig,
    /// Brazilian rig ([`Protocol::Brazilian`], not a calibration stage: a run description's
    /// `[brazilian]` table; absent from older files, which read as the default).
    #[serde(default)]
    pub brazilian: BrazilianConfig,
    /// Biaxial rig ([`Protocol::Biaxial`], not a calibration stage: a run description's
    /// `[biaxial]` table, σ₃ its `confining_stress`; absent from older files, which read as
    /// the default). Its walls are the compression platens' (friction `platen_friction`).
    #[serde(default)]
    pub biaxial: BiaxialConfig,
    /// Coulomb friction of the flexure supports and punches, and of the Brazilian platens.
    /// The paper does not give it; frictionless circular supports leave a random beam free to
    /// drift sideways, so its seating never balances, and a disk between frictionless flat
    /// platens turns and slides out (default 0.5).
    pub support_friction: f64,
    /// Coulomb friction of the compression platens (paper: frictionless, 0).
    pub platen_friction: f64,
    /// Residual friction μ of unbonded elements (paper Table 4: 0).
    pub joint_friction: f64,
    /// Paste volume median of the specimens over the paper's
    /// (`mesodem_packing::presets::PASTE_MEDIAN`): the work–precision study's particle scale,
    /// used only to look up the expected error of each run (default 1).
    #[serde(default = "unit_scale")]
    pub particle_scale: f64,
}

fn unit_scale() -> f64 {
    1.0
}

/// Grip speed of the pipeline's tension runs over the paper's 10 mm/s: the fastest of the
/// work–precision study (`docs/performance.md`, quick study of 2026-12-17) whose tensile peak
/// moves by ≤ 1 % against the reference at half the paper's rate (×4: 0.63 %; ×8: 1.1 %).
/// Compression and flexure keep the paper's rates: their rate effect is not resolved on quick
/// specimens.
pub const TENSION_VELOCITY_FACTOR: f64 = 4.0;

impl ProtocolSettings {
    /// The paper's rigs at `scale`, loading damping `damping` (Table 4: 0.1), seating damping
    /// 0.7, each run single-threaded; the tension grips at [`TENSION_VELOCITY_FACTOR`] × the
    /// paper's 10 mm/s (the work–precision study's loading-rate answer).
    #[must_use]
    pub fn paper(scale: SpecimenScale, damping: f64, joint_friction: f64) -> Self {
        let mut flexure = FlexureConfig::default().scaled(scale.beam_factor());
        flexure.seat_damping = Some(0.7);
        flexure.run.damping = damping;
        flexure.run.threads = 1;
        let mut compression = CompressionConfig::default();
        compression.run.damping = damping;
        compression.run.threads = 1;
        let mut tension = TensionConfig::default();
        tension.grip_velocity *= TENSION_VELOCITY_FACTOR;
        tension.run.damping = damping;
        tension.run.threads = 1;
        let mut brazilian = BrazilianConfig::default();
        brazilian.run.damping = damping;
        brazilian.run.threads = 1;
        let mut biaxial = BiaxialConfig::default();
        biaxial.run.damping = damping;
        biaxial.run.threads = 1;
        Self {
            flexure,
            compression,
            tension,
            brazilian,
            biaxial,
            support_friction: mesodem_protocols::SUPPORT_FRICTION,
            platen_friction: 0.0,
            joint_friction,
            particle_scale: scale.paste_median() / PASTE_MEDIAN,
        }
    }

    /// The work–precision setting of `protocol`'s runs with flat joints of `elements` elements:
    /// time-step safety and loading damping of the rig, loading velocity over the paper's, and
    /// [`Self::particle_scale`].
    #[must_use]
    pub fn study_setting(&self, protocol: Protocol, elements: usize) -> Setting {
        let (run, velocity) = match protocol {
            Protocol::Flexure => (&self.flexure.run, self.flexure.punch_velocity),
            Protocol::Compression => (&self.compression.run, self.compression.platen_velocity),
            Protocol::Tension => (&self.tension.run, self.tension.grip_velocity),
            Protocol::Brazilian => (&self.brazilian.run, self.brazilian.platen_velocity),
            Protocol::Biaxial => (&self.biaxial.run, self.biaxial.platen_velocity),
        };
        Setting {
            time_step_safety: run.time_step_safety,
            velocity_factor: velocity / protocol.paper_velocity(),
            damping: run.damping,
            elements,
            particle_scale: self.particle_scale,
        }
    }

    /// The expected error of `protocol`'s runs from the work–precision study
    /// ([`ErrorBands::study`]); `None` where the study has no bands for the protocol.
    #[must_use]
    pub fn expected_error(&self, protocol: Protocol, elements: usize) -> Option<ExpectedError> {
        ErrorBands::study().expected(protocol, &self.study_setting(protocol, elements))
    }
}

/// What every stage's runs share: the rig settings, where progress goes, and the ledger that
/// keeps finished runs (a resumable pipeline, [`crate::resume`]).
#[derive(Clone, Copy)]
pub struct RunContext<'a> {
    /// Rig settings.
    pub settings: &'a ProtocolSettings,
    /// Progress receiver.
    pub progress: &'a dyn crate::progress::Progress,
    /// Where finished runs are kept and looked up; `None`: every run is made afresh.
    pub ledger: Option<&'a crate::resume::MixtureLedger>,
    /// VTK frames kept in memory by every run made here ([`run_protocol_with_frames`]), so
    /// the accepted runs' series need no replay; 0: none.
    pub frames: u64,
    /// The stages' trajectory stores ([`crate::stage_reuse`]); `None`: every run from
    /// scratch. Runs that keep frames are not served (their recorder watches every step).
    pub reuse: Option<&'a StageStores>,
}

impl<'a> RunContext<'a> {
    /// A context without a ledger.
    #[must_use]
    pub fn new(
        settings: &'a ProtocolSettings,
        progress: &'a dyn crate::progress::Progress,
    ) -> Self {
        Self {
            settings,
            progress,
            ledger: None,
            frames: 0,
            reuse: None,
        }
    }

    /// This context for the `k`-th of runs made in parallel: only the first is served by the
    /// trajectory stores (and records into them), so which run a store serves, and the
    /// steps it saves, do not depend on the threads' timing.
    #[must_use]
    pub fn served_if_first(&self, k: usize) -> Self {
        Self {
            reuse: if k == 0 { self.reuse } else { None },
            ..*self
        }
    }

    /// Runs `protocol` on `specimen` at `s` ([`run_protocol`]), or takes it from the ledger
    /// ([`crate::resume::MixtureLedger::run`]: the same outcome, bit for bit).
    pub fn run(
        &self,
        protocol: Protocol,
        specimen: &GeneratedSpecimen,
        s: &Strengths,
    ) -> Result<RunOutcome> {
        let make = |settings: &ProtocolSettings, frames| match (self.reuse, frames) {
            (Some(stores), 0) => run_protocol_reusing(protocol, specimen, s, settings, stores),
            _ => run_protocol_with_frames(protocol, specimen, s, settings, frames),
        };
        match self.ledger {
            // a run continued from its checkpoint has no frames before it: its series is a
            // replay
            Some(l) => l.run(protocol, s, self.settings, |settings, continued| {
                make(settings, if continued { 0 } else { self.frames })
            }),
            None => make(self.settings, self.frames),
        }
    }
}

/// The compact record of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Which test.
    pub protocol: Protocol,
    /// Bond strengths of the run.
    pub strengths: Strengths,
    /// Peak stress (Pa): flexural strength, compressive strength or tensile strength.
    pub peak_stress: f64,
    /// Strain at the peak (-).
    pub peak_strain: f64,
    /// Secant modulus over the protocol's window (Pa, 2-D), if crossed.
    pub modulus: Option<f64>,
    /// Compression only: the modulus of the central measurement region over the same window
    /// (its average stress over its displacement-gradient strain; Pa, 2-D). The paper's
    /// moduli come from strain gauges on the cylinders' middle (§2.2.1), so this is the
    /// reading to compare with them; the platen reading adds the seating of the end faces.
    #[serde(default)]
    pub region_modulus: Option<f64>,
    /// Compression only: the Poisson ratio from the side gauges over the same window.
    #[serde(default)]
    pub poisson_ratio: Option<f64>,
    /// Why the run ended.
    pub stop: StopReason,
    /// Particles in the specimen.
    pub particles: usize,
    /// Loading steps.
    pub steps: u64,
    /// Seating cycles (flexure only; 0 otherwise).
    pub seating_cycles: u64,
    /// Wall time of the protocol call (s).
    pub wall_seconds: f64,
    /// particles × (steps + seating cycles) / wall time.
    pub particle_steps_per_second: f64,
    /// Elements broken in tension / shear.
    pub broken: [u64; 2],
    /// (strain, stress) of the curve.
    pub curve: Vec<[f64; 2]>,
    /// Expected relative errors of the run's numerical settings (time step, loading velocity,
    /// damping, particle scale; N_r is the model's, not counted) from the work–precision study
    /// ([`ErrorBands::study`]); `None` where the study has no bands for the protocol (flexure).
    #[serde(default)]
    pub expected_error: Option<ExpectedError>,
    /// Biaxial only: the confinement and the strength point ([`ConfinedReading`]). Always
    /// written: the ledger's entries are postcard, which has no field names to skip by.
    #[serde(default)]
    pub confined: Option<ConfinedReading>,
}

/// What a biaxial run adds to its record (its curve is q = σ₁ − σ₃ against the axial strain):
/// the strength point of the envelope and how well the confinement held
/// ([`mesodem_protocols::BiaxialResult`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ConfinedReading {
    /// The confining stress σ₃ the side walls held (Pa).
    pub confining_stress: f64,
    /// (σ₃,m, σ₁) at the peak (Pa): the point the envelopes are fitted to.
    pub strength_point: Option<[f64; 2]>,
    /// max |σ₃,m − σ₃|/σ₃ over every sample up to the peak; `None` at σ₃ = 0.
    pub confinement_error: Option<f64>,
    /// The same over the steady samples (no element broken in the interval).
    pub steady_confinement_error: Option<f64>,
}

/// A run with what the VTK and network outputs need.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunOutcome {
    /// The record.
    pub record: RunRecord,
    /// Contact-force network at the end.
    pub network_final: Vec<ForceSegment>,
    /// Broken elements.
    pub cracks: Vec<Crack>,
    /// The particles when the test ended (the configuration of `network_final`).
    pub particles_final: mesodem_core::Particles,
    /// Particle positions at the start of loading (m), the reference of the displacements.
    pub reference_positions: Vec<mesodem_core::Vec2>,
    /// The run's VTK frames when it was made with a frame count ([`run_protocol_with_frames`]);
    /// `None` for runs taken from a ledger or made without one (their series is a replay).
    /// Not part of the result: it never changes equality and is never serialised.
    #[serde(skip)]
    pub frames: Option<std::sync::Arc<RecordedFrames>>,
}

fn outcome(
    protocol: Protocol,
    strengths: Strengths,
    particles: usize,
    m: Measurements,
    curve: Vec<[f64; 2]>,
    seating_cycles: u64,
    wall_seconds: f64,
) -> Result<RunOutcome> {
    let peak = m.peak.ok_or(CalibrationError::NoPeak {
        protocol: protocol.name(),
    })?;
    if m.stop == StopReason::MaxSteps {
        return Err(CalibrationError::RunNotFinished {
            protocol: protocol.name(),
            max_steps: m.max_steps,
        });
    }
    let work = particles as f64 * (m.steps + seating_cycles) as f64;
    Ok(RunOutcome {
        record: RunRecord {
            protocol,
            strengths,
            peak_stress: peak.stress,
            peak_strain: peak.strain,
            modulus: m.modulus,
            region_modulus: None,
            poisson_ratio: None,
            stop: m.stop,
            particles,
            steps: m.steps,
            seating_cycles,
            wall_seconds,
            particle_steps_per_second: work / wall_seconds.max(1e-9),
            broken: [m.breaks.tension, m.breaks.shear],
            curve,
            expected_error: None,
            confined: None,
        },
        network_final: m.network_final,
        cracks: m.cracks,
        particles_final: mesodem_core::Particles::new(1.0),
        reference_positions: Vec::new(),
        frames: None,
    })
}

/// The observers of a run's loading stage: `ends` (kept particles), then the frame recorder
/// when there is one.
fn observers<'o, S>(
    ends: &'o mut LastParticles,
    recorder: Option<&'o mut FrameRecorder>,
) -> Vec<&'o mut dyn Observer<S>>
where
    LastParticles: Observer<S>,
    FrameRecorder: Observer<S>,
{
    let mut list: Vec<&'o mut dyn Observer<S>> = vec![ends];
    if let Some(r) = recorder {
        list.push(r);
    }
    list
}

/// Runs `protocol` on `specimen` with strengths `s` (a beam for flexure, a prism otherwise).
/// A run that hits its step cap is [`CalibrationError::RunNotFinished`].
pub fn run_protocol(
    protocol: Protocol,
    specimen: &GeneratedSpecimen,
    s: &Strengths,
    settings: &ProtocolSettings,
) -> Result<RunOutcome> {
    run_protocol_recorded(protocol, specimen, s, settings, None)
}

/// [`run_protocol`] keeping `frames` to `2 · frames` VTK frames of the loading stage in memory
/// ([`FrameRecorder::in_memory`], [`RunOutcome::frames`]); `frames` 0 is [`run_protocol`].
/// The result is the same: the recorder only reads the scene.
pub fn run_protocol_with_frames(
    protocol: Protocol,
    specimen: &GeneratedSpecimen,
    s: &Strengths,
    settings: &ProtocolSettings,
    frames: u64,
) -> Result<RunOutcome> {
    if frames == 0 {
        return run_protocol(protocol, specimen, s, settings);
    }
    let mut recorder = FrameRecorder::in_memory(frames);
    let mut o = run_protocol_recorded(protocol, specimen, s, settings, Some(&mut recorder))?;
    o.frames = recorder.into_frames().map(std::sync::Arc::new);
    Ok(o)
}

/// [`run_protocol`] with a frame recorder on the loading stage (the result is the same).
///
/// When the specimen's joints and the law all have N_r ≤ 2 (the paper's scenes), the run goes
/// on flat-joint states of capacity 2 ([`lean_scene`]): 128 bytes a contact instead of 176,
/// less memory traffic in the contact pass, bitwise the same results (the law's arithmetic
/// does not depend on the capacity, and the checkpoints and their fingerprints are the same
/// bytes). Otherwise it runs on the default capacity.
pub fn run_protocol_recorded(
    protocol: Protocol,
    specimen: &GeneratedSpecimen,
    s: &Strengths,
    settings: &ProtocolSettings,
    recorder: Option<&mut FrameRecorder>,
) -> Result<RunOutcome> {
    run_protocol_in(protocol, specimen, s, settings, recorder, None)
}

/// [`run_protocol`] served by the store of `protocol` in `stores` ([`crate::stage_reuse`]):
/// the same outcome, bit for bit, with the loading steps it reused counted there. Flexure,
/// compression and tension runs are served; Brazilian runs are made from scratch and counted.
pub fn run_protocol_reusing(
    protocol: Protocol,
    specimen: &GeneratedSpecimen,
    s: &Strengths,
    settings: &ProtocolSettings,
    stores: &StageStores,
) -> Result<RunOutcome> {
    let mut store = stores.take(protocol);
    let mut o = run_protocol_in(protocol, specimen, s, settings, None, store.as_mut());
    if let (
        Err(CalibrationError::Protocol(ProtocolError::Reuse(ReuseError::OtherFamily { .. }))),
        Some(st),
    ) = (&o, store.as_mut())
    {
        // another specimen or rig for this protocol (refused before any step): start over
        st.clear();
        o = run_protocol_in(protocol, specimen, s, settings, None, Some(st));
    }
    let reused = store
        .as_mut()
        .and_then(TrajectoryStore::take_last_run)
        .map_or(0, |r| r.restart_step);
    match &o {
        Ok(out) => stores.finish(protocol, store, Some((out.record.steps, reused))),
        Err(_) => stores.finish(protocol, store, None),
    }
    o
}

/// The body of the protocol runs: `recorder` on the loading stage, served by `store`.
fn run_protocol_in(
    protocol: Protocol,
    specimen: &GeneratedSpecimen,
    s: &Strengths,
    settings: &ProtocolSettings,
    recorder: Option<&mut FrameRecorder>,
    store: Option<&mut TrajectoryStore>,
) -> Result<RunOutcome> {
    let mut ends = LastParticles::default();
    let base: &FlatJointedMaterial = &specimen.provenance.law;
    let law = material(base, s, settings.joint_friction)?;
    let expected = settings.expected_error(protocol, law.joint.params().elements);
    let t = Instant::now();
    let carved;
    let body = if matches!(protocol, Protocol::Brazilian) {
        // the largest disk of the specimen's outline, about its centre, bonded skeleton
        let d = specimen.width().min(specimen.height());
        carved = specimen
            .carve_disk(0.5 * (specimen.min + specimen.max), d)?
            .largest_joint_cluster();
        &carved
    } else {
        specimen
    };
    let run = ProtocolRun {
        protocol,
        strengths: *s,
        settings,
        base,
        started: t,
    };
    let mut o = match lean_scene(body, &law) {
        Some((law, body)) => run.on(&body, law, &mut ends, recorder, store),
        None => run.on(body, law, &mut ends, recorder, store),
    }?;
    o.record.expected_error = expected;
    o.particles_final = ends.last.unwrap_or_else(|| specimen.particles.clone());
    o.reference_positions = ends.reference;
    Ok(o)
}

/// `specimen` and `law` on flat-joint states of capacity 2, or `None` when a joint of either
/// does not fit (N_r > 2; [`MaterialContact::resized`]). The states are copied bit for bit
/// (the stored bytes are the same) and the provenance is kept, so a run on the result gives
/// bitwise the results of a run on the originals, with 128 bytes a contact instead of 176.
#[must_use]
pub fn lean_scene<P: Clone>(
    specimen: &Specimen<MaterialContact, P>,
    law: &FlatJointedMaterial,
) -> Option<(FlatJointedMaterial<2>, Specimen<MaterialContact<2>, P>)> {
    let law = law.resized::<2>().ok()?;
    let contacts = specimen
        .contacts
        .iter()
        .map(|c| {
            Some(SpecimenContact {
                i: c.i,
                j: c.j,
                state: c.state.resized::<2>().ok()?,
            })
        })
        .collect::<Option<Vec<_>>>()?;
    let lean = Specimen {
        format: specimen.format,
        particles: specimen.particles.clone(),
        contacts,
        min: specimen.min,
        max: specimen.max,
        provenance: specimen.provenance.clone(),
    };
    Some((law, lean))
}

/// What a protocol run needs besides its specimen and law, whose joint-state capacity
/// [`ProtocolRun::on`] is generic over.
struct ProtocolRun<'a> {
    protocol: Protocol,
    strengths: Strengths,
    settings: &'a ProtocolSettings,
    /// The genesis law, for the walls' deformability.
    base: &'a FlatJointedMaterial,
    /// When the run started (its wall time includes the carving of a Brazilian disk).
    started: Instant,
}

impl ProtocolRun<'_> {
    /// The protocol call on `body` (the specimen, or the Brazilian disk) with `law`, its
    /// outcome without the expected error and the final particles.
    fn on<const N: usize>(
        &self,
        body: &Specimen<MaterialContact<N>, GenesisRecord>,
        law: FlatJointedMaterial<N>,
        ends: &mut LastParticles,
        recorder: Option<&mut FrameRecorder>,
        store: Option<&mut TrajectoryStore>,
    ) -> Result<RunOutcome> {
        let (protocol, settings, base, s) =
            (self.protocol, self.settings, self.base, &self.strengths);
        let t = self.started;
        let n = body.particles.len();
        // the record of a finished run: its curve as (strain, stress) pairs, its timing
        let finish = |m: Measurements, curve: &[mesodem_protocols::CurvePoint], cycles: u64| {
            let c = curve.iter().map(|p| [p.strain, p.stress]).collect();
            outcome(protocol, *s, n, m, c, cycles, t.elapsed().as_secs_f64())
        };
        match protocol {
            Protocol::Flexure => {
                let walls = wall_law(base, settings.support_friction)?;
                let mut obs = observers(ends, recorder);
                let cfg = &settings.flexure;
                let r = match store {
                    Some(st) => run_flexure_reusing(body, law, walls, cfg, st, &mut obs)?,
                    None => run_flexure_observed(body, law, walls, cfg, &mut obs)?,
                };
                finish(r.measurements, &r.curve, r.seating.cycles)
            }
            Protocol::Compression => {
                let walls = wall_law(base, settings.platen_friction)?;
                let mut obs = observers(ends, recorder);
                let cfg = &settings.compression;
                let r = match store {
                    Some(st) => run_compression_reusing(body, law, walls, cfg, st, &mut obs)?,
                    None => run_compression_observed(body, law, walls, cfg, &mut obs)?,
                };
                finish(r.measurements, &r.curve, 0).map(|mut o| {
                    o.record.region_modulus = r.region_modulus;
                    o.record.poisson_ratio = r.poisson_ratio;
                    o
                })
            }
            Protocol::Tension => {
                let mut obs = observers(ends, recorder);
                let cfg = &settings.tension;
                let r = match store {
                    Some(st) => run_tension_reusing(body, law, cfg, st, &mut obs)?,
                    None => run_tension_observed(body, law, cfg, &mut obs)?,
                };
                finish(r.measurements, &r.curve, 0)
            }
            Protocol::Brazilian => {
                let walls = wall_law(base, settings.support_friction)?;
                let mut obs = observers(ends, recorder);
                let r = run_brazilian_observed(body, law, walls, &settings.brazilian, &mut obs)?;
                finish(r.measurements, &r.curve, 0)
            }
            Protocol::Biaxial => {
                // the curve is q = σ1 − σ3 against the axial strain; the confinement's steps
                // count as the seating cycles
                let walls = wall_law(base, settings.platen_friction)?;
                let mut obs = observers(ends, recorder);
                let r = run_biaxial_observed(body, law, walls, &settings.biaxial, &mut obs)?;
                let confined = ConfinedReading {
                    confining_stress: r.config.confining_stress,
                    strength_point: r.strength_point(),
                    confinement_error: r.confinement_error,
                    steady_confinement_error: r.steady_confinement_error,
                };
                finish(r.measurements, &r.curve, r.confinement.steps).map(|mut o| {
                    o.record.poisson_ratio = r.poisson_ratio;
                    o.record.confined = Some(confined);
                    o
                })
            }
        }
    }
}
