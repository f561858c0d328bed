#![doc = include_str!("../README.md")]
// `!(x > 0.0)` is the NaN-rejecting form of a positivity check, used on purpose throughout.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod bonded_skeleton;
mod brent_root;
mod compression_stage;
mod decomposed_runs;
mod deformability_stage;
mod dem_runs;
mod elastic_probe;
mod error;
mod flexural_reading;
mod flexure_stage;
mod forward_check;
mod indentation_stage;
mod lab_rig;
mod lab_runs;
mod last_particles;
mod mixture_preset;
mod mixture_summary;
mod multi_fidelity;
mod pipeline;
mod pipeline_config;
mod progress;
mod rig_configs;
mod root_finding;
mod run_context;
mod run_key;
mod run_ranks;
mod run_reading;
mod run_record;
mod run_store;
mod run_watch;
mod seed_ensemble;
mod servo_reading;
mod specimens;
mod stage_reuse;
mod strengths;
mod targets;
mod tension_stage;
#[cfg(feature = "test-support")]
pub mod testing;

// the pipeline and what a user starts from
pub use error::{CalibrationError, Result};
pub use mesodem_packing::SpecimenScale;
pub use mesodem_protocols::SupportKind;
pub use mixture_preset::{
    DemInputs, IndentationStatistics, MixturePreset, PaperCalibration, Proportions,
};
pub use mixture_summary::{
    LAB_CONFINING_STRESSES, LedgerRuns, MixtureCalibration, MixtureSummary, StageCost, StageTime,
};
pub use pipeline::{MixtureJob, PAPER_FAMILY_MEMBERS, PreparedMixture, run_mixture, run_mixtures};
pub use pipeline_config::PipelineConfig;
pub use progress::{NoProgress, Progress};
pub use strengths::{FamilyMember, Strengths};
pub use targets::{PAPER_FAILURE_STRAIN, Targets, concrete_poisson, signed_relative_error};

// the stages
pub use compression_stage::{
    CompressionMatch, CompressionStageParams, coarse_compression, family_at, family_parameter,
    match_cohesion,
};
pub use deformability_stage::{
    DeformabilityCalibration, DeformabilityParams, DeformabilityProbe, apply_deformability,
    calibrate_deformability, calibrate_mixture_specimens,
};
pub use elastic_probe::{ElasticProbeParams, ElasticResponse, uniaxial_response};
pub use flexural_reading::FlexuralReading;
pub use flexure_stage::{
    FlexureMatch, FlexureStageParams, PAPER_GRID, calibrate_flexure, describe, flexure_grid,
    grid_run, grid_strengths, match_tensile_strength,
};
pub use indentation_stage::{
    FamilySource, IndentationSource, IndentationStage, IndentationStageParams, invert_indentation,
    paper_family, spanning_pairs, synthetic_values,
};
pub use mesodem_indentation::elastic_scaling::PorousScheme;
pub use mesodem_indentation::hardness_scaling::HardnessCoefficients;
pub use tension_stage::predict_tension;

// the specimens and one DEM run
pub use bonded_skeleton::{SkeletonPruning, bonded_skeleton};
pub use dem_runs::{
    lean_scene, run_protocol, run_protocol_decomposed, run_protocol_reusing, run_protocol_watched,
    run_protocol_with_reading, run_protocol_with_reading_watched, run_protocol_with_servo,
};
pub use lab_rig::{LAB_SOFTENING_FRACTION, LabRig};
pub use lab_runs::{LabOutcome, LabRunOutcomes, ServoPostPeak, ServoRun, SofteningRun};
pub use last_particles::LastParticles;
pub use rig_configs::{RigConfigs, TENSION_VELOCITY_FACTOR};
pub use run_context::RunContext;
pub use run_key::RunKey;
pub use run_ranks::{InProcessRanks, RunRanks};
pub use run_reading::{RunReading, SofteningReading};
pub use run_record::{ConfinedReading, RunOutcome, RunRecord};
pub use run_store::{Deform, MakeLabRun, MakeRun, RunStore};
pub use run_watch::{LoadingView, RunWatch, RunWatcher, SceneView, Watching};
pub use servo_reading::{KineticRatios, RatioAt, ServoReading, ServoSeries};
pub use specimens::{
    GENESIS_ATTEMPTS, MixtureSpecimens, RESEED_STRIDE, TestSpecimen, beam_specimen, material,
    mixture_specimens, prism_specimen, wall_law,
};
pub use stage_reuse::{ReuseSettings, StageReuse, StageStores};

// root finding, multi-fidelity, ensembles, the forward check
pub use brent_root::find_root;
pub use forward_check::{
    Checkpoints, ForwardOptions, ForwardRow, forward_run, forward_table, mean_sd,
};
pub use multi_fidelity::{
    CoarseSolution, coarse_at, corrected_prior_root, find_root_from_coarse, reaches_target,
};
pub use root_finding::{Evaluation, Response, RootFinderParams, RootResult, RootStop, noise_band};
pub use seed_ensemble::{
    EnsembleSummary, MixtureEnsemble, QUANTITIES, Quantity, SEED_STRIDE, Statistic, genesis_seeds,
    member_config,
};
