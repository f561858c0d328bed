//! The loading loop every protocol shares: step, sample every k steps, track the peak and the
//! broken elements, apply the stop rule, respect the step cap.

use mesodem_contact::BreakMode;
use mesodem_integrator::EnergyLedger;
use mesodem_scene::{Crack, Observer, SceneError, SceneParts};

use crate::checkpoint::LoadingProgress;
use crate::loading_recorder::Recorder;
use crate::measurements::{ForceSegment, force_network, secant, secant_window};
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
    /// Stop when the lateral measure reaches this value (servo compression).
    pub lateral_limit: Option<f64>,
}

impl StopRule {
    /// The rule without a lateral limit.
    pub(crate) fn axial(post_peak_fraction: f64, limit: Option<f64>) -> Self {
        Self {
            post_peak_fraction,
            limit,
            lateral_limit: None,
        }
    }

    /// Why the test ends at sample `point` (with its `sample`), given the `peak` so far and the
    /// elements broken: after breakage, below the fraction of a positive peak, or no load at
    /// all from a specimen that never carried any (σt → 0: it fell apart); then the limits.
    pub(crate) fn stops<X>(
        &self,
        peak: Option<Peak>,
        counts: BreakCounts,
        point: &CurvePoint,
        sample: &Sample<X>,
    ) -> Option<StopReason> {
        if let Some(p) = peak
            && counts.total() > 0
            && ((p.stress > 0.0 && point.stress < self.post_peak_fraction * p.stress)
                || (p.stress <= 0.0 && point.stress <= 0.0 && point.step > 0))
        {
            return Some(StopReason::PostPeakDrop);
        }
        if self.limit.is_some_and(|l| sample.limit_measure >= l) {
            return Some(StopReason::StrainLimit);
        }
        if self
            .lateral_limit
            .is_some_and(|l| sample.lateral_measure >= l)
        {
            return Some(StopReason::LateralStrainLimit);
        }
        sample.stop
    }
}

/// One sample taken by a protocol: strain, stress, the value compared with the limit, and the
/// protocol's own extras.
pub(crate) struct Sample<X> {
    pub strain: f64,
    pub stress: f64,
    pub limit_measure: f64,
    /// Compared with [`StopRule::lateral_limit`] (0 where there is none).
    pub lateral_measure: f64,
    /// A stop the protocol itself calls at this sample (the lateral servo's
    /// [`StopReason::LateralControlLost`]); after the rule's own.
    pub stop: Option<StopReason>,
    pub extra: X,
}

/// The loop's output.
pub(crate) struct Driven<X> {
    pub curve: Vec<CurvePoint>,
    pub extras: Vec<X>,
    pub measurements: Measurements,
}

impl<X> Driven<X> {
    /// The secant window of the rising branch between `window[0]` and `window[1]` of the peak
    /// stress ([`secant_window`]), with the curve's secant modulus Δσ/Δε over it written into
    /// the measurements; `None` (modulus left unset) when the curve has no such window.
    pub fn secant_modulus(&mut self, window: [f64; 2]) -> Option<(f64, f64)> {
        let strain: Vec<f64> = self.curve.iter().map(|c| c.strain).collect();
        let stress: Vec<f64> = self.curve.iter().map(|c| c.stress).collect();
        let w = secant_window(&stress, window[0], window[1])?;
        self.measurements.modulus = secant(&strain, &stress, w);
        Some(w)
    }

    /// One value of each sample's extras, in curve order.
    pub fn series(&self, value: impl Fn(&X) -> f64) -> Vec<f64> {
        self.extras.iter().map(value).collect()
    }
}

pub(crate) fn finite(quantity: &'static str, value: f64, step: u64) -> Result<f64, ProtocolError> {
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

/// Writes a checkpoint of the scene `S` and the progress so far.
pub(crate) type SaveCheckpoint<'a, S, X> =
    dyn FnMut(&S, &LoadingProgress<X>) -> Result<(), ProtocolError> + 'a;

/// Checkpoints of the loading loop: `write` whenever the `cadence` says so
/// ([`crate::harness::Harness::saver`]).
pub(crate) struct Saver<'a, S, X> {
    pub cadence: crate::checkpoint::Cadence,
    pub write: Box<SaveCheckpoint<'a, S, X>>,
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
pub(crate) type SetSpeed<'a, S> = dyn FnMut(&mut S, f64) -> Result<(), ProtocolError> + 'a;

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

/// Sets the prescribed speeds before a step from the scene's state (a servo); called before
/// every step, after the ramp.
pub(crate) type StepControl<'a, S> = dyn FnMut(&mut S) -> Result<(), ProtocolError> + 'a;

/// The loading ramp: its duration t_r (s, 0 for none) and how to apply a speed fraction; and
/// the optional feedback `control` called before every step.
pub(crate) struct Ramp<'a, S> {
    pub time: f64,
    pub set: &'a mut SetSpeed<'a, S>,
    pub control: Option<&'a mut StepControl<'a, S>>,
}

