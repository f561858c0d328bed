#![doc = include_str!("../README.md")]
// `!(x > 0.0)` is the NaN-rejecting form of a positivity check, used on purpose throughout.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod bonded_skeleton;
pub mod compression_stage;
pub mod deformability_stage;
pub mod dem_runs;
pub mod distribution;
pub mod elastic_probe;
pub mod ensemble;
pub mod error;
pub mod flexural_reading;
pub mod flexure_stage;
pub mod forward_check;
pub mod frame_store;
pub mod grid_over_ranks;
pub mod indentation_stage;
pub mod last_particles;
pub mod mixture_preset;
pub mod multi_fidelity;
pub mod outputs;
pub mod pipeline;
pub mod plots;
pub mod preflight;
pub mod progress;
pub mod protocol_settings;
pub mod recorder;
pub mod report;
pub mod resumable;
pub mod resume;
pub mod root_finding;
pub mod run_context;
pub mod run_key;
pub mod run_record;
pub mod run_spec;
pub mod run_store;
pub mod run_watch;
pub mod specimens;
pub mod stage_reuse;
pub mod strengths;
pub mod sweep_over_ranks;
pub mod targets;
pub mod tension_stage;
pub mod vtk;
pub mod vtu;

pub use error::{CalibrationError, Result};
pub use indentation_stage::{CohesionFriction, IndentationSource, indentation_stage};
pub use mesodem_packing::SpecimenScale;
pub use mixture_preset::{
    DemInputs, IndentationStatistics, MixturePreset, PaperCalibration, Proportions,
};
pub use pipeline::{MixtureCalibration, MixtureSummary, PipelineConfig, run_mixture, run_mixtures};
pub use protocol_settings::{ProtocolSettings, TENSION_VELOCITY_FACTOR};
pub use root_finding::{Evaluation, Response, RootFinderParams, RootResult, RootStop, find_root};
pub use run_context::RunContext;
pub use run_key::RunKey;
pub use run_record::{ConfinedReading, RunOutcome, RunRecord};
pub use run_store::RunStore;
pub use run_watch::{LoadingView, RunWatch, RunWatcher, SceneView, Watching};
pub use specimens::Strengths;
pub use targets::{Targets, signed_relative_error};
