//! Work–precision study of the numerical choices of a test (the diagrams numerical-ODE libraries
//! publish): for one protocol, a converged reference run (small time-step safety factor, slow
//! loading, fine particles, many flat-joint elements) and then one knob at a time swept away
//! from it, the other knobs held at the reference. Every run records its cost (wall time,
//! steps, particle-steps/s) and its error: the relative error of peak stress, strain at peak and
//! secant modulus against the reference, the energy-balance error and K/U at the peak.
//!
//! Cost is counted in particle-steps (particles × (loading steps + seating cycles)), which is
//! deterministic; wall time is recorded next to it. The recommended value of a knob is the
//! cheapest swept value whose headline errors are all within the tolerance
//! ([`recommend`]); the measured errors become an [`ErrorBands`] table that a pipeline can query
//! for the expected error of any setting ([`ErrorBands::expected`]).
//!
//! The particle resolution and the number of flat-joint elements N_r change the specimen, so
//! the sweep asks a caller-provided factory for the specimen and law of each setting
//! ([`run_sweep`]); for a flat-jointed specimen whose joints are all intact,
//! [`with_flat_joint_elements`] re-partitions every joint into another N_r exactly (the
//! resultants of an intact joint do not depend on N_r).

mod bands;
mod output;
mod quick_study;
mod recommend;
mod specimen_edit;

use std::time::Instant;

use mesodem_contact::{ContactLaw, MAX_ELEMENTS};
use mesodem_packing::Specimen;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::{
    CompressionConfig, EnergySummary, FlexureConfig, Measurements, ProtocolError, StopReason,
    TensionConfig, run_compression, run_flexure, run_tension,
};

pub use bands::{ErrorBand, ErrorBands, ExpectedError};
pub use output::{CSV_HEADER, write_csv, write_svg};
pub use quick_study::{
    Prepared, SUPPORT_FRICTION, SpecimenCache, quick_specimen, quick_test, recommended_extras,
    with_recommended,
};
pub use recommend::{Recommendation, Tolerance, combine, recommend};
pub use specimen_edit::{disordered_lattice, largest_joint_cluster, with_flat_joint_elements};

/// The virtual test a study is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Protocol {
    /// Four-point flexure ([`run_flexure`]).
    Flexure,
    /// Uniaxial compression ([`run_compression`]).
    Compression,
    /// Direct tension ([`run_tension`]).
    Tension,
}

impl Protocol {
    /// Lower-case name (CSV, file names).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Protocol::Flexure => "flexure",
            Protocol::Compression => "compression",
            Protocol::Tension => "tension",
        }
    }

    /// The paper's loading velocity of the protocol (m/s): punches 5 mm/s, platens and grips
    /// 10 mm/s (Yang et al. 2026, §4.3.2–4.3.4); [`Setting::velocity_factor`] multiplies it.
    #[must_use]
    pub fn paper_velocity(self) -> f64 {
        match self {
            Protocol::Flexure => FlexureConfig::default().punch_velocity,
            Protocol::Compression => CompressionConfig::default().platen_velocity,
            Protocol::Tension => TensionConfig::default().grip_velocity,
        }
    }
}

/// A numerical choice that trades accuracy for time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Knob {
    /// Safety factor of the stable time step, `run.time_step_safety`.
    TimeStepSafety,
    /// Loading velocity as a multiple of the paper's ([`Protocol::paper_velocity`]).
    LoadingVelocity,
    /// Cundall local damping α of the loading stage, `run.damping`.
    Damping,
    /// Number of elements N_r of every flat joint.
    FlatJointElements,
    /// Particle size factor handed to the specimen factory (larger: coarser, fewer particles).
    Resolution,
}

impl Knob {
    /// Every knob, in table order.
    pub const ALL: [Knob; 5] = [
        Knob::TimeStepSafety,
        Knob::LoadingVelocity,
        Knob::Damping,
        Knob::FlatJointElements,
        Knob::Resolution,
    ];

