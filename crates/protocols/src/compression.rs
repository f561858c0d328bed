//! Uniaxial compression between frictionless platens (Yang et al. 2026, §4.3.3; Itasca fistPkg
//! `ft.fis`; `docs/theory.md §"Uniaxial compression"`).
//!
//! Two segment walls touch the specimen's lowest and highest particles and move toward the
//! centre at `platen_velocity` each. Stress σ = ½(F_top − F_bottom)/(W·t) (the mean platen
//! force, compression positive), axial strain ε = (H₀ − H)/H₀ from the platen separation,
//! lateral strain from the side particles' mean positions, and the average stress and strain
//! tensors of a central measurement region (Love 1927; Weber 1966; module `average_stress`).
//! The test stops when the stress falls below
//! `post_peak_fraction` (70 %) of the peak after the peak. E and ν are 2-D plane-stress values.
//!
//! With `control` = [`PlatenControl::LateralStrainRate`] the platens switch from the constant
//! speed to a servo on the side gauges' lateral strain rate at a stress threshold (the paper's
//! experiments, 30 MPa) and follow the specimen through its peak into the post-peak (module
//! [`crate::servo_control`]); the result then holds the servo's tracking and the energy
//! dissipated after the peak ([`crate::PostPeakEnergy`]).

use mesodem_core::checks::{in_closed, positive};
use mesodem_packing::Specimen;
use mesodem_scene::CompressionScene;

use std::cell::RefCell;

use crate::checkpoint::SavableLaw;
pub use crate::compression_config::CompressionConfig;
use crate::compression_rig::CompressionRig;
use crate::harness::{Harness, HarnessConfig};
use crate::loading_loop::{Observers, Ramp, StepControl, StopRule, drive};
use crate::measurements::{validate_stop_rule, validate_window};
use crate::platens::close_platens;
pub use crate::results::CompressionResult;
pub use crate::samples::CompressionSample;
use crate::servo_control::{PlatenControl, Servo, ServoPoint, ServoRig, check_rig};
use crate::trajectory_store::{ReuseRun, ServedRun, StrengthFamily, TrajectoryStore};
use crate::{ProtocolConfig, ProtocolError, RunConfig, StopReason, average_stress};

impl ProtocolConfig for CompressionConfig {
    fn validate(&self) -> Result<(), ProtocolError> {
        in_closed("platen_velocity", self.platen_velocity, 1e-9, 1e3)?;
        in_closed("ramp_time", self.ramp_time, 0.0, 1.0)?;
        validate_stop_rule(self.post_peak_fraction, self.max_strain)?;
        validate_window("modulus_window", self.modulus_window)?;
        in_closed("region[0]", self.region[0], 1e-3, 1.0)?;
        in_closed("region[1]", self.region[1], 1e-3, 1.0)?;
        in_closed("side_gauge_height", self.side_gauge_height, 1e-3, 1.0)?;
        positive("platen_overhang", self.platen_overhang)?;
        self.control.validate()?;
        self.run.validate()
    }
}

impl HarnessConfig for CompressionConfig {
    fn run_mut(&mut self) -> &mut RunConfig {
        &mut self.run
    }

    /// The servo's state is rebuilt from the samples' median lateral strain, which layout 2
    /// did not hold (its servo read the mean): a resumed run would be neither uninterrupted
    /// run.
    fn refuses_format_2(&self) -> Option<&'static str> {
        match self.control {
            PlatenControl::Axial => None,
            PlatenControl::LateralStrainRate(_) => Some(
                "layout 2's lateral-strain servo read the side gauges' mean, this build's reads their median",
            ),
        }
    }
}

/// Runs the compression test on `specimen` under `law`; platen contacts follow `wall_law`
/// (frictionless: give it μ = 0). With `config.run.checkpoint` it writes checkpoints and, with
/// `resume`, continues from an existing one (bitwise the uninterrupted result; see
/// [`crate::checkpoint`]).
pub fn run_compression<L, WL, P>(
    specimen: &Specimen<L::State, P>,
    law: L,
    wall_law: WL,
    config: &CompressionConfig,
) -> Result<CompressionResult, ProtocolError>
where
    L: SavableLaw,
    WL: SavableLaw,
{
    run_compression_observed(specimen, law, wall_law, config, &mut [])
}

/// [`run_compression`] with `observers` called during the loading stage: each sees loading step 0
/// and every multiple of its period, and `finish` once at the end (frame writers for
/// ParaView, recorders). They never change the result.
pub fn run_compression_observed<L, WL, P>(
    specimen: &Specimen<L::State, P>,
    law: L,
    wall_law: WL,
    config: &CompressionConfig,
    observers: &mut Observers<'_, CompressionScene<L, WL>>,
) -> Result<CompressionResult, ProtocolError>
where
    L: SavableLaw,
    WL: SavableLaw,
{
    compression(specimen, law, wall_law, config, observers, None)
}

