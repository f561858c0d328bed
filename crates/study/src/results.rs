//! The rows of a study and their errors against the reference row.
//!
//! A row's errors are relative errors |x/x_ref − 1| of the peak stress, the strain at peak and
//! the secant modulus against the study's first row, the reference. The results are assembled
//! from the runs' outcomes in job order ([`SweepResults::add`]), so a study whose runs were made
//! in another order, or in other processes, gives the same results bit for bit.

use mesodem_protocols::{EnergySummary, Protocol, ProtocolError, StopReason};
use serde::{Deserialize, Serialize};

use crate::{Knob, KnobValues, SweepJob};

/// One run of a study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepRow {
    /// Protocol.
    pub protocol: Protocol,
    /// The knob moved away from the reference; `None` for the reference and the extra runs.
    pub knob: Option<Knob>,
    /// `reference`, the knob's name, or the extra run's label.
    pub label: String,
    /// The knob's value (the reference: 0).
    pub value: f64,
    /// Every knob of the run.
    pub setting: KnobValues,
    /// Particles of the specimen.
    pub particles: usize,
    /// Time step (s).
    pub time_step: f64,
    /// Loading steps.
    pub steps: u64,
    /// Seating cycles before loading (flexure; 0 otherwise).
    pub seat_steps: u64,
    /// Wall time of the test, seating included, specimen generation excluded (s).
    pub wall_time: f64,
    /// particles × (steps + seat_steps).
    pub particle_steps: f64,
    /// particle_steps / wall_time.
    pub particle_steps_per_s: f64,
    /// Why the test ended.
    pub stop: StopReason,
    /// Peak stress (Pa).
    pub peak_stress: Option<f64>,
    /// Strain at peak (-).
    pub peak_strain: Option<f64>,
    /// Secant modulus (Pa).
    pub modulus: Option<f64>,
    /// |peak stress / reference − 1|.
    pub peak_stress_error: Option<f64>,
    /// |strain at peak / reference − 1|.
    pub peak_strain_error: Option<f64>,
    /// |modulus / reference − 1|.
    pub modulus_error: Option<f64>,
    /// |energy balance error| / (|boundary work| + |body work|) over the loading stage.
    pub energy_balance_error: f64,
    /// Kinetic-to-stored energy ratio at the peak.
    pub kinetic_to_stored: Option<f64>,
}

impl std::fmt::Display for SweepRow {
    /// One progress line: label, value, steps, wall time, speed, peak, errors, energy, K/U.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let o = |v: Option<f64>| v.unwrap_or(f64::NAN);
        write!(
            f,
            "{:11} {:16} {:>6} | {:>8} steps {:>7.1} s {:.2e} p-steps/s | σ {:.4e} err {:.2e} \
             ε {:.2e} E {:.2e} | energy {:.1e} K/U {:.1e} {:?}",
            self.protocol.name(),
            self.label,
            self.value,
            self.steps + self.seat_steps,
            self.wall_time,
            self.particle_steps_per_s,
            o(self.peak_stress),
            o(self.peak_stress_error),
            o(self.peak_strain_error),
            o(self.modulus_error),
            self.energy_balance_error,
            o(self.kinetic_to_stored),
            self.stop
        )
    }
}

impl SweepRow {
    /// The largest of the three headline errors; `None` if one of them is missing.
    #[must_use]
    pub fn headline_error(&self) -> Option<f64> {
        Some(
            self.peak_stress_error?
                .max(self.peak_strain_error?)
                .max(self.modulus_error?),
        )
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

/// The rows of one study, the reference first, with the machine load around it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepResults {
    /// Protocol.
    pub protocol: Protocol,
    /// Every run, the reference first.
    pub rows: Vec<SweepRow>,
    /// 1-minute load average at the start and at the end (Linux `/proc/loadavg`; `None`
    /// elsewhere): wall times are only comparable at similar load.
    pub load_average: [Option<f64>; 2],
    /// Settings left out because their specimen could not be prepared (label, value, the
    /// [`ProtocolError::InvalidSpecimen`] message), e.g. a coarse genesis whose release broke
    /// joints that N_r re-partitioning cannot carry over. The reference is never skipped.
    #[serde(default)]
    pub skipped: Vec<(String, f64, String)>,
}

/// Label of the extra run of [`crate::Sweep::standard`] that repeats the reference with the
/// time step 0.1 % longer: its difference from the reference is the trajectory sensitivity of
/// the specimen (bond breakage amplifies any perturbation), the floor below which a knob's
/// error is not resolved.
pub const NOISE_FLOOR_LABEL: &str = "noise_floor";

impl SweepResults {
    /// Empty results of `protocol`, the load average taken now.
    #[must_use]
    pub fn new(protocol: Protocol) -> Self {
        Self {
            protocol,
            rows: Vec::new(),
            load_average: [load_average(), None],
            skipped: Vec::new(),
        }
    }

    /// Adds the outcome of `job` (the next job in job order): a row gets its errors against
    /// the first row, the reference (the first row's errors are 0 by construction); a setting
    /// whose specimen could not be prepared is listed in [`Self::skipped`], unless it is the
    /// first, which is [`ProtocolError::InvalidSpecimen`].
    pub fn add(&mut self, job: &SweepJob, outcome: JobOutcome) -> Result<(), ProtocolError> {
        let mut row = match outcome {
            JobOutcome::Row(row) => *row,
            JobOutcome::Skipped(message) if self.rows.is_empty() => {
                return Err(ProtocolError::InvalidSpecimen { message });
            }
            JobOutcome::Skipped(message) => {
                self.skipped.push((job.label.clone(), job.value, message));
                return Ok(());
            }
        };
        let r = self.rows.first().unwrap_or(&row);
        let errors = [
            absolute_relative_error(row.peak_stress, r.peak_stress),
            absolute_relative_error(row.peak_strain, r.peak_strain),
            absolute_relative_error(row.modulus, r.modulus),
        ];
        [
            row.peak_stress_error,
            row.peak_strain_error,
            row.modulus_error,
        ] = errors;
        self.rows.push(row);
        Ok(())
    }

    /// The headline error of the [`NOISE_FLOOR_LABEL`] run, if there is one.
    #[must_use]
    pub fn noise_floor(&self) -> Option<f64> {
        self.rows
            .iter()
            .find(|r| r.label == NOISE_FLOOR_LABEL)?
            .headline_error()
    }
}

/// The absolute relative error |x/reference − 1| of optional values (unsigned; the calibration's
/// signed error is `signed_relative_error`); `None` when either is missing or the reference is
/// zero.
#[must_use]
pub fn absolute_relative_error(x: Option<f64>, reference: Option<f64>) -> Option<f64> {
    let (x, r) = (x?, reference?);
    let e = (x / r - 1.0).abs();
    (r.abs() > 0.0 && e.is_finite()).then_some(e)
}

/// The 1-minute load average (Linux), or `None`.
#[must_use]
pub fn load_average() -> Option<f64> {
    std::fs::read_to_string("/proc/loadavg")
        .ok()?
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

/// |balance error| / (|boundary work| + |body work|), 0 when no work was done.
#[must_use]
pub fn energy_balance_error(e: &EnergySummary) -> f64 {
    let work = e.boundary_work.abs() + e.body_work.abs();
    if work > 0.0 {
        e.balance_error.abs() / work
    } else {
        0.0
    }
}
