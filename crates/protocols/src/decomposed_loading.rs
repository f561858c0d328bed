//! Protocols on a decomposed scene (issue 30; docs/scale-out.md, "Implemented so far"): the
//! loading loop of the plain protocols driving a [`DecomposedScene`] instead of a plain
//! scene, with every measurement taken from replicated or gathered data, so 1, 2, 3 … ranks
//! give bitwise the same curve, samples and measurements.
//!
//! * Platen reactions and displacements, the ledger and the step count are the same bits on
//!   every rank (exact sums, one all-gather per step).
//! * At each sample the particles are gathered in global-id order
//!   ([`DecomposedScene::gather_particles`]), the contact forces once each in increasing
//!   (body 1, body 2) ([`DecomposedScene::gather_contact_forces`]) and the breaks in (step,
//!   pair) order ([`DecomposedScene::gather_cracks`]); gauges, the region's average stress and
//!   the force networks are computed from those on every rank, in that order. The figures
//!   differ from the plain run's by rounding (its contact-store order), never with the rank
//!   count.
//! * The stop rule, ramp and step cap are the plain loading loop's, decided from those
//!   figures, so every rank takes the same decisions.
//!
//! Compression with the platens at constant speed ([`run_compression_decomposed`]) and
//! direct tension through particle grips ([`run_tension_decomposed`], the grip reactions
//! summed exactly over the ranks): the lateral-strain servo, protocol checkpoints, observers
//! and trajectory reuse are refused ([`SceneError::Unsupported`]).

use mesodem_contact::BreakMode;
use mesodem_core::{Particles, Vec2};
use mesodem_packing::Specimen;
use mesodem_scene::decomposition::{ContactForce, RankLaw, RankWalls};
use mesodem_scene::{BodyForce, DecomposedScene, Loading, RankComm, SceneError};

use crate::checkpoint::SavableLaw;
use crate::compression_rig::CompressionRig;
use crate::loading_loop::{Driven, Sample, StopRule, energy_ratio, finite, ramp_factor};
use crate::measurements::force_network_of;
use crate::servo_control::PlatenControl;
use crate::tension_rig::TensionRig;
use crate::{
    BreakCounts, CompressionConfig, CompressionResult, CurvePoint, EnergySummary, Measurements,
    Peak, ProtocolError, RunConfig, StopReason, TensionConfig, TensionResult,
    average_stress::average_stress_of,
};

/// Runs the compression test of [`crate::run_compression`] on this rank's part of a
/// decomposition over `comm` (collective: every rank calls it with the same arguments and
/// gets the same result, whatever the rank count).
///
/// Errors: those of [`crate::run_compression`] and [`DecomposedScene::new`];
/// [`SceneError::Unsupported`] for the lateral-strain servo or a checkpoint configuration.
pub fn run_compression_decomposed<L, WL, P, C>(
    specimen: &Specimen<L::State, P>,
    law: L,
    wall_law: WL,
    config: &CompressionConfig,
    comm: C,
) -> Result<CompressionResult, ProtocolError>
where
    L: SavableLaw + Clone,
    WL: SavableLaw + Clone,
    C: RankComm,
{
    if !matches!(config.control, PlatenControl::Axial) {
        return Err(SceneError::Unsupported {
            what: "the lateral-strain servo",
        }
        .into());
    }
    no_checkpoints(&config.run)?;
    let (_harness, rig, scene) = CompressionRig::open(specimen, law, wall_law, config)?;
    let mut d = DecomposedScene::new(&scene, comm)?;
    drop(scene);
    let rule = StopRule::axial(config.post_peak_fraction, config.max_strain);
    let ([bottom, top], v) = (rig.platens, rig.v);
    let driven = drive_decomposed(
        &mut d,
        &config.run,
        rule,
        config.ramp_time,
        |d, f| {
            d.set_wall_velocity(bottom, Vec2::new(0.0, f * v))?;
            d.set_wall_velocity(top, Vec2::new(0.0, -f * v))?;
            Ok(())
        },
        |d, p, forces| {
            let (region_stress, _) = average_stress_of(p, pairs(forces), &rig.region);
            rig.sample(d.walls(), p, region_stress)
        },
    )?;
    Ok(rig.finish(config, driven, None))
}

/// Runs the direct tension test of [`crate::run_tension`] on this rank's part of a
/// decomposition over `comm` (collective: every rank calls it with the same arguments and
/// gets the same result, whatever the rank count). The grip stress comes from the grips'
/// exact reaction sums ([`DecomposedScene::total_reaction`]).
///
/// Errors: those of [`crate::run_tension`] and [`DecomposedScene::new`];
/// [`SceneError::Unsupported`] for a checkpoint configuration.
pub fn run_tension_decomposed<L, P, C>(
    specimen: &Specimen<L::State, P>,
    law: L,
    config: &TensionConfig,
    comm: C,
) -> Result<TensionResult, ProtocolError>
where
    L: SavableLaw + Clone,
    C: RankComm,
{
    no_checkpoints(&config.run)?;
    let (_harness, rig, scene) = TensionRig::open(specimen, law, config)?;
    let mut d = DecomposedScene::new(&scene, comm)?;
    drop(scene);
    let rule = StopRule::axial(config.post_peak_fraction, config.max_strain);
    let [bottom, top] = &rig.grip_members;
    let driven = drive_decomposed(
        &mut d,
        &config.run,
        rule,
        config.ramp_time,
        |d, f| Ok(rig.set_speed(d.loading_mut(), f)?),
        |d, p, forces| {
            let (sigma, _) = average_stress_of(p, pairs(forces), &rig.section);
            let rt = d.total_reaction(top)?.force.y;
            let rb = d.total_reaction(bottom)?.force.y;
            Ok(rig.sample(p, sigma, [rb, rt]))
        },
    )?;
    Ok(rig.finish(config, driven))
}

