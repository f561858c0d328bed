//! One DEM test run as the calibration sees it: the protocol call (from `mesodem-protocols`)
//! on the specimen with the strengths of the run, its wall time, steps and particle-steps per
//! second, and its outcome ([`crate::run_record`]).

use std::time::Instant;

use mesodem_contact::{FlatJointedMaterial, MaterialContact};
use mesodem_packing::{GeneratedSpecimen, GenesisRecord, Specimen, SpecimenContact};
use mesodem_protocols::{
    CurvePoint, Measurements, Protocol, ProtocolError, ReuseError, StopReason, TrajectoryStore,
    run_biaxial_observed, run_brazilian_observed, run_compression_observed,
    run_compression_reusing, run_flexure_observed, run_flexure_reusing, run_tension_observed,
    run_tension_reusing,
};
use mesodem_scene::{Observer, RankComm};

use crate::error::{CalibrationError, Result};
use crate::last_particles::LastParticles;
use crate::rig_configs::RigConfigs;
use crate::run_reading::{RunReading, SofteningReading};
use crate::run_record::{ConfinedReading, RunOutcome, RunRecord};
use crate::run_watch::{RunWatch, Watching};
use crate::servo_reading::ServoReading;
use crate::specimens::{material, wall_law};
use crate::stage_reuse::StageStores;
use crate::strengths::Strengths;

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
    })
}

/// The observers of a run's loading stage: `ends` (kept particles), then the watch when
/// there is one.
fn observers<'o, 'w, S>(
    ends: &'o mut LastParticles,
    watching: Option<&'o mut Watching<'w>>,
) -> Vec<&'o mut dyn Observer<S>>
where
    LastParticles: Observer<S>,
    Watching<'w>: Observer<S>,
{
    let mut list: Vec<&'o mut dyn Observer<S>> = vec![ends];
    if let Some(w) = watching {
        list.push(w);
    }
    list
}

/// Runs `protocol` on `specimen` with strengths `s` (a beam for flexure, a prism otherwise).
/// A run that hits its step cap is [`CalibrationError::RunNotFinished`].
pub fn run_protocol(
    protocol: Protocol,
    specimen: &GeneratedSpecimen,
    s: &Strengths,
    settings: &RigConfigs,
) -> Result<RunOutcome> {
    run_protocol_watched(protocol, specimen, s, settings, None)
}

/// [`run_protocol`] with `watch` on the loading stage ([`RunWatcher`](crate::RunWatcher); the result is
/// the same: a watch only reads the scene).
///
/// When the specimen's joints and the law all have N_r ≤ 2 (the paper's scenes), the run goes
/// on flat-joint states of capacity 2 ([`lean_scene`]): 128 bytes a contact instead of 176,
/// less memory traffic in the contact pass, bitwise the same results (the law's arithmetic
/// does not depend on the capacity, and the checkpoints and their fingerprints are the same
/// bytes). Otherwise it runs on the default capacity.
pub fn run_protocol_watched(
    protocol: Protocol,
    specimen: &GeneratedSpecimen,
    s: &Strengths,
    settings: &RigConfigs,
    watch: Option<&mut dyn RunWatch>,
) -> Result<RunOutcome> {
    run_protocol_in(protocol, specimen, s, settings, watch, None, None).map(|(o, _)| o)
}

/// [`run_protocol`] with what a compression run under the lateral-strain-rate servo reports
/// beyond its outcome ([`ServoReading`]: set-point tracking, post-peak energy, K/U); `None`
/// for every other run (axial control, other protocols). The outcome is [`run_protocol`]'s,
/// bit for bit.
pub fn run_protocol_with_servo(
    protocol: Protocol,
    specimen: &GeneratedSpecimen,
    s: &Strengths,
    settings: &RigConfigs,
) -> Result<(RunOutcome, Option<ServoReading>)> {
    let (o, reading) = run_protocol_with_reading(protocol, specimen, s, settings)?;
    let servo = match reading {
        Some(RunReading::Servo(r)) => Some(*r),
        _ => None,
    };
    Ok((o, servo))
}

/// [`run_protocol`] with what the run reports beyond its outcome ([`RunReading`]): the
/// servo's reading of a compression run under lateral-strain-rate control, the crack opening
/// and fracture energy of a tension run ([`SofteningReading`]); `None` for every other run.
/// The outcome is [`run_protocol`]'s, bit for bit.
pub fn run_protocol_with_reading(
    protocol: Protocol,
    specimen: &GeneratedSpecimen,
    s: &Strengths,
    settings: &RigConfigs,
) -> Result<(RunOutcome, Option<RunReading>)> {
    run_protocol_with_reading_watched(protocol, specimen, s, settings, None)
}

