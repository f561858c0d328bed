//! Work–precision studies spread over ranks: the jobs of one or more studies
//! ([`mesodem_study::Sweep::jobs`], each a pure function of its setting and specimen) run as
//! the jobs of [`crate::distribution::distribute_to_all`], and every rank adds the outcomes to
//! the results in job order ([`SweepResults::add`]), so every rank holds the results of one
//! process (wall times aside) and can plan a next phase from them (the recommended settings).

use std::borrow::Borrow;
use std::sync::{Mutex, PoisonError};

use mesodem_protocols::{ProtocolError, SavableLaw};
use mesodem_study::{
    Case, JobOutcome, KnobValues, Sweep, SweepJob, SweepResults, SweepRow, run_job,
};

use crate::distribution::{Executor, distribute_to_all};
use crate::error::Result;

/// Runs `jobs` — (study index, job) pairs of the studies `sweeps` — over the ranks of `exec`
/// and adds their outcomes to `results` (one per study) in job order, on every rank.
/// `case(study, setting)` gives the specimen and laws of a setting (called on the rank that
/// runs the job); `observe` sees each row this rank made, before its errors are known. A
/// rank runs its jobs one at a time (a lock around each; each run keeps its own
/// `run.threads`), since their wall times are the study's cost. The collectives stay on the
/// calling thread (MPI is initialised `MPI_THREAD_FUNNELED`).
pub fn run_sweep_jobs<L, WL, P, C>(
    exec: &dyn Executor,
    sweeps: &[&Sweep],
    jobs: &[(usize, SweepJob)],
    case: impl Fn(usize, &KnobValues) -> std::result::Result<C, ProtocolError> + Sync,
    observe: impl Fn(&SweepRow) + Sync,
    results: &mut [SweepResults],
) -> Result<()>
where
    L: SavableLaw + Clone,
    WL: SavableLaw + Clone,
    C: Borrow<Case<L, WL, P>>,
{
    let labels: Vec<String> = jobs
        .iter()
        .map(|(i, j)| format!("{} {}", sweeps[*i].test.protocol().name(), j.name()))
        .collect();
    let one_at_a_time = Mutex::new(());
    let outcomes = distribute_to_all(exec, &labels, |k| {
        let _turn = one_at_a_time.lock().unwrap_or_else(PoisonError::into_inner);
        let (i, job) = &jobs[k];
        let outcome = run_job(sweeps[*i], job, |s: &KnobValues| case(*i, s))?;
        if let JobOutcome::Row(r) = &outcome {
            observe(r);
        }
        Ok(outcome)
    })?;
    for ((i, job), outcome) in jobs.iter().zip(outcomes) {
        results[*i].add(job, outcome)?;
    }
    Ok(())
}