/// The gathered contacts as (body 1, body 2, force on body 2).
fn pairs(forces: &[ContactForce]) -> impl Iterator<Item = (usize, usize, Vec2)> + '_ {
    forces
        .iter()
        .map(|c| (c.particles.0 as usize, c.particles.1 as usize, c.force))
}

/// The plain protocols' loading loop (without resume, checkpoints, observers or
/// recorders) on a decomposed scene: `set_speed` applies the ramp's fraction, `measure` takes
/// a sample from the scene and the gathered particles and contact forces. Collective.
fn drive_decomposed<L, W, G, C, D, X>(
    d: &mut DecomposedScene<L, W, G, C, D>,
    run: &RunConfig,
    rule: StopRule,
    ramp_time: f64,
    mut set_speed: impl FnMut(&mut DecomposedScene<L, W, G, C, D>, f64) -> Result<(), ProtocolError>,
    mut measure: impl FnMut(
        &mut DecomposedScene<L, W, G, C, D>,
        &Particles,
        &[ContactForce],
    ) -> Result<Sample<X>, ProtocolError>,
) -> Result<Driven<X>, ProtocolError>
where
    L: RankLaw,
    W: RankWalls,
    G: BodyForce + Clone,
    C: RankComm,
    D: Loading + Clone,
{
    let (start_step, start_time) = (d.step_count(), d.time());
    let mut steps = 0u64;
    let mut curve: Vec<CurvePoint> = Vec::new();
    let mut extras = Vec::new();
    let mut peak: Option<Peak> = None;
    let mut network_at_peak = Vec::new();
    let mut stop = StopReason::MaxSteps;
    let mut step_first = false;
    loop {
        if step_first {
            let t = d.time() - start_time;
            if t < ramp_time + d.dt() {
                set_speed(d, ramp_factor(t + 0.5 * d.dt(), ramp_time))?;
            }
            steps += 1;
            d.step()?;
        }
        step_first = true;
        let last = steps == run.max_steps;
        if steps.is_multiple_of(run.sample_every) || last {
            let mut counts = BreakCounts::default();
            for c in d.gather_cracks()? {
                match c.crack.mode {
                    BreakMode::Tension => counts.tension += 1,
                    BreakMode::Shear => counts.shear += 1,
                }
            }
            let p = d.gather_particles()?;
            let forces = d.gather_contact_forces()?;
            let s = measure(d, &p, &forces)?;
            let step = d.step_count() - start_step;
            let point = CurvePoint {
                step,
                time: d.time() - start_time,
                strain: finite("strain", s.strain, step)?,
                stress: finite("stress", s.stress, step)?,
                broken_tension: counts.tension,
                broken_shear: counts.shear,
                kinetic_energy: finite("kinetic energy", d.ledger().kinetic(), step)?,
                stored_energy: finite("stored energy", d.ledger().stored(), step)?,
            };
            if peak.is_none_or(|q| point.stress > q.stress) {
                peak = Some(Peak {
                    index: curve.len(),
                    stress: point.stress,
                    strain: point.strain,
                    kinetic_to_stored: energy_ratio(point.kinetic_energy, point.stored_energy),
                });
                network_at_peak = force_network_of(&p, pairs(&forces));
            }
            let end = rule.stops(peak, counts, &point, &s);
            curve.push(point);
            extras.push(s.extra);
            if let Some(reason) = end {
                stop = reason;
                break;
            }
        }
        if last {
            break;
        }
    }
    let cracks: Vec<_> = d.gather_cracks()?.into_iter().map(|c| c.crack).collect();
    let p = d.gather_particles()?;
    let forces = d.gather_contact_forces()?;
    let measurements = Measurements {
        stop,
        max_steps: run.max_steps,
        steps: d.step_count() - start_step,
        time_step: d.dt(),
        peak,
        modulus: None,
        breaks: BreakCounts::of(&cracks),
        cracks,
        network_at_peak,
        network_final: force_network_of(&p, pairs(&forces)),
        energy: EnergySummary::of(d.ledger()),
    };
    Ok(Driven {
        curve,
        extras,
        measurements,
    })
}

/// `Ok` unless `run` asks for protocol checkpoints, which a decomposed run does not write
/// ([`SceneError::Unsupported`]).
fn no_checkpoints(run: &RunConfig) -> Result<(), ProtocolError> {
    match run.checkpoint {
        Some(_) => Err(SceneError::Unsupported {
            what: "protocol checkpoints",
        }
        .into()),
        None => Ok(()),
    }
}
