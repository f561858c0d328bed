//! The loading loop every protocol shares: step, sample every k steps, track the peak and the
//! broken elements, apply the stop rule, respect the step cap.

use mesodem_contact::{BreakMode, ContactLaw};
use mesodem_scene::{BodyForce, Loading, Scene, Walls};

use crate::measurements::force_network;
use crate::{
    BreakCounts, CurvePoint, EnergySummary, Measurements, Peak, ProtocolError, RunConfig,
    StopReason,
};

/// When the loading stage ends (besides the step cap).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct StopRule {
    /// Stop when, after at least one element broke, the stress falls below this fraction of
    /// the peak.
    pub post_peak_fraction: f64,
    /// Stop when the strain (or deflection) measure reaches this value.
    pub limit: Option<f64>,
}

/// One sample taken by a protocol: strain, stress, the value compared with the limit, and the
/// protocol's own extras.
pub(crate) struct Sample<X> {
    pub strain: f64,
    pub stress: f64,
    pub limit_measure: f64,
    pub extra: X,
}

/// The loop's output.
pub(crate) struct Driven<X> {
    pub curve: Vec<CurvePoint>,
    pub extras: Vec<X>,
    pub measurements: Measurements,
}

fn finite(quantity: &'static str, value: f64, step: u64) -> Result<f64, ProtocolError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ProtocolError::NonFinite {
            quantity,
            value,
            step,
        })
    }
}

/// Runs the loading stage of `scene` (already built, seated and loaded) until `rule` or
/// `run.max_steps`. `measure` is called on the initial state and every `run.sample_every`
/// steps. Cracks and energies count from the call.
pub(crate) fn drive<L, W, G, D, X>(
    scene: &mut Scene<L, W, G, D>,
    run: &RunConfig,
    rule: StopRule,
    mut measure: impl FnMut(&Scene<L, W, G, D>) -> Result<Sample<X>, ProtocolError>,
) -> Result<Driven<X>, ProtocolError>
where
    L: ContactLaw,
    W: Walls,
    G: BodyForce,
    D: Loading,
{
    scene.reset_ledger();
    let crack_start = scene.cracks().len();
    let (step0, time0) = (scene.step_count(), scene.time());
    let mut counts = BreakCounts::default();
    let mut counted = crack_start;
    let mut curve: Vec<CurvePoint> = Vec::new();
    let mut extras = Vec::new();
    let mut peak: Option<Peak> = None;
    let mut network_at_peak = Vec::new();
    let mut stop = StopReason::MaxSteps;
    let mut k: u64 = 0;
    loop {
        if k > 0 {
            scene.step()?;
        }
        let last = k == run.max_steps;
        if k % run.sample_every == 0 || last {
            for c in &scene.cracks()[counted..] {
                match c.mode {
                    BreakMode::Tension => counts.tension += 1,
                    BreakMode::Shear => counts.shear += 1,
                }
            }
            counted = scene.cracks().len();
            let s = measure(scene)?;
            let step = scene.step_count() - step0;
            let point = CurvePoint {
                step,
                time: scene.time() - time0,
                strain: finite("strain", s.strain, step)?,
                stress: finite("stress", s.stress, step)?,
                broken_tension: counts.tension,
                broken_shear: counts.shear,
                kinetic_energy: finite("kinetic energy", scene.ledger().kinetic(), step)?,
                stored_energy: finite("stored energy", scene.ledger().stored(), step)?,
            };
            if peak.is_none_or(|p| point.stress > p.stress) {
                peak = Some(Peak {
                    index: curve.len(),
                    stress: point.stress,
                    strain: point.strain,
                    kinetic_to_stored: energy_ratio(point.kinetic_energy, point.stored_energy),
                });
                network_at_peak = force_network(scene.particles(), scene.contacts());
            }
            curve.push(point);
            extras.push(s.extra);
            // after breakage: below the fraction of a positive peak, or no load at all from a
            // specimen that never carried any (σt → 0: it fell apart)
            if let Some(p) = peak
                && counts.total() > 0
                && ((p.stress > 0.0 && point.stress < rule.post_peak_fraction * p.stress)
                    || (p.stress <= 0.0 && point.stress <= 0.0 && point.step > 0))
            {
                stop = StopReason::PostPeakDrop;
                break;
            }
            if rule.limit.is_some_and(|l| s.limit_measure >= l) {
                stop = StopReason::StrainLimit;
                break;
            }
        }
        if last {
            break;
        }
        k += 1;
    }
    let measurements = Measurements {
        stop,
        max_steps: run.max_steps,
        steps: scene.step_count() - step0,
        time_step: scene.dt(),
        peak,
        modulus: None,
        breaks: BreakCounts::of(&scene.cracks()[crack_start..]),
        cracks: scene.cracks()[crack_start..].to_vec(),
        network_at_peak,
        network_final: force_network(scene.particles(), scene.contacts()),
        energy: EnergySummary::of(scene.ledger()),
    };
    Ok(Driven {
        curve,
        extras,
        measurements,
    })
}

/// K/U, 0 when both vanish, `f64::MAX` when only U does (JSON has no infinity).
pub(crate) fn energy_ratio(kinetic: f64, stored: f64) -> f64 {
    if stored > 0.0 {
        kinetic / stored
    } else if kinetic > 0.0 {
        f64::MAX
    } else {
        0.0
    }
}