    /// snake_case name (CSV).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Knob::TimeStepSafety => "time_step_safety",
            Knob::LoadingVelocity => "velocity_factor",
            Knob::Damping => "damping",
            Knob::FlatJointElements => "elements",
            Knob::Resolution => "particle_scale",
        }
    }
}

/// The value of every knob in one run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Setting {
    /// Time-step safety factor, in (0, 1].
    pub time_step_safety: f64,
    /// Loading velocity / the paper's loading velocity (> 0).
    pub velocity_factor: f64,
    /// Local damping α of the loading stage, in [0, 1).
    pub damping: f64,
    /// Flat-joint elements N_r, in 1..=[`MAX_ELEMENTS`] (8).
    pub elements: usize,
    /// Particle size factor, as the specimen factory reads it (the study's example: the paste
    /// median over `mesodem_packing::presets::PASTE_MEDIAN`).
    pub particle_scale: f64,
}

impl Setting {
    /// The defaults before this study: safety 0.8, the paper's velocity, α = 0.1 (Table 4),
    /// N_r = 2 (PFC2D), the paper's paste median.
    pub const PAPER: Setting = Setting {
        time_step_safety: 0.8,
        velocity_factor: 1.0,
        damping: 0.1,
        elements: 2,
        particle_scale: 1.0,
    };

    /// The value of `knob` (N_r as a float).
    #[must_use]
    pub fn value(&self, knob: Knob) -> f64 {
        match knob {
            Knob::TimeStepSafety => self.time_step_safety,
            Knob::LoadingVelocity => self.velocity_factor,
            Knob::Damping => self.damping,
            Knob::FlatJointElements => self.elements as f64,
            Knob::Resolution => self.particle_scale,
        }
    }

    /// The same setting with `knob` at `value` (N_r rounded to the nearest integer).
    #[must_use]
    pub fn with(mut self, knob: Knob, value: f64) -> Self {
        match knob {
            Knob::TimeStepSafety => self.time_step_safety = value,
            Knob::LoadingVelocity => self.velocity_factor = value,
            Knob::Damping => self.damping = value,
            Knob::FlatJointElements => self.elements = value.round().max(0.0) as usize,
            Knob::Resolution => self.particle_scale = value,
        }
        self
    }

    fn validate(&self) -> Result<(), ProtocolError> {
        let bad = |field, value, range| {
            Err(ProtocolError::InvalidConfig {
                field,
                value,
                range,
            })
        };
        if !(self.velocity_factor.is_finite() && self.velocity_factor > 0.0) {
            return bad("setting.velocity_factor", self.velocity_factor, "(0, ∞)");
        }
        if !(self.particle_scale.is_finite() && self.particle_scale > 0.0) {
            return bad("setting.particle_scale", self.particle_scale, "(0, ∞)");
        }
        if self.elements == 0 || self.elements > MAX_ELEMENTS {
            return bad("setting.elements", self.elements as f64, "[1, 8]");
        }
        Ok(())
    }
}

/// A protocol with its base configuration; the sweep overrides the time-step safety, the
/// loading damping, the loading velocity and the sampling interval of each run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum LabTest {
    /// Four-point flexure (seating settings, beam geometry and step cap kept).
    Flexure(FlexureConfig),
    /// Uniaxial compression.
    Compression(CompressionConfig),
    /// Direct tension.
    Tension(TensionConfig),
}

impl LabTest {
    /// Which protocol.
    #[must_use]
    pub fn protocol(&self) -> Protocol {
        match self {
            LabTest::Flexure(_) => Protocol::Flexure,
            LabTest::Compression(_) => Protocol::Compression,
            LabTest::Tension(_) => Protocol::Tension,
        }
    }