impl<'a, S> Ramp<'a, S> {
    /// The ramp of duration `time` over the speeds `set` applies, without feedback.
    pub(crate) fn speeds(time: f64, set: &'a mut SetSpeed<'a, S>) -> Self {
        Self {
            time,
            set,
            control: None,
        }
    }

    /// Before a loading step at time `t` since the loading's start, step `dt`: the speed of
    /// the step at its mid-time until the ramp is over, then the feedback control.
    pub(crate) fn before_step(
        &mut self,
        scene: &mut S,
        t: f64,
        dt: f64,
    ) -> Result<(), ProtocolError> {
        if t < self.time + dt {
            (self.set)(scene, ramp_factor(t + 0.5 * dt, self.time))?;
        }
        if let Some(c) = self.control.as_mut() {
            c(scene)?;
        }
        Ok(())
    }
}

/// Where and when a sample of the loading loop was taken, and the ledger's energies then.
pub(crate) struct SampledAt {
    /// Steps of the scene since the loading started.
    pub step: u64,
    /// Time since the loading started (s).
    pub time: f64,
    pub kinetic_energy: f64,
    pub stored_energy: f64,
}

impl<X> LoadingProgress<X> {
    /// The progress of a loading stage that starts at scene step `start_step`, time
    /// `start_time`, with `cracks` breaks in the scene already.
    pub(crate) fn start(start_step: u64, start_time: f64, cracks: u64) -> Self {
        Self {
            steps: 0,
            start_step,
            start_time,
            start_cracks: cracks,
            counted_cracks: cracks,
            counts: BreakCounts::default(),
            curve: Vec::new(),
            samples: Vec::new(),
            peak: None,
            network_at_peak: Vec::new(),
        }
    }

    /// Counts the breaks of `modes`, those after the ones counted so far, of the scene's
    /// `cracks` breaks in all.
    pub(crate) fn count_breaks(&mut self, modes: impl Iterator<Item = BreakMode>, cracks: u64) {
        for m in modes {
            match m {
                BreakMode::Tension => self.counts.tension += 1,
                BreakMode::Shear => self.counts.shear += 1,
            }
        }
        self.counted_cracks = cracks;
    }

    /// Records the sample `s` taken `at`: its curve point (every value checked finite), the
    /// peak (with the force network `network` when it is a new one); the reason to stop by
    /// `rule`, if any.
    pub(crate) fn record(
        &mut self,
        rule: &StopRule,
        s: Sample<X>,
        at: SampledAt,
        network: impl FnOnce() -> Vec<ForceSegment>,
    ) -> Result<Option<StopReason>, ProtocolError> {
        let step = at.step;
        let point = CurvePoint {
            step,
            time: at.time,
            strain: finite("strain", s.strain, step)?,
            stress: finite("stress", s.stress, step)?,
            broken_tension: self.counts.tension,
            broken_shear: self.counts.shear,
            kinetic_energy: finite("kinetic energy", at.kinetic_energy, step)?,
            stored_energy: finite("stored energy", at.stored_energy, step)?,
        };
        if self.peak.is_none_or(|p| point.stress > p.stress) {
            self.peak = Some(Peak {
                index: self.curve.len(),
                stress: point.stress,
                strain: point.strain,
                kinetic_to_stored: point.kinetic_to_stored(),
            });
            self.network_at_peak = network();
        }
        let end = rule.stops(self.peak, self.counts, &point, &s);
        self.curve.push(point);
        self.samples.push(s.extra);
        Ok(end)
    }

