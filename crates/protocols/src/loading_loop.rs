//! The loading loop every protocol shares: step, sample every k steps, track the peak and the
//! broken elements, apply the stop rule, respect the step cap.

use mesodem_contact::{BreakMode, ContactLaw};
use mesodem_scene::{BodyForce, Loading, Observer, Scene, SceneError, Walls};

use crate::checkpoint::Progress;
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

/// Writes a checkpoint of the scene and the progress so far.
pub(crate) type SaveCheckpoint<'a, L, W, G, D, X> =
    dyn FnMut(&Scene<L, W, G, D>, &Progress<X>) -> Result<(), ProtocolError> + 'a;

/// Checkpoints of the loading loop: `write` after every `every`-th step.
pub(crate) struct Saver<'a, L, W, G, D, X>
where
    L: ContactLaw,
    W: Walls,
    G: BodyForce,
    D: Loading,
{
    pub every: u64,
    pub write: &'a mut SaveCheckpoint<'a, L, W, G, D, X>,
}

/// Smooth start of the loading (half-cosine ramp): the prescribed speeds are v·r(t) with
/// r(t) = ½(1 − cos(πt/t_r)) for 0 ≤ t < t_r and 1 after, t counted from the start of loading.
/// A speed switched on at once rings the specimen (its first modes, lightly damped at α = 0.1)
/// and the ringing is still a few per cent of the stored energy at 20 % of a brittle peak; the
/// ramp costs a displacement of only v·t_r/2.
pub(crate) fn ramp_factor(t: f64, ramp_time: f64) -> f64 {
    if t >= ramp_time {
        1.0
    } else {
        0.5 * (1.0 - (std::f64::consts::PI * t / ramp_time).cos())
    }
}

/// Sets the protocol's prescribed speeds to the given fraction of their full value.
pub(crate) type SetSpeed<'a, L, W, G, D> =
    dyn FnMut(&mut Scene<L, W, G, D>, f64) -> Result<(), ProtocolError> + 'a;

/// The observers of a protocol's loading stage (frame writers, recorders).
pub type Observers<'o, S> = [&'o mut dyn Observer<S>];

fn observer_failed(step: u64) -> impl Fn(mesodem_scene::ObserverError) -> ProtocolError {
    move |e| {
        ProtocolError::Scene(SceneError::Observer {
            step,
            message: e.to_string(),
        })
    }
}

/// The loading ramp: its duration t_r (s, 0 for none) and how to apply a speed fraction.
pub(crate) struct Ramp<'a, L, W, G, D>
where
    L: ContactLaw,
    W: Walls,
    G: BodyForce,
    D: Loading,
{
    pub time: f64,
    pub set: &'a mut SetSpeed<'a, L, W, G, D>,
}