/// [`run_compression`] served by `store` (exact trajectory reuse,
/// [`crate::trajectory_store`]): restarted from the latest snapshot of an earlier run of the
/// same family that the strengths of `law` admit, and recorded for the next. The result is
/// bitwise the one [`run_compression`] gives. `observers` as in [`run_compression_observed`]
/// (a restart is taken only where they miss no step).
pub fn run_compression_reusing<L, WL, P>(
    specimen: &Specimen<L::State, P>,
    law: L,
    wall_law: WL,
    config: &CompressionConfig,
    store: &mut TrajectoryStore,
    observers: &mut Observers<'_, CompressionScene<L, WL>>,
) -> Result<CompressionResult, ProtocolError>
where
    L: StrengthFamily,
    WL: SavableLaw + 'static,
{
    let mut reuse = Harness::served_run::<CompressionScene<L, WL>, CompressionSample>(
        store,
        "compression",
        config,
        specimen,
        &law,
        &wall_law,
    )?;
    compression(specimen, law, wall_law, config, observers, Some(&mut reuse))
}

/// The body of the compression runs, served by `reuse` when given.
fn compression<L, WL, P>(
    specimen: &Specimen<L::State, P>,
    law: L,
    wall_law: WL,
    config: &CompressionConfig,
    observers: &mut Observers<'_, CompressionScene<L, WL>>,
    mut reuse: Option<&mut dyn ServedRun<CompressionScene<L, WL>, CompressionSample>>,
) -> Result<CompressionResult, ProtocolError>
where
    L: SavableLaw,
    WL: SavableLaw,
{
    let (harness, rig, mut scene) = CompressionRig::open(specimen, law, wall_law, config)?;
    let run = &config.run;
    let ([bottom, top], v, h0) = (rig.platens, rig.v, rig.h0);
    if reuse.is_some() {
        ReuseRun::watch(&mut scene);
    }

    let lateral_control = match config.control {
        PlatenControl::Axial => None,
        PlatenControl::LateralStrainRate(c) => Some(c),
    };
    let rule = StopRule {
        post_peak_fraction: lateral_control
            .map_or(config.post_peak_fraction, |c| c.post_peak_fraction),
        limit: config.max_strain,
        lateral_limit: lateral_control.and_then(|c| c.max_lateral_strain),
    };
    let servo = match lateral_control {
        Some(c) => {
            let rig = ServoRig {
                height: h0,
                density: rig.mass / (rig.width * h0 * rig.t),
                dt: scene.dt(),
                velocity: v,
                sample_interval: run.sample_every as f64 * scene.dt(),
                damping: run.damping,
            };
            check_rig(&rig)?;
            Some(RefCell::new(Servo::new(c, rig)))
        }
        None => None,
    };
    let resume = harness.resume(&mut scene, run.max_steps, reuse.as_deref_mut(), observers)?;
    if let (Some(servo), Some(p)) = (&servo, &resume) {
        // the servo's state is a function of the samples: replay them
        let mut servo = servo.borrow_mut();
        for (c, x) in p.curve.iter().zip(&p.samples) {
            servo.observe(ServoPoint {
                step: p.start_step + c.step,
                strain: c.strain,
                stress: c.stress,
                lateral: x.lateral_strain_median,
                broken: c.broken_tension + c.broken_shear,
            })?;
        }
    }
    // breaks since the loading started, as the curve counts them
    let crack_base = resume
        .as_ref()
        .map_or(scene.cracks().len(), |p| p.start_cracks as usize);
    let save = harness.saver(&());
    let mut speed = |s: &mut CompressionScene<L, WL>, f: f64| {
        rig.set_speed(f, |id, v| s.set_wall_velocity(id, v))
    };
    let mut feedback = |s: &mut CompressionScene<L, WL>| -> Result<(), ProtocolError> {
        let Some(servo) = &servo else { return Ok(()) };
        let speed = servo.borrow().platen_speed();
        match speed {
            Some(u) => close_platens(s, [bottom, top], u),
            None => Ok(()),
        }
    };
    let ramp = Ramp {
        time: config.ramp_time,
        set: &mut speed,
        control: if servo.is_some() {
            Some(&mut feedback as &mut StepControl<'_, CompressionScene<L, WL>>)
        } else {
            None
        },
    };
    let driven = drive(
        &mut scene,
        run,
        rule,
        resume,
        save,
        ramp,
        observers,
        reuse.map(|r| r.recorder()),
        |s| {
            let (region_stress, _) = average_stress(s.particles(), s.contacts(), &rig.region);
            let mut sample = rig.sample(s.walls(), s.particles(), region_stress)?;
            if let Some(servo) = &servo {
                let mut servo = servo.borrow_mut();
                servo.observe(ServoPoint {
                    step: s.step_count(),
                    strain: sample.strain,
                    stress: sample.stress,
                    lateral: sample.lateral_measure,
                    broken: s.cracks().len().saturating_sub(crack_base) as u64,
                })?;
                if servo.lost() {
                    sample.stop = Some(StopReason::LateralControlLost);
                }
            }
            Ok(sample)
        },
    )?;
    Ok(rig.finish(config, driven, servo))
}