    /// The configuration of a run at `s`, sampling every `sample_every` steps.
    #[must_use]
    pub fn configured(&self, s: &Setting, sample_every: u64) -> LabTest {
        let v = self.protocol().paper_velocity() * s.velocity_factor;
        let mut t = self.clone();
        let run = match &mut t {
            LabTest::Flexure(c) => {
                c.punch_velocity = v;
                &mut c.run
            }
            LabTest::Compression(c) => {
                c.platen_velocity = v;
                &mut c.run
            }
            LabTest::Tension(c) => {
                c.grip_velocity = v;
                &mut c.run
            }
        };
        run.time_step_safety = s.time_step_safety;
        run.damping = s.damping;
        run.time_step = None;
        run.sample_every = sample_every.max(1);
        t
    }

    fn run<L, WL, P>(&self, case: &Case<L, WL, P>) -> Result<(Measurements, u64), ProtocolError>
    where
        L: ContactLaw + Clone + Serialize,
        L::State: Serialize + DeserializeOwned,
        WL: ContactLaw + Clone + Serialize,
        WL::State: Serialize + DeserializeOwned,
    {
        let (sp, law, wl) = (&case.specimen, case.law.clone(), case.wall_law.clone());
        Ok(match self {
            LabTest::Flexure(c) => {
                let r = run_flexure(sp, law, wl, c)?;
                (r.measurements, r.seating.cycles)
            }
            LabTest::Compression(c) => (run_compression(sp, law, wl, c)?.measurements, 0),
            LabTest::Tension(c) => (run_tension(sp, law, c)?.measurements, 0),
        })
    }
}

/// What one setting is run on: the specimen, its law and the law of walls (unused by tension).
#[derive(Debug, Clone)]
pub struct Case<L: ContactLaw, WL, P = ()> {
    /// The specimen.
    pub specimen: Specimen<L::State, P>,
    /// Its contact law.
    pub law: L,
    /// Law of the particle–wall contacts (platens, supports, punches).
    pub wall_law: WL,
}

/// The values swept for one knob.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KnobSweep {
    /// The knob.
    pub knob: Knob,
    /// Its values (the reference value, if listed, is skipped: the reference row stands for it).
    pub values: Vec<f64>,
}

/// A work–precision study of one protocol.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sweep {
    /// The protocol and its base configuration.
    pub test: LabTest,
    /// The converged reference setting; every sweep starts from it.
    pub reference: Setting,
    /// The knobs to sweep, one at a time.
    pub knobs: Vec<KnobSweep>,
    /// Sampling interval (steps) at safety 0.8 and the paper's velocity; each run samples every
    /// `sample_every · (0.8/safety) / velocity_factor` steps, i.e. at the same strain interval,
    /// so that the sampled peak of every run has the same resolution.
    pub sample_every: u64,
    /// Further settings run and compared with the reference (e.g. the recommended defaults
    /// together), with a label.
    pub extra: Vec<(String, Setting)>,
}

/// How thorough a standard study is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum StudyLevel {
    /// A smoke test of the machinery: coarse reference, two or three values per knob, no
    /// resolution sweep (seconds on a quick specimen).
    Smoke,
    /// The study of `docs/performance.md`: reference safety 0.4, half the paper's velocity,
    /// N_r = 8, particle scale 2 (the quick presets); every knob swept (minutes on 2 cores).
    Quick,
    /// Reference safety 0.2, a quarter of the paper's velocity, N_r = 8, particle scale 1;
    /// wider sweeps (about 20× the quick study's particle-steps).
    Full,
}