/// [`run_protocol_with_reading`] with `watch` on the loading stage (the lab tests' runs and
/// their VTK series): the outcome and the reading are the unwatched run's, bit for bit.
pub fn run_protocol_with_reading_watched(
    protocol: Protocol,
    specimen: &GeneratedSpecimen,
    s: &Strengths,
    settings: &RigConfigs,
    watch: Option<&mut dyn RunWatch>,
) -> Result<(RunOutcome, Option<RunReading>)> {
    run_protocol_in(protocol, specimen, s, settings, watch, None, None)
}

/// [`run_protocol`] on a decomposed scene over the ranks of `comm` (collective: every rank of
/// `comm` calls it with the same arguments and gets the same outcome, whatever the rank
/// count; `mesodem_protocols::decomposed_loading`). Flexure, compression and tension; the
/// figures differ from [`run_protocol`]'s by rounding (the decomposed sums), never with the
/// rank count. The outcome's final particles are the gathered ones; it keeps no reference
/// positions (the plain run's loading-start observer has no decomposed counterpart).
///
/// Errors: those of [`run_protocol`]; `SceneError::Unsupported` (as
/// [`CalibrationError::Protocol`]) for the Brazilian and biaxial tests.
pub fn run_protocol_decomposed(
    protocol: Protocol,
    specimen: &GeneratedSpecimen,
    s: &Strengths,
    settings: &RigConfigs,
    comm: &mut dyn RankComm,
) -> Result<RunOutcome> {
    run_protocol_in(protocol, specimen, s, settings, None, None, Some(comm)).map(|(o, _)| o)
}

