//! Protocols on a decomposed scene (issue 30; docs/scale-out.md, "Implemented so far"): the
//! rigs of the plain protocols driven by the plain loading loop's rules on a
//! [`DecomposedScene`] instead of a plain scene, with every measurement taken from replicated
//! or gathered data, so 1, 2, 3 … ranks give bitwise the same curve, samples, measurements
//! and final state.
//!
//! * Wall reactions and displacements, the ledger and the step count are the same bits on
//!   every rank (exact sums, one all-gather per step).
//! * At each sample the particles are gathered in global-id order, the contact forces once
//!   each in increasing (body 1, body 2) and the breaks in (step, pair) order
//!   (`decomposed_drive`); gauges, average stresses and force networks are computed from
//!   those on every rank, in that order. The figures differ from the plain run's by rounding
//!   (its contact-store order, its chunked wall sums), never with the rank count.
//! * Checkpoints ([`crate::RunConfig::checkpoint`]) hold the global state, so a run checkpointed on
//!   P ranks resumes on any Q (`decomposed_drive`).
//!
//! Compression with the platens at constant speed ([`run_compression_decomposed`]), direct
//! tension through particle grips ([`run_tension_decomposed`], the grip reactions summed
//! exactly over the ranks) and four-point flexure ([`run_flexure_decomposed`], seating
//! included). The lateral-strain servo, observers and trajectory reuse are refused
//! ([`SceneError::Unsupported`]).

use mesodem_packing::Specimen;
use mesodem_scene::decomposition::DecomposedStateOf;
use mesodem_scene::{DecomposedScene, Gravity, Grips, RankComm, SceneError, WallSet};

use crate::average_stress::average_stress_of;
use crate::checkpoint::{LoadingProgress, SavableLaw};
use crate::compression_rig::CompressionRig;
use crate::decomposed_drive::{DecomposedRun, Rank, RankCheckpoints, load, pairs};
use crate::flexure_rig::{FlexureGauges, FlexureRig, split_resume};
use crate::loading_loop::{Ramp, StopRule};
use crate::servo_control::PlatenControl;
use crate::tension_rig::TensionRig;
use crate::{
    CompressionConfig, CompressionResult, CompressionSample, FlexureConfig, FlexureResult,
    FlexureSample, FlexureStage, ProtocolError, Seating, TensionConfig, TensionResult,
    TensionSample,
};

/// The global state of a decomposed compression or flexure run (walls, no loading).
pub type WalledState<L, WL> = DecomposedStateOf<L, WallSet<WL>, ()>;
/// The global state of a decomposed tension run (grips, no walls).
pub type GrippedState<L> = DecomposedStateOf<L, (), Grips>;

/// Runs the compression test of [`crate::run_compression`] on this rank's part of a
/// decomposition over `comm` (collective: every rank calls it with the same arguments and
/// gets the same result and final state, whatever the rank count). With
/// `config.run.checkpoint` it writes checkpoints and, with `resume`, continues from one
/// written on any rank count (bitwise the uninterrupted run).
///
/// Errors: those of [`crate::run_compression`] and [`DecomposedScene::new`];
/// [`SceneError::Unsupported`] for the lateral-strain servo.
pub fn run_compression_decomposed<L, WL, P, C>(
    specimen: &Specimen<L::State, P>,
    law: L,
    wall_law: WL,
    config: &CompressionConfig,
    comm: C,
) -> Result<DecomposedRun<CompressionResult, WalledState<L, WL>>, ProtocolError>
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
    let (harness, rig, scene) = CompressionRig::open(specimen, law, wall_law, config)?;
    let (mut d, resume) =
        Rank::decompose::<CompressionSample>(&harness, scene, comm, config.run.max_steps)?;
    let rule = StopRule::axial(config.post_peak_fraction, config.max_strain);
    let mut speed = |d: &mut DecomposedScene<L, WallSet<WL>, (), C>, f: f64| {
        rig.set_speed(f, |id, v| d.set_wall_velocity(id, v))
    };
    let ramp = Ramp::speeds(config.ramp_time, &mut speed);
    let save = RankCheckpoints::of(&harness).map(|c| (c, &()));
    let driven = Rank::drive(&mut d, &config.run, rule, resume, save, ramp, |d, p, f| {
        let (region_stress, _) = average_stress_of(p, pairs(f), &rig.region);
        rig.sample(d.walls(), p, region_stress)
    })?;
    Ok(DecomposedRun {
        result: rig.finish(config, driven, None),
        state: d.checkpoint()?,
    })
}

/// Runs the direct tension test of [`crate::run_tension`] on this rank's part of a
/// decomposition over `comm` (collective, as [`run_compression_decomposed`], checkpoints
/// included). The grip stress comes from the grips' exact reaction sums
/// ([`DecomposedScene::total_reaction`]).
///
/// Errors: those of [`crate::run_tension`] and [`DecomposedScene::new`].
pub fn run_tension_decomposed<L, P, C>(
    specimen: &Specimen<L::State, P>,
    law: L,
    config: &TensionConfig,
    comm: C,
) -> Result<DecomposedRun<TensionResult, GrippedState<L>>, ProtocolError>
where
    L: SavableLaw + Clone,
    C: RankComm,
{
    let (harness, rig, scene) = TensionRig::open(specimen, law, config)?;
    let (mut d, resume) =
        Rank::decompose::<TensionSample>(&harness, scene, comm, config.run.max_steps)?;
    let rule = StopRule::axial(config.post_peak_fraction, config.max_strain);
    let [bottom, top] = &rig.grip_members;
    let mut speed = |d: &mut DecomposedScene<L, (), (), C, Grips>, f: f64| {
        Ok(rig.set_speed(d.loading_mut(), f)?)
    };
    let ramp = Ramp::speeds(config.ramp_time, &mut speed);
    let save = RankCheckpoints::of(&harness).map(|c| (c, &()));
    let driven = Rank::drive(&mut d, &config.run, rule, resume, save, ramp, |d, p, f| {
        let (sigma, _) = average_stress_of(p, pairs(f), &rig.section);
        let rt = d.total_reaction(top)?.force.y;
        let rb = d.total_reaction(bottom)?.force.y;
        Ok(rig.sample(p, sigma, [rb, rt]))
    })?;
    Ok(DecomposedRun {
        result: rig.finish(config, driven),
        state: d.checkpoint()?,
    })
}

