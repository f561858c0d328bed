//! One run of a study as an independent job: its description ([`SweepJob`]), and the run
//! itself ([`run_job`]), a pure function of the job and its specimen.
//!
//! A study is planned as a list of jobs ([`crate::Sweep::jobs`]); the jobs may run in any
//! order, on any thread or in any process, and the results are assembled from their outcomes
//! in job order ([`crate::SweepResults::add`]). Only the wall time (and the speed derived from
//! it) depends on where and when a job ran.

use std::borrow::Borrow;
use std::time::Instant;

use mesodem_protocols::{ProtocolError, SavableLaw};
use serde::{Deserialize, Serialize};

use crate::{Case, Knob, KnobValues, Sweep, SweepRow, energy_balance_error};

/// One run of a study: the knob moved away from the reference (`None` for the reference and
/// the extra runs), the row's label and value, and the setting.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepJob {
    /// The knob moved; `None` for the reference and the extra runs.
    pub knob: Option<Knob>,
    /// `reference`, the knob's name, or the extra run's label.
    pub label: String,
    /// The knob's value (the reference and extra runs: 0).
    pub value: f64,
    /// Every knob of the run.
    pub setting: KnobValues,
}

impl SweepJob {
    /// A name for the run in messages: `reference`, `damping = 0.3`, `noise_floor`.
    #[must_use]
    pub fn name(&self) -> String {
        match self.knob {
            Some(_) => format!("{} = {}", self.label, self.value),
            None => self.label.clone(),
        }
    }
}

/// What a job gives: its row (errors not yet filled in: they need the reference row), or the
/// reason its specimen could not be prepared.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum JobOutcome {
    /// The run's row, errors `None`.
    Row(Box<SweepRow>),
    /// The specimen factory's [`ProtocolError::InvalidSpecimen`] message (or its
    /// [`ProtocolError::Packing`] error's text).
    Skipped(String),
}

/// Runs `job` of `sweep`: validates its setting, asks `case` for the specimen and laws of the
/// setting (an [`ProtocolError::InvalidSpecimen`] or [`ProtocolError::Packing`] from it makes
/// the job [`JobOutcome::Skipped`]; any other error is returned), runs the test at the setting
/// and measures it. The wall time covers the test (seating included), not the specimen.
pub fn run_job<L, WL, P, C>(
    sweep: &Sweep,
    job: &SweepJob,
    case: impl FnOnce(&KnobValues) -> Result<C, ProtocolError>,
) -> Result<JobOutcome, ProtocolError>
where
    L: SavableLaw + Clone,
    WL: SavableLaw + Clone,
    C: Borrow<Case<L, WL, P>>,
{
    let s = job.setting;
    s.validate()?;
    let case = match case(&s) {
        Ok(c) => c,
        Err(ProtocolError::InvalidSpecimen { message }) => return Ok(JobOutcome::Skipped(message)),
        Err(ProtocolError::Packing(e)) => return Ok(JobOutcome::Skipped(e.to_string())),
        Err(e) => return Err(e),
    };
    let case = case.borrow();
    let test = sweep.test.configured(&s, sweep.sample_every_at(&s));
    let t0 = Instant::now();
    let (m, seat_steps) = test.run(case)?;
    let wall_time = t0.elapsed().as_secs_f64();
    let particles = case.specimen.particles.len();
    let particle_steps = particles as f64 * (m.steps + seat_steps) as f64;
    let peak = m.peak;
    Ok(JobOutcome::Row(Box::new(SweepRow {
        protocol: sweep.test.protocol(),
        knob: job.knob,
        label: job.label.clone(),
        value: job.value,
        setting: s,
        particles,
        time_step: m.time_step,
        steps: m.steps,
        seat_steps,
        wall_time,
        particle_steps,
        particle_steps_per_s: particle_steps / wall_time.max(1e-9),
        stop: m.stop,
        peak_stress: peak.map(|p| p.stress),
        peak_strain: peak.map(|p| p.strain),
        modulus: m.modulus,
        peak_stress_error: None,
        peak_strain_error: None,
        modulus_error: None,
        energy_balance_error: energy_balance_error(&m.energy),
        kinetic_to_stored: peak.map(|p| p.kinetic_to_stored),
    })))
}
