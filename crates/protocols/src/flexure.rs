//! Four-point flexure (Yang et al. 2026, §4.3.2; ASTM C1609 third-point loading;
//! `docs/theory.md §"Four-point flexure"`).
//!
//! Two circular rigid supports under the beam, their centres `support_inset` (2.5 mm) from the
//! ends, and two circular punches on top at the third points of the span. The beam is seated
//! under gravity to the balanced ratio with the punches at rest, then the punches move down at
//! `punch_velocity` (5 mm/s). Measured: the total punch force P, the mid-span deflection δ from
//! a gauge of bottom mid-span particles (and, for the continuum check, δ relative to the
//! bottom particles above the supports), the support reactions. Flexural stress
//! σ = 3P(L − s)/(2bd²) = PL/(bd²) (ASTM C1609, Eq. 1) and equivalent strain
//! ε = 12dδ/(3L² − 4a²) = 108dδ/(23L²) (Euler–Bernoulli; DERIVED).
//! The test stops after a post-peak drop or at the deflection limit. The supports hold the
//! beam horizontally by their friction, or as a pin and a roller ([`SupportKind`]).

use mesodem_core::checks::{at_least, in_closed, in_open, positive};
use mesodem_packing::Specimen;
use mesodem_scene::FlexureScene;

use crate::checkpoint::{LoadingProgress, SavableLaw};
pub use crate::flexure_config::{
    DeflectionReference, FlexureConfig, SUPPORT_FRICTION, SupportKind,
};
use crate::flexure_rig::{FlexureGauges, FlexureRig, FlexureStart, split_resume};
use crate::harness::{Harness, HarnessConfig};
use crate::loading_loop::{Observers, Ramp, StopRule, drive};
use crate::measurements::validate_window;
pub use crate::results::FlexureResult;
pub use crate::samples::FlexureSample;
pub use crate::stage_figures::Seating;
use crate::trajectory_store::{ReuseError, ReuseRun, ServedRun, StrengthFamily, TrajectoryStore};
use crate::{FlexureStage, ProtocolConfig, ProtocolError, RunConfig};

impl ProtocolConfig for FlexureConfig {
    fn validate(&self) -> Result<(), ProtocolError> {
        in_closed("punch_velocity", self.punch_velocity, 1e-9, 1e3)?;
        in_closed("ramp_time", self.ramp_time, 0.0, 1.0)?;
        positive("support_inset", self.support_inset)?;
        positive("support_radius", self.support_radius)?;
        positive("punch_radius", self.punch_radius)?;
        in_open("load_span_fraction", self.load_span_fraction, 0.0, 1.0)?;
        positive("gauge_width", self.gauge_width)?;
        in_closed("gauge_depth_radii", self.gauge_depth_radii, 0.1, 10.0)?;
        in_open("post_peak_fraction", self.post_peak_fraction, 0.0, 1.0)?;
        in_closed(
            "max_deflection_over_span",
            self.max_deflection_over_span,
            1e-9,
            0.2,
        )?;
        in_closed("gravity", self.gravity, 0.0, 1e4)?;
        in_closed("seat_tolerance", self.seat_tolerance, 1e-300, 1.0)?;
        at_least("seat_max_cycles", self.seat_max_cycles as f64, 1.0)?;
        if let Some(a) = self.seat_damping {
            in_closed("seat_damping", a, 0.0, 0.999_999)?;
        }
        validate_window("modulus_window", self.modulus_window)?;
        self.run.validate()
    }
}

impl HarnessConfig for FlexureConfig {
    fn run_mut(&mut self) -> &mut RunConfig {
        &mut self.run
    }
}