    /// The loop's output after `steps` loading steps stopped by `stop`: the curve, the
    /// samples and the measurements, with the breaks of the loading `cracks`, the final
    /// force network and the ledger's energies.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn finish(
        self,
        stop: StopReason,
        max_steps: u64,
        steps: u64,
        time_step: f64,
        cracks: Vec<Crack>,
        network_final: Vec<ForceSegment>,
        ledger: &EnergyLedger,
    ) -> Driven<X> {
        let measurements = Measurements {
            stop,
            max_steps,
            steps,
            time_step,
            peak: self.peak,
            modulus: None,
            breaks: BreakCounts::of(&cracks),
            cracks,
            network_at_peak: self.network_at_peak,
            network_final,
            energy: EnergySummary::of(ledger),
        };
        Driven {
            curve: self.curve,
            extras: self.samples,
            measurements,
        }
    }
}

/// Runs the loading stage of `scene` (already built, seated and loaded) until `rule` or
/// `run.max_steps`. `measure` is called on the initial state and every `run.sample_every`
/// steps. Cracks and energies count from the call. With `resume` (a restored scene and its
/// checked progress) the loop continues after the saved step exactly as the uninterrupted run
/// would; with `save`, its `write` is called after every `every`-th loading step that does
/// not end the test; with `record`, its `after_step` after every loading step that does not
/// end the test and `finish` at the end (a [`crate::trajectory_store`] run). The prescribed speeds follow `ramp` ([`ramp_factor`]). Each observer
/// sees the initial state (loading step 0) and every loading step that is a multiple of its
/// period, and [`Observer::finish`] once at the end; observers never change the result.
#[allow(clippy::too_many_arguments)]
pub(crate) fn drive<S: SceneParts, X>(
    scene: &mut S,
    run: &RunConfig,
    rule: StopRule,
    resume: Option<LoadingProgress<X>>,
    mut save: Option<Saver<'_, S, X>>,
    mut ramp: Ramp<'_, S>,
    observers: &mut Observers<'_, S>,
    mut record: Option<&mut dyn Recorder<S, X>>,
    mut measure: impl FnMut(&S) -> Result<Sample<X>, ProtocolError>,
) -> Result<Driven<X>, ProtocolError> {
    let resumed = resume.is_some();
    let mut pr = match resume {
        Some(p) => p,
        None => {
            scene.scene_mut().reset_ledger();
            let s = scene.scene();
            LoadingProgress::start(s.step_count(), s.time(), s.cracks().len() as u64)
        }
    };
    let mut stop = StopReason::MaxSteps;
    // a fresh run samples its initial state without a step; a resumed one steps first
    let mut step_first = resumed;
    loop {
        if step_first {
            let t = scene.scene().time() - pr.start_time;
            let dt = scene.scene().dt();
            ramp.before_step(scene, t, dt)?;
            pr.steps += 1;
            scene.scene_mut().step()?;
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
            let cracks = scene.scene().cracks();
            let fresh = cracks[pr.counted_cracks as usize..].iter().map(|c| c.mode);
            pr.count_breaks(fresh, cracks.len() as u64);
            let s = measure(scene)?;
            let sc = scene.scene();
            let at = SampledAt {
                step: sc.step_count() - pr.start_step,
                time: sc.time() - pr.start_time,
                kinetic_energy: sc.ledger().kinetic(),
                stored_energy: sc.ledger().stored(),
            };
            let network = || force_network(sc.particles(), sc.contacts());
            if let Some(reason) = pr.record(&rule, s, at, network)? {
                stop = reason;
                break;
            }
        }
        if last {
            break;
        }
        if let Some(s) = save.as_mut()
            && k > 0
            && s.cadence.due(k)
        {
            (s.write)(scene, &pr)?;
        }
        if let Some(r) = record.as_mut() {
            r.after_step(k, scene, &pr)?;
        }
    }
    for o in observers.iter_mut() {
        o.finish(scene).map_err(observer_failed(pr.steps))?;
    }
    if let Some(r) = record.as_mut() {
        r.finish(scene.scene().step_count() - pr.start_step);
    }
    let s = scene.scene();
    let cracks = s.cracks()[pr.start_cracks as usize..].to_vec();
    let network_final = force_network(s.particles(), s.contacts());
    let steps = s.step_count() - pr.start_step;
    Ok(pr.finish(
        stop,
        run.max_steps,
        steps,
        s.dt(),
        cracks,
        network_final,
        s.ledger(),
    ))
}