/// [`run_protocol`] served by the store of `protocol` in `stores` ([`StageStores`](crate::StageStores)):
/// the same outcome, bit for bit, with the loading steps it reused counted there. Flexure,
/// compression and tension runs are served; Brazilian runs are made from scratch and counted.
pub fn run_protocol_reusing(
    protocol: Protocol,
    specimen: &GeneratedSpecimen,
    s: &Strengths,
    settings: &RigConfigs,
    stores: &StageStores,
) -> Result<RunOutcome> {
    let mut store = stores.take(protocol);
    let run = |store: Option<&mut TrajectoryStore>| {
        run_protocol_in(protocol, specimen, s, settings, None, store, None).map(|(o, _)| o)
    };
    let mut o = run(store.as_mut());
    if let (
        Err(CalibrationError::Protocol(ProtocolError::Reuse(ReuseError::OtherFamily { .. }))),
        Some(st),
    ) = (&o, store.as_mut())
    {
        // another specimen or rig for this protocol (refused before any step): start over
        st.clear();
        o = run(Some(st));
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

/// The body of the protocol runs: `watch` on the loading stage, served by `store`; on a
/// decomposed scene over `comm` when given (then without watch or store). With the outcome,
/// its reading ([`run_protocol_with_reading`]).
fn run_protocol_in(
    protocol: Protocol,
    specimen: &GeneratedSpecimen,
    s: &Strengths,
    settings: &RigConfigs,
    watch: Option<&mut dyn RunWatch>,
    store: Option<&mut TrajectoryStore>,
    comm: Option<&mut dyn RankComm>,
) -> Result<(RunOutcome, Option<RunReading>)> {
    let mut ends = LastParticles::default();
    let base: &FlatJointedMaterial = &specimen.provenance.law;
    let law = material(
        base,
        s,
        settings.joint_friction,
        settings.interface_strength_factor,
    )?;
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
    let (mut o, servo) = match (lean_scene(body, &law), comm) {
        (Some((law, body)), None) => run.on(&body, law, &mut ends, watch, store),
        (None, None) => run.on(body, law, &mut ends, watch, store),
        (Some((law, body)), Some(comm)) => run.on_decomposed(&body, law, comm, &mut ends),
        (None, Some(comm)) => run.on_decomposed(body, law, comm, &mut ends),
    }?;
    o.record.expected_error = expected;
    o.particles_final = ends.last.unwrap_or_else(|| specimen.particles.clone());
    o.reference_positions = ends.reference;
    Ok((o, servo))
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
pub(crate) struct ProtocolRun<'a> {
    pub protocol: Protocol,
    pub strengths: Strengths,
    pub settings: &'a RigConfigs,
    /// The genesis law, for the walls' deformability.
    pub base: &'a FlatJointedMaterial,
    /// When the run started (its wall time includes the carving of a Brazilian disk).
    pub started: Instant,
}

impl ProtocolRun<'_> {
    /// The outcome of a finished run on `n` particles: its measurements `m`, its curve as
    /// (strain, stress) pairs, its seating `cycles` and its wall time so far.
    pub(crate) fn finish(
        &self,
        n: usize,
        m: Measurements,
        curve: &[CurvePoint],
        cycles: u64,
    ) -> Result<RunOutcome> {
        let c = curve.iter().map(|p| [p.strain, p.stress]).collect();
        let seconds = self.started.elapsed().as_secs_f64();
        outcome(self.protocol, self.strengths, n, m, c, cycles, seconds)
    }

    /// The protocol call on `body` (the specimen, or the Brazilian disk) with `law`, its
    /// outcome without the expected error and the final particles, and its reading: the
    /// servo's of a compression run ([`ServoReading::of`]), the softening reading of a
    /// tension run ([`SofteningReading::of`]).
    fn on<const N: usize>(
        &self,
        body: &Specimen<MaterialContact<N>, GenesisRecord>,
        law: FlatJointedMaterial<N>,
        ends: &mut LastParticles,
        watch: Option<&mut dyn RunWatch>,
        store: Option<&mut TrajectoryStore>,
    ) -> Result<(RunOutcome, Option<RunReading>)> {
        let mut watching = watch.map(Watching);
        let (protocol, settings, base) = (self.protocol, self.settings, self.base);
        let n = body.particles.len();
        let finish = |m: Measurements, curve: &[CurvePoint], cycles: u64| {
            self.finish(n, m, curve, cycles).map(|o| (o, None))
        };
        match protocol {
            Protocol::Flexure => {
                let walls = wall_law(base, settings.support_friction)?;
                let mut obs = observers(ends, watching.as_mut());
                let cfg = &settings.flexure;
                let r = match store {
                    Some(st) => run_flexure_reusing(body, law, walls, cfg, st, &mut obs)?,
                    None => run_flexure_observed(body, law, walls, cfg, &mut obs)?,
                };
                finish(r.measurements, &r.curve, r.seating.cycles)
            }
            Protocol::Compression => {
                let walls = wall_law(base, settings.platen_friction)?;
                let mut obs = observers(ends, watching.as_mut());
                let cfg = &settings.compression;
                let r = match store {
                    Some(st) => run_compression_reusing(body, law, walls, cfg, st, &mut obs)?,
                    None => run_compression_observed(body, law, walls, cfg, &mut obs)?,
                };
                let servo = ServoReading::of(&r).map(|s| RunReading::Servo(Box::new(s)));
                finish(r.measurements, &r.curve, 0).map(|(mut o, _)| {
                    o.record.region_modulus = r.region_modulus;
                    o.record.poisson_ratio = r.poisson_ratio;
                    (o, servo)
                })
            }
            Protocol::Tension => {
                let mut obs = observers(ends, watching.as_mut());
                let cfg = &settings.tension;
                let r = match store {
                    Some(st) => run_tension_reusing(body, law, cfg, st, &mut obs)?,
                    None => run_tension_observed(body, law, cfg, &mut obs)?,
                };
                let reading = RunReading::Softening(SofteningReading::of(&r));
                finish(r.measurements, &r.curve, 0).map(|(o, _)| (o, Some(reading)))
            }
            Protocol::Brazilian => {
                let walls = wall_law(base, settings.support_friction)?;
                let mut obs = observers(ends, watching.as_mut());
                let r = run_brazilian_observed(body, law, walls, &settings.brazilian, &mut obs)?;
                finish(r.measurements, &r.curve, 0)
            }
            Protocol::Biaxial => {
                // the curve is q = σ1 − σ3 against the axial strain; the confinement's steps
                // count as the seating cycles
                let walls = wall_law(base, settings.platen_friction)?;
                let mut obs = observers(ends, watching.as_mut());
                let r = run_biaxial_observed(body, law, walls, &settings.biaxial, &mut obs)?;
                let confined = ConfinedReading {
                    confining_stress: r.config.confining_stress,
                    strength_point: r.strength_point(),
                    confinement_error: r.confinement_error,
                    steady_confinement_error: r.steady_confinement_error,
                };
                finish(r.measurements, &r.curve, r.confinement.steps).map(|(mut o, servo)| {
                    o.record.poisson_ratio = r.poisson_ratio;
                    o.record.confined = Some(confined);
                    (o, servo)
                })
            }
        }
    }
}
