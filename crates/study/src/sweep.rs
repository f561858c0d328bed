//! A work–precision study of one protocol: a converged reference run (small time-step safety
//! factor, slow loading, fine particles, many flat-joint elements), then one knob at a time
//! swept away from it, the other knobs held at the reference, then any extra settings
//! (work–precision diagrams in the manner of Hairer, Nørsett & Wanner 1993).
//!
//! The study is planned as a list of independent jobs ([`Sweep::jobs`]); [`crate::run_sweep`] runs
//! them one after another in this process, and a caller with several processes may spread
//! them ([`crate::run_job`] on each, [`crate::SweepResults::add`] in job order on one): the
//! results are the same either way.

use serde::{Deserialize, Serialize};

use crate::{Knob, KnobValues, LabTest, NOISE_FLOOR_LABEL, SweepJob};

/// The values swept for one knob.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KnobSweep {
    /// The knob.
    pub knob: Knob,
    /// Its values (the reference value, if listed, is skipped: the reference row stands for it).
    pub values: Vec<f64>,
}

impl KnobSweep {
    /// One sweep a row of `rows`, `(knob, its values)`, in the rows' order.
    #[must_use]
    pub fn table(rows: Vec<(Knob, Vec<f64>)>) -> Vec<Self> {
        rows.into_iter()
            .map(|(knob, values)| Self { knob, values })
            .collect()
    }
}

/// A work–precision study of one protocol.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sweep {
    /// The protocol and its base configuration.
    pub test: LabTest,
    /// The converged reference setting; every sweep starts from it.
    pub reference: KnobValues,
    /// The knobs to sweep, one at a time.
    pub knobs: Vec<KnobSweep>,
    /// Sampling interval (steps) at safety 0.8 and the paper's velocity; each run samples every
    /// `sample_every · (0.8/safety) / velocity_factor` steps, i.e. at the same strain interval,
    /// so that the sampled peak of every run has the same resolution.
    pub sample_every: u64,
    /// Further settings run and compared with the reference (e.g. the recommended defaults
    /// together), with a label.
    pub extra: Vec<(String, KnobValues)>,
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
        let (reference, knobs): (KnobValues, Vec<(Knob, Vec<f64>)>) = match level {
            StudyLevel::Smoke => (
                KnobValues {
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
                KnobValues {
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
                KnobValues {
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
            knobs: KnobSweep::table(knobs),
            sample_every: 10,
            extra: vec![(
                NOISE_FLOOR_LABEL.to_owned(),
                reference.with(TimeStepSafety, reference.time_step_safety * 1.001),
            )],
        }
    }

    /// The sampling interval of a run at `s` (steps): [`Self::sample_every`] scaled to the
    /// same strain interval.
    #[must_use]
    pub fn sample_every_at(&self, s: &KnobValues) -> u64 {
        let k = self.sample_every as f64 * (0.8 / s.time_step_safety) / s.velocity_factor;
        (k.round() as u64).max(1)
    }

    /// The study's runs in job order: the reference, every knob value that differs from the
    /// reference, then [`Self::extra`].
    #[must_use]
    pub fn jobs(&self) -> Vec<SweepJob> {
        let mut jobs = vec![SweepJob {
            knob: None,
            label: "reference".to_owned(),
            value: 0.0,
            setting: self.reference,
        }];
        for ks in &self.knobs {
            for &v in &ks.values {
                let s = self.reference.with(ks.knob, v);
                if s != self.reference {
                    jobs.push(SweepJob {
                        knob: Some(ks.knob),
                        label: ks.knob.name().to_owned(),
                        value: v,
                        setting: s,
                    });
                }
            }
        }
        jobs.extend(extra_jobs(&self.extra));
        jobs
    }
}

/// Jobs for labelled further settings (no knob, value 0), in the given order.
#[must_use]
pub fn extra_jobs(settings: &[(String, KnobValues)]) -> Vec<SweepJob> {
    settings
        .iter()
        .map(|(label, s)| SweepJob {
            knob: None,
            label: label.clone(),
            value: 0.0,
            setting: *s,
        })
        .collect()
}
