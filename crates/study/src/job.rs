//! Running a study's jobs: one job ([`run_job`]), a pure function of the job and its
//! specimen, and a whole study or its extra settings in this process ([`run_sweep`],
//! [`extend_sweep`]).
//!
//! A study is planned as a list of jobs ([`crate::Sweep::jobs`]); the jobs may run in any
//! order, on any thread or in any process, and the results are assembled from their outcomes
//! in job order ([`crate::SweepResults::add`]). Only the wall time (and the speed derived from
//! it) depends on where and when a job ran.

use std::borrow::Borrow;
use std::time::Instant;

use mesodem_protocols::{ProtocolError, SavableLaw};

use crate::{
    Case, JobOutcome, KnobValues, Sweep, SweepJob, SweepResults, SweepRow, energy_balance_error,
    extra_jobs, load_average,
};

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

/// Runs the study `sweep` in this process: its [`Sweep::jobs`] one after another.
/// `factory(setting)` gives the specimen and laws for a setting; it is called once per distinct
/// (particle scale, N_r) pair and the case is reused. `observe` sees every row as it is made
/// (progress printing). Parallelism is `run.threads` of the base config.
pub fn run_sweep<L, WL, P, F>(
    sweep: &Sweep,
    factory: F,
    observe: impl FnMut(&crate::SweepRow),
) -> Result<SweepResults, ProtocolError>
where
    L: SavableLaw + Clone,
    WL: SavableLaw + Clone,
    F: FnMut(&KnobValues) -> Result<Case<L, WL, P>, ProtocolError>,
{
    let mut results = SweepResults::new(sweep.test.protocol());
    run_jobs(sweep, &mut results, &sweep.jobs(), factory, observe)?;
    Ok(results)
}

/// Runs further `settings` of `sweep` (labelled, no knob) and appends them to `results`, their
/// errors against its reference row (e.g. the recommended defaults together, once
/// [`crate::recommend`] has chosen them).
pub fn extend_sweep<L, WL, P, F>(
    sweep: &Sweep,
    results: &mut SweepResults,
    settings: &[(String, KnobValues)],
    factory: F,
    observe: impl FnMut(&crate::SweepRow),
) -> Result<(), ProtocolError>
where
    L: SavableLaw + Clone,
    WL: SavableLaw + Clone,
    F: FnMut(&KnobValues) -> Result<Case<L, WL, P>, ProtocolError>,
{
    run_jobs(sweep, results, &extra_jobs(settings), factory, observe)
}

/// Key of a case: the particle scale's bits and N_r.
type CaseKey = (u64, usize);

fn run_jobs<L, WL, P, F>(
    sweep: &Sweep,
    results: &mut SweepResults,
    jobs: &[SweepJob],
    mut factory: F,
    mut observe: impl FnMut(&crate::SweepRow),
) -> Result<(), ProtocolError>
where
    L: SavableLaw + Clone,
    WL: SavableLaw + Clone,
    F: FnMut(&KnobValues) -> Result<Case<L, WL, P>, ProtocolError>,
{
    let mut cases: Vec<(CaseKey, Case<L, WL, P>)> = Vec::new();
    for job in jobs {
        // a setting is checked before its specimen is asked for (as `run_job` does)
        let s = &job.setting;
        s.validate()?;
        let key = (s.particle_scale.to_bits(), s.elements);
        let at = match cases.iter().position(|(k, _)| *k == key) {
            Some(i) => Ok(i),
            None => factory(s).map(|case| {
                cases.push((key, case));
                cases.len() - 1
            }),
        };
        let outcome = run_job(sweep, job, |_: &KnobValues| at.map(|i| &cases[i].1))?;
        let made = matches!(outcome, JobOutcome::Row(_));
        results.add(job, outcome)?;
        if made && let Some(row) = results.rows.last() {
            observe(row);
        }
    }
    results.load_average[1] = load_average();
    Ok(())
}