/// Runs the four-point flexure test of [`crate::run_flexure`] on this rank's part of a
/// decomposition over `comm` (collective, as [`run_compression_decomposed`]; checkpoints of
/// the seating and of the loading stage). The seating stage steps the decomposed scene to the
/// balanced ratio (a replicated figure of exact sums); with its own seating damping the
/// seated beam is gathered and decomposed again from the rig's rebuilt scene, as the plain
/// run rebuilds its scene. The gauges are selected from the gathered seated particles; the
/// punch load and the support reactions are the walls' replicated reactions.
///
/// Errors: those of [`crate::run_flexure`] and [`DecomposedScene::new`].
pub fn run_flexure_decomposed<L, WL, P, C>(
    specimen: &Specimen<L::State, P>,
    law: L,
    wall_law: WL,
    config: &FlexureConfig,
    comm: C,
) -> Result<DecomposedRun<FlexureResult, WalledState<L, WL>>, ProtocolError>
where
    L: SavableLaw + Clone,
    WL: SavableLaw + Clone,
    C: RankComm,
{
    let (harness, rig, start) = FlexureRig::open(specimen, law, wall_law, config)?;
    let run = &config.run;
    let (particles, contacts, walls) = (start.particles, start.contacts, start.walls);
    let loaded = load::<L, WallSet<WL>, (), FlexureSample, FlexureStage>(&harness)?;
    let (seating_resume, loading_resume) = split_resume(loaded);
    let (mut d, seating, gauges, resume) = match loading_resume {
        Some((ck, state, seating, gauges, progress)) => {
            let scene = rig.build(particles, contacts, walls, rig.loading_damping)?;
            let mut d = Rank::restore(ck, &scene, state, comm)?;
            let gauges =
                FlexureGauges::restore(gauges, scene.particles().len()).map_err(|e| ck.error(e))?;
            let progress = Rank::check_progress(ck, progress, &mut d, run.max_steps)?;
            (d, seating, gauges, Some(progress))
        }
        None => {
            let scene = rig.build(particles, contacts, walls, rig.seat_damping)?;
            let (mut d, done) = match seating_resume {
                Some((ck, state, cycles)) => {
                    let d = Rank::restore(ck, &scene, state, comm)?;
                    let done = rig
                        .seated_cycles(cycles, d.step_count())
                        .map_err(|e| ck.error(e))?;
                    (d, done)
                }
                None => (DecomposedScene::new(&scene, comm)?, 0),
            };
            drop(scene);
            // the plain run's seating loop (`crate::flexure`), with its checkpoints
            let mut ck = RankCheckpoints::of(&harness);
            let (cycles, ratio) = rig.seat(&mut d, done, |d, cycles| {
                if let Some(ck) = ck.as_mut()
                    && Rank::due(ck, d, cycles)?
                {
                    let stage = FlexureStage::Seating { cycles };
                    Rank::save(ck, d, &stage, None::<&LoadingProgress<FlexureSample>>)?;
                }
                Ok(())
            })?;
            let support_reactions = rig.support_reactions(d.walls());
            if rig.rebuild {
                let (dt, walls) = (d.dt(), d.walls().clone());
                let seated = d.checkpoint()?;
                let mut scene = rig.build(seated.particles, seated.contacts, walls, run.damping)?;
                scene.set_time_step(dt)?;
                d = DecomposedScene::new(&scene, d.into_comm())?;
            }
            rig.set_speed(1.0, |id, v| d.walls_mut().set_velocity(id, v))?;
            let gauges = rig.gauges(&d.gather_particles()?)?;
            let seating = Seating {
                cycles,
                ratio,
                support_reactions,
            };
            (d, seating, gauges, None)
        }
    };
    let stage = FlexureStage::Loading {
        seating,
        gauges: gauges.states(),
    };
    let rule = StopRule::axial(config.post_peak_fraction, Some(rig.deflection_limit()));
    let mut speed = |d: &mut DecomposedScene<L, WallSet<WL>, Gravity, C>, f: f64| {
        rig.set_speed(f, |id, v| d.set_wall_velocity(id, v))
    };
    let ramp = Ramp::speeds(config.ramp_time, &mut speed);
    let save = RankCheckpoints::of(&harness).map(|c| (c, &stage));
    let driven = Rank::drive(&mut d, run, rule, resume, save, ramp, |d, p, _| {
        Ok(rig.sample(d.walls(), p, &gauges))
    })?;
    Ok(DecomposedRun {
        result: rig.finish(driven, seating, gauges.sizes()),
        state: d.checkpoint()?,
    })
}
