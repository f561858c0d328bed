#![doc = include_str!("../README.md")]

mod bands;
mod job;
mod knob;
mod lab_test;
pub mod output;
pub mod quick_study;
mod recommend;
mod results;
mod specimen_edit;
mod sweep;
mod sweep_job;

pub use bands::{ErrorBand, ErrorBands, ExpectedError, NoiseFloor};
pub use job::{extend_sweep, run_job, run_sweep};
pub use knob::{Knob, KnobValues};
pub use lab_test::{Case, LabTest};
pub use output::{CSV_HEADER, write_csv, write_svg};
pub use quick_study::{
    QuickSpecimen, SpecimenCache, quick_specimen, quick_test, recommended_extras, with_recommended,
};
pub use recommend::{Recommendation, Tolerance, combine, recommend};
pub use results::{
    JobOutcome, NOISE_FLOOR_LABEL, SweepResults, SweepRow, absolute_relative_error,
    energy_balance_error, load_average,
};
pub use specimen_edit::{disordered_lattice, with_flat_joint_elements};
pub use sweep::{KnobSweep, StudyLevel, Sweep, extra_jobs};
pub use sweep_job::SweepJob;
