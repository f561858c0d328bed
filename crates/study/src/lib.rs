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

pub use bands::{ErrorBand, ErrorBands, ExpectedError, NoiseFloor};
pub use job::{JobOutcome, SweepJob, run_job};
pub use knob::{Knob, KnobValues};
pub use lab_test::{Case, LabTest};
pub use output::{CSV_HEADER, write_csv, write_svg};
pub use quick_study::{
    QuickSpecimen, SpecimenCache, quick_specimen, quick_test, recommended_extras, with_recommended,
};
pub use recommend::{Recommendation, Tolerance, combine, recommend};
pub use results::{
    NOISE_FLOOR_LABEL, SweepResults, SweepRow, absolute_relative_error, energy_balance_error,
    load_average,
};
pub use specimen_edit::{disordered_lattice, with_flat_joint_elements};
pub use sweep::{KnobSweep, StudyLevel, Sweep, extend_sweep, extra_jobs, run_sweep};