impl Sweep {
    /// The standard study of `test` at `level`: reference, knob values, sampling every 10
    /// steps at the paper's settings, and one extra run, the reference with a 0.1 % longer
    /// time step ([`NOISE_FLOOR_LABEL`]).
    #[must_use]
    pub fn standard(test: LabTest, level: StudyLevel) -> Self {
        use Knob::*;
        let (reference, knobs): (Setting, Vec<(Knob, Vec<f64>)>) = match level {
            StudyLevel::Smoke => (
                Setting {
                    time_step_safety: 0.4,
                    velocity_factor: 0.5,
                    damping: 0.1,
                    elements: 4,
                    particle_scale: 2.0,
                },
                vec![
                    (TimeStepSafety, vec![0.8]),
                    (LoadingVelocity, vec![2.0, 8.0]),
                    (Damping, vec![0.3]),
                    (FlatJointElements, vec![2.0]),
                ],
            ),
            StudyLevel::Quick => (
                Setting {
                    time_step_safety: 0.4,
                    velocity_factor: 0.5,
                    damping: 0.1,
                    elements: 8,
                    particle_scale: 2.0,
                },
                vec![
                    (TimeStepSafety, vec![0.6, 0.8, 0.95]),
                    (LoadingVelocity, vec![1.0, 2.0, 4.0, 8.0, 16.0]),
                    (Damping, vec![0.05, 0.3, 0.7]),
                    (FlatJointElements, vec![1.0, 2.0, 4.0]),
                    (Resolution, vec![1.4, 2.8]),
                ],
            ),
            StudyLevel::Full => (
                Setting {
                    time_step_safety: 0.2,
                    velocity_factor: 0.25,
                    damping: 0.1,
                    elements: 8,
                    particle_scale: 1.0,
                },
                vec![
                    (TimeStepSafety, vec![0.3, 0.5, 0.7, 0.8, 0.9, 1.0]),
                    (LoadingVelocity, vec![0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0]),
                    (Damping, vec![0.02, 0.05, 0.2, 0.3, 0.5, 0.7]),
                    (FlatJointElements, vec![1.0, 2.0, 3.0, 4.0, 6.0]),
                    (Resolution, vec![1.4, 2.0, 2.8]),
                ],
            ),
        };
        Self {
            test,
            reference,
            knobs: knobs
                .into_iter()
                .map(|(knob, values)| KnobSweep { knob, values })
                .collect(),
            sample_every: 10,
            extra: vec![(
                NOISE_FLOOR_LABEL.to_owned(),
                reference.with(TimeStepSafety, reference.time_step_safety * 1.001),
            )],
        }
    }

    fn sample_every(&self, s: &Setting) -> u64 {
        let k = self.sample_every as f64 * (0.8 / s.time_step_safety) / s.velocity_factor;
        (k.round() as u64).max(1)
    }
}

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
    pub setting: Setting,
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

/// The rows of one study, the reference first, with the machine load around it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepReport {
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

/// Label of the extra run of [`Sweep::standard`] that repeats the reference with the time step
/// 0.1 % longer: its difference from the reference is the trajectory sensitivity of the
/// specimen (bond breakage amplifies any perturbation), the floor below which a knob's error is
/// not resolved.
pub const NOISE_FLOOR_LABEL: &str = "noise_floor";

impl SweepReport {
    /// The headline error of the [`NOISE_FLOOR_LABEL`] run, if there is one.
    #[must_use]
    pub fn noise_floor(&self) -> Option<f64> {
        self.rows
            .iter()
            .find(|r| r.label == NOISE_FLOOR_LABEL)?
            .headline_error()
    }
}