/// Runs the four-point flexure test on the beam `specimen` under `law`; supports and punches
/// use `wall_law`. With `config.run.checkpoint` it writes checkpoints during seating and
/// loading and, with `resume`, continues from an existing one (bitwise the uninterrupted
/// result; see [`crate::checkpoint`]).
pub fn run_flexure<L, WL, P>(
    specimen: &Specimen<L::State, P>,
    law: L,
    wall_law: WL,
    config: &FlexureConfig,
) -> Result<FlexureResult, ProtocolError>
where
    L: SavableLaw + Clone,
    WL: SavableLaw + Clone,
{
    run_flexure_observed(specimen, law, wall_law, config, &mut [])
}

/// [`run_flexure`] with `observers` called during the loading stage: each sees loading step 0
/// and every multiple of its period, and `finish` once at the end (frame writers for
/// ParaView, recorders). They never change the result. Seating is not observed.
pub fn run_flexure_observed<L, WL, P>(
    specimen: &Specimen<L::State, P>,
    law: L,
    wall_law: WL,
    config: &FlexureConfig,
    observers: &mut Observers<'_, FlexureScene<L, WL>>,
) -> Result<FlexureResult, ProtocolError>
where
    L: SavableLaw + Clone,
    WL: SavableLaw + Clone,
{
    flexure(specimen, law, wall_law, config, observers, None)
}

/// [`run_flexure`] served by `store` (exact trajectory reuse,
/// [`crate::trajectory_store`]): a run the store can restart skips its seating (the seating
/// and gauges are the earlier run's: every decision before the snapshot was the same) and
/// continues from the latest admitted loading snapshot; every run is recorded for the next.
/// The result is bitwise the one [`run_flexure`] gives. `observers` as in
/// [`run_flexure_observed`] (a restart is taken only where they miss no step).
pub fn run_flexure_reusing<L, WL, P>(
    specimen: &Specimen<L::State, P>,
    law: L,
    wall_law: WL,
    config: &FlexureConfig,
    store: &mut TrajectoryStore,
    observers: &mut Observers<'_, FlexureScene<L, WL>>,
) -> Result<FlexureResult, ProtocolError>
where
    L: StrengthFamily + Clone,
    WL: SavableLaw + Clone + 'static,
{
    let mut reuse = Harness::served_run::<FlexureScene<L, WL>, FlexureSample>(
        store, "flexure", config, specimen, &law, &wall_law,
    )?;
    flexure(specimen, law, wall_law, config, observers, Some(&mut reuse))
}

