//! Direct tension through particle grips (Yang et al. 2026, §4.3.4; Itasca fistPkg `tt.fis`;
//! `docs/theory.md §"Direct tension"`).
//!
//! No walls. The particles in the top and bottom `grip_fraction` (5 %) of the height are grips
//! moved rigidly at ±`grip_velocity` (10 mm/s each), rotation fixed. The stress is σ_yy of
//! the average contact stress tensor σ̄ = −(1/V)ΣF⊗L (Love 1927; Weber 1966) of the central
//! section (a band of
//! `section_fraction` of the height across the whole width, V = W·h·t); the strain is the
//! relative mean displacement of the particles on the section's top and bottom edges divided
//! by their initial distance. The grip reaction gives a second, load-based stress. The test
//! stops when the stress falls below `post_peak_fraction` of the peak after the peak; a small
//! fraction (say 0.05) follows the softening branch.
//!
//! Each sample also records the displacement profile along the height, from which the crack
//! opening w across the most damaged section and the fracture energy G_F = ∫σ dw are measured
//! after the test ([`crate::crack_opening`], [`crate::fracture_energy`]).

use mesodem_core::checks::in_closed;
use mesodem_core::{Interval, InvalidValue};
use mesodem_packing::Specimen;
use mesodem_scene::TensionScene;

use crate::checkpoint::SavableLaw;
use crate::harness::{Harness, HarnessConfig};
use crate::loading_loop::{Observers, Ramp, StopRule};
use crate::measurements::{validate_stop_rule, validate_window};
pub use crate::results::TensionResult;
pub use crate::samples::TensionSample;
pub use crate::tension_config::TensionConfig;
use crate::tension_rig::TensionRig;
use crate::trajectory_store::{ReuseRun, ServedRun, StrengthFamily, TrajectoryStore};
use crate::{ProtocolConfig, ProtocolError, RunConfig, average_stress};

impl ProtocolConfig for TensionConfig {
    fn validate(&self) -> Result<(), ProtocolError> {
        in_closed("grip_velocity", self.grip_velocity, 1e-9, 1e3)?;
        in_closed("ramp_time", self.ramp_time, 0.0, 1.0)?;
        in_closed("grip_fraction", self.grip_fraction, 1e-4, 0.3)?;
        in_closed("section_fraction", self.section_fraction, 1e-3, 0.8)?;
        in_closed("edge_gauge_radii", self.edge_gauge_radii, 0.5, 10.0)?;
        validate_stop_rule(self.post_peak_fraction, self.max_strain)?;
        validate_window("modulus_window", self.modulus_window)?;
        in_closed("crack_gauge_length", self.crack_gauge_length, 1e-3, 10.0)?;
        if self.section_fraction + 2.0 * self.grip_fraction >= 1.0 {
            // section_fraction + 2·grip_fraction < 1, with section_fraction ≥ 1e-3 (above)
            return Err(InvalidValue {
                name: "section_fraction",
                value: self.section_fraction,
                range: Interval::closed_open(1e-3, 1.0 - 2.0 * self.grip_fraction),
            }
            .into());
        }
        self.run.validate()
    }
}

impl HarnessConfig for TensionConfig {
    fn run_mut(&mut self) -> &mut RunConfig {
        &mut self.run
    }
}

/// Runs the direct tension test on `specimen` under `law`. With `config.run.checkpoint` it
/// writes checkpoints and, with `resume`, continues from an existing one (bitwise the
/// uninterrupted result; see [`crate::checkpoint`]).
pub fn run_tension<L, P>(
    specimen: &Specimen<L::State, P>,
    law: L,
    config: &TensionConfig,
) -> Result<TensionResult, ProtocolError>
where
    L: SavableLaw,
{
    run_tension_observed(specimen, law, config, &mut [])
}

/// [`run_tension`] with `observers` called during the loading stage: each sees loading step 0
/// and every multiple of its period, and `finish` once at the end (frame writers for
/// ParaView, recorders). They never change the result.
pub fn run_tension_observed<L, P>(
    specimen: &Specimen<L::State, P>,
    law: L,
    config: &TensionConfig,
    observers: &mut Observers<'_, TensionScene<L>>,
) -> Result<TensionResult, ProtocolError>
where
    L: SavableLaw,
{
    tension(specimen, law, config, observers, None)
}

/// [`run_tension`] served by `store` (exact trajectory reuse, [`crate::trajectory_store`]):
/// restarted from the latest snapshot of an earlier run of the same family that the
/// strengths of `law` admit, and recorded for the next. The result is bitwise the one
/// [`run_tension`] gives; [`TrajectoryStore::last_run`] tells where it restarted.
/// `observers` as in [`run_tension_observed`] (a restart is taken only where they miss no
/// step).
pub fn run_tension_reusing<L, P>(
    specimen: &Specimen<L::State, P>,
    law: L,
    config: &TensionConfig,
    store: &mut TrajectoryStore,
    observers: &mut Observers<'_, TensionScene<L>>,
) -> Result<TensionResult, ProtocolError>
where
    L: StrengthFamily,
{
    let mut reuse = Harness::served_run::<TensionScene<L>, TensionSample>(
        store,
        "tension",
        config,
        specimen,
        &law,
        &(),
    )?;
    tension(specimen, law, config, observers, Some(&mut reuse))
}

/// The body of the tension runs, served by `reuse` when given.
fn tension<L, P>(
    specimen: &Specimen<L::State, P>,
    law: L,
    config: &TensionConfig,
    observers: &mut Observers<'_, TensionScene<L>>,
    reuse: Option<&mut dyn ServedRun<TensionScene<L>, TensionSample>>,
) -> Result<TensionResult, ProtocolError>
where
    L: SavableLaw,
{
    let (harness, rig, mut scene) = TensionRig::open(specimen, law, config)?;
    let run = &config.run;
    if reuse.is_some() {
        ReuseRun::watch(&mut scene);
    }

    let rule = StopRule::axial(config.post_peak_fraction, config.max_strain);
    let mut speed = |s: &mut TensionScene<L>, f: f64| -> Result<(), ProtocolError> {
        Ok(rig.set_speed(s.loading_mut(), f)?)
    };
    let ramp = Ramp::speeds(config.ramp_time, &mut speed);
    let [gb, gt] = rig.grips;
    let measure = |s: &TensionScene<L>| {
        let p = s.particles();
        let (sigma, _) = average_stress(p, s.contacts(), &rig.section);
        let rt = s.loading().reaction(gt, s.constraints()).force.y;
        let rb = s.loading().reaction(gb, s.constraints()).force.y;
        Ok(rig.sample(p, sigma, [rb, rt]))
    };
    let driven = harness.drive(&mut scene, run, rule, ramp, observers, reuse, measure)?;
    Ok(rig.finish(config, driven))
}