/// |x/reference − 1|; `None` when either is missing or the reference is zero.
#[must_use]
pub fn relative_error(x: Option<f64>, reference: Option<f64>) -> Option<f64> {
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

/// Runs the study `sweep`: the reference, then every knob value, then the extra settings.
/// `factory(setting)` gives the specimen and laws for a setting; it is called once per distinct
/// (particle scale, N_r) pair and the case is reused. `observe` sees every row as it is made
/// (progress printing). Runs are sequential; parallelism is `run.threads` of the base config.
pub fn run_sweep<L, WL, P, F>(
    sweep: &Sweep,
    factory: F,
    observe: impl FnMut(&SweepRow),
) -> Result<SweepReport, ProtocolError>
where
    L: ContactLaw + Clone + Serialize,
    L::State: Serialize + DeserializeOwned,
    WL: ContactLaw + Clone + Serialize,
    WL::State: Serialize + DeserializeOwned,
    F: FnMut(&Setting) -> Result<Case<L, WL, P>, ProtocolError>,
{
    let mut plan = vec![(None, "reference".to_owned(), 0.0, sweep.reference)];
    for ks in &sweep.knobs {
        for &v in &ks.values {
            let s = sweep.reference.with(ks.knob, v);
            if s != sweep.reference {
                plan.push((Some(ks.knob), ks.knob.name().to_owned(), v, s));
            }
        }
    }
    for (label, s) in &sweep.extra {
        plan.push((None, label.clone(), 0.0, *s));
    }
    let mut report = SweepReport {
        protocol: sweep.test.protocol(),
        rows: Vec::with_capacity(plan.len()),
        load_average: [load_average(), None],
        skipped: Vec::new(),
    };
    run_plan(sweep, &mut report, plan, factory, observe)?;
    Ok(report)
}

/// Runs further `settings` of `sweep` (labelled, no knob) and appends them to `report`, their
/// errors against its reference row (e.g. the recommended defaults together, once
/// [`recommend`] has chosen them).
pub fn extend_sweep<L, WL, P, F>(
    sweep: &Sweep,
    report: &mut SweepReport,
    settings: &[(String, Setting)],
    factory: F,
    observe: impl FnMut(&SweepRow),
) -> Result<(), ProtocolError>
where
    L: ContactLaw + Clone + Serialize,
    L::State: Serialize + DeserializeOwned,
    WL: ContactLaw + Clone + Serialize,
    WL::State: Serialize + DeserializeOwned,
    F: FnMut(&Setting) -> Result<Case<L, WL, P>, ProtocolError>,
{
    let plan = settings
        .iter()
        .map(|(l, s)| (None, l.clone(), 0.0, *s))
        .collect();
    run_plan(sweep, report, plan, factory, observe)
}

type Plan = Vec<(Option<Knob>, String, f64, Setting)>;
type CaseKey = (u64, usize);

fn run_plan<L, WL, P, F>(
    sweep: &Sweep,
    report: &mut SweepReport,
    plan: Plan,
    mut factory: F,
    mut observe: impl FnMut(&SweepRow),
) -> Result<(), ProtocolError>
where
    L: ContactLaw + Clone + Serialize,
    L::State: Serialize + DeserializeOwned,
    WL: ContactLaw + Clone + Serialize,
    WL::State: Serialize + DeserializeOwned,
    F: FnMut(&Setting) -> Result<Case<L, WL, P>, ProtocolError>,
{
    // one case per (particle scale bits, N_r)
    let mut cases: Vec<(CaseKey, Case<L, WL, P>)> = Vec::new();
    for (knob, label, value, s) in plan {
        s.validate()?;
        let key = (s.particle_scale.to_bits(), s.elements);
        let at = match cases.iter().position(|(k, _)| *k == key) {
            Some(i) => i,
            None => match factory(&s) {
                Ok(case) => {
                    cases.push((key, case));
                    cases.len() - 1
                }
                Err(ProtocolError::InvalidSpecimen { message }) if !report.rows.is_empty() => {
                    report.skipped.push((label, value, message));
                    continue;
                }
                Err(e) => return Err(e),
            },
        };
        let case = &cases[at].1;
        let test = sweep.test.configured(&s, sweep.sample_every(&s));
        let t0 = Instant::now();
        let (m, seat_steps) = test.run(case)?;
        let wall_time = t0.elapsed().as_secs_f64();
        let particles = case.specimen.particles.len();
        let particle_steps = particles as f64 * (m.steps + seat_steps) as f64;
        let peak = m.peak;
        let mut row = SweepRow {
            protocol: sweep.test.protocol(),
            knob,
            label,
            value,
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
        };
        let r = report.rows.first().unwrap_or(&row);
        let errors = [
            relative_error(row.peak_stress, r.peak_stress),
            relative_error(row.peak_strain, r.peak_strain),
            relative_error(row.modulus, r.modulus),
        ];
        [
            row.peak_stress_error,
            row.peak_strain_error,
            row.modulus_error,
        ] = errors;
        observe(&row);
        report.rows.push(row);
    }
    report.load_average[1] = load_average();
    Ok(())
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