/// The body of the flexure runs, served by `reuse` when given.
fn flexure<L, WL, P>(
    specimen: &Specimen<L::State, P>,
    law: L,
    wall_law: WL,
    config: &FlexureConfig,
    observers: &mut Observers<'_, FlexureScene<L, WL>>,
    mut reuse: Option<&mut dyn ServedRun<FlexureScene<L, WL>, FlexureSample, FlexureStage>>,
) -> Result<FlexureResult, ProtocolError>
where
    L: SavableLaw + Clone,
    WL: SavableLaw + Clone,
{
    let (harness, rig, start) = FlexureRig::open(specimen, law, wall_law, config)?;
    let run = &config.run;
    let FlexureStart {
        particles,
        contacts,
        walls,
    } = start;
    let (seat_damping, loading_damping) = (rig.seat_damping, rig.loading_damping);
    let ck = harness.checkpointer();
    let loaded = match &ck {
        Some(ck) => ck
            .load::<_, FlexureSample, FlexureStage>()?
            .map(|c| (*ck, c)),
        None => None,
    };
    let (seating_resume, loading_resume) = split_resume(loaded);

    // a checkpoint to resume comes first; a run that resumes one is not served
    let file_resume = seating_resume.is_some() || loading_resume.is_some();
    let restart = match &reuse {
        Some(r) if !file_resume => r.can_restart(observers),
        _ => false,
    };
    if let (Some(r), true) = (reuse.as_mut(), file_resume) {
        r.skip();
    }
    let (mut scene, seating, gauges, resume) = match loading_resume {
        None if restart => {
            let mut scene = rig.build(particles, contacts, walls, loading_damping)?;
            ReuseRun::watch(&mut scene);
            let restarted = match reuse.as_mut() {
                Some(r) => r.restart(&mut scene, observers)?,
                None => None,
            };
            let Some((progress, FlexureStage::Loading { seating, gauges })) = restarted else {
                return Err(ProtocolError::Reuse(ReuseError::LostRestart));
            };
            let gauges = FlexureGauges::restore(gauges, scene.particles().len()).map_err(|e| {
                ProtocolError::Checkpoint {
                    path: "(trajectory store)".to_string(),
                    source: e,
                }
            })?;
            (scene, seating, gauges, Some(progress))
        }
        Some((ck, state, seating, gauges, progress)) => {
            let mut scene = rig.build(particles, contacts, walls, loading_damping)?;
            ck.restore(&mut scene, state)?;
            let gauges =
                FlexureGauges::restore(gauges, scene.particles().len()).map_err(|e| ck.error(e))?;
            let progress = ck.check_progress(progress, &scene, run.max_steps)?;
            (scene, seating, gauges, Some(progress))
        }
        None => {
            let mut scene = rig.build(particles, contacts, walls, seat_damping)?;
            if reuse.is_some() {
                ReuseRun::watch(&mut scene);
            }
            let mut done = 0;
            if let Some((ck, state, cycles)) = seating_resume {
                ck.restore(&mut scene, state)?;
                done = rig
                    .seated_cycles(cycles, scene.step_count())
                    .map_err(|e| ck.error(e))?;
            }
            // the balanced-state solve of `Scene::solve_balanced`, step for step, with
            // checkpoints
            let mut cadence = ck.as_ref().map(|c| c.cadence());
            let (cycles, ratio) = rig.seat(&mut scene, done, |s, cycles| {
                if let (Some(ck), Some(cadence)) = (&ck, cadence.as_mut())
                    && cadence.due(cycles)
                {
                    let stage = FlexureStage::Seating { cycles };
                    ck.save(
                        &s.snapshot(),
                        &stage,
                        None::<&LoadingProgress<FlexureSample>>,
                    )?;
                }
                Ok(())
            })?;
            let support_reactions = rig.support_reactions(scene.walls());
            if rig.rebuild {
                if let Some(r) = reuse.as_mut() {
                    // the seating's decisions, before its scene is replaced
                    r.carry(&mut scene)?;
                }
                let dt = scene.dt();
                let particles = scene.particles().clone();
                let contacts = scene.contacts().to_states();
                let walls = scene.walls().clone();
                scene = rig.build(particles, contacts, walls, run.damping)?;
                scene.set_time_step(dt)?;
                if reuse.is_some() {
                    ReuseRun::watch(&mut scene);
                }
            }
            rig.set_speed(1.0, |id, v| scene.walls_mut().set_velocity(id, v))?;
            let gauges = rig.gauges(scene.particles())?;
            let seating = Seating {
                cycles,
                ratio,
                support_reactions,
            };
            (scene, seating, gauges, None)
        }
    };
    let gauge_sizes = gauges.sizes();

    let stage = FlexureStage::Loading {
        seating,
        gauges: gauges.states(),
    };
    let save = harness.saver(&stage);
    if let Some(r) = reuse.as_mut()
        && !restart
        && !file_resume
    {
        r.record_from(&mut scene, &stage)?;
    }

    let rule = StopRule::axial(config.post_peak_fraction, Some(rig.deflection_limit()));
    let mut speed =
        |s: &mut FlexureScene<L, WL>, f: f64| rig.set_speed(f, |id, v| s.set_wall_velocity(id, v));
    let ramp = Ramp::speeds(config.ramp_time, &mut speed);
    let driven = drive(
        &mut scene,
        run,
        rule,
        resume,
        save,
        ramp,
        observers,
        reuse.map(|r| r.recorder()),
        |s| Ok(rig.sample(s.walls(), s.particles(), &gauges)),
    )?;
    Ok(rig.finish(driven, seating, gauge_sizes))
}