/// Runs the loading stage of `scene` (already built, seated and loaded) until `rule` or
/// `run.max_steps`. `measure` is called on the initial state and every `run.sample_every`
/// steps. Cracks and energies count from the call. With `resume` (a restored scene and its
/// checked progress) the loop continues after the saved step exactly as the uninterrupted run
/// would; with `save`, its `write` is called after every `every`-th loading step that does
/// not end the test. The prescribed speeds follow `ramp` ([`ramp_factor`]). Each observer
/// sees the initial state (loading step 0) and every loading step that is a multiple of its
/// period, and [`Observer::finish`] once at the end; observers never change the result.
#[allow(clippy::too_many_arguments)]
pub(crate) fn drive<L, W, G, D, X>(
    scene: &mut Scene<L, W, G, D>,
    run: &RunConfig,
    rule: StopRule,
    resume: Option<Progress<X>>,
    mut save: Option<Saver<'_, L, W, G, D, X>>,
    ramp: Ramp<'_, L, W, G, D>,
    observers: &mut Observers<'_, Scene<L, W, G, D>>,
    mut measure: impl FnMut(&Scene<L, W, G, D>) -> Result<Sample<X>, ProtocolError>,
) -> Result<Driven<X>, ProtocolError>
where
    L: ContactLaw,
    W: Walls,
    G: BodyForce,
    D: Loading,
{
    let resumed = resume.is_some();
    let mut pr = match resume {
        Some(p) => p,
        None => {
            scene.reset_ledger();
            let cracks = scene.cracks().len() as u64;
            Progress {
                steps: 0,
                start_step: scene.step_count(),
                start_time: scene.time(),
                start_cracks: cracks,
                counted_cracks: cracks,
                counts: BreakCounts::default(),
                curve: Vec::new(),
                samples: Vec::new(),
                peak: None,
                network_at_peak: Vec::new(),
            }
        }
    };
    let mut stop = StopReason::MaxSteps;
    // a fresh run samples its initial state without a step; a resumed one steps first
    let mut step_first = resumed;
    loop {
        if step_first {
            // the speed of this step, at its mid-time, until the ramp is over
            let t = scene.time() - pr.start_time;
            if t < ramp.time + scene.dt() {
                (ramp.set)(scene, ramp_factor(t + 0.5 * scene.dt(), ramp.time))?;
            }
            pr.steps += 1;
            scene.step()?;
        }
        step_first = true;
        let k = pr.steps;
        let last = k == run.max_steps;
        for o in observers.iter_mut() {
            if k.is_multiple_of(o.every().max(1)) {
                o.observe(scene).map_err(observer_failed(k))?;
            }
        }
        if k % run.sample_every == 0 || last {
            // counts checked against the crack list when the progress was restored
            let counted = pr.counted_cracks as usize;
            for c in &scene.cracks()[counted..] {
                match c.mode {
                    BreakMode::Tension => pr.counts.tension += 1,
                    BreakMode::Shear => pr.counts.shear += 1,
                }
            }
            pr.counted_cracks = scene.cracks().len() as u64;
            let s = measure(scene)?;
            let step = scene.step_count() - pr.start_step;
            let point = CurvePoint {
                step,
                time: scene.time() - pr.start_time,
                strain: finite("strain", s.strain, step)?,
                stress: finite("stress", s.stress, step)?,
                broken_tension: pr.counts.tension,
                broken_shear: pr.counts.shear,
                kinetic_energy: finite("kinetic energy", scene.ledger().kinetic(), step)?,
                stored_energy: finite("stored energy", scene.ledger().stored(), step)?,
            };
            if pr.peak.is_none_or(|p| point.stress > p.stress) {
                pr.peak = Some(Peak {
                    index: pr.curve.len(),
                    stress: point.stress,
                    strain: point.strain,
                    kinetic_to_stored: energy_ratio(point.kinetic_energy, point.stored_energy),
                });
                pr.network_at_peak = force_network(scene.particles(), scene.contacts());
            }
            pr.curve.push(point);
            pr.samples.push(s.extra);
            // after breakage: below the fraction of a positive peak, or no load at all from a
            // specimen that never carried any (σt → 0: it fell apart)
            if let Some(p) = pr.peak
                && pr.counts.total() > 0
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
        if let Some(s) = save.as_mut()
            && k > 0
            && k % s.every == 0
        {
            (s.write)(scene, &pr)?;
        }
    }
    for o in observers.iter_mut() {
        o.finish(scene).map_err(observer_failed(pr.steps))?;
    }
    let crack_start = pr.start_cracks as usize;
    let measurements = Measurements {
        stop,
        max_steps: run.max_steps,
        steps: scene.step_count() - pr.start_step,
        time_step: scene.dt(),
        peak: pr.peak,
        modulus: None,
        breaks: BreakCounts::of(&scene.cracks()[crack_start..]),
        cracks: scene.cracks()[crack_start..].to_vec(),
        network_at_peak: pr.network_at_peak,
        network_final: force_network(scene.particles(), scene.contacts()),
        energy: EnergySummary::of(scene.ledger()),
    };
    Ok(Driven {
        curve: pr.curve,
        extras: pr.samples,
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
