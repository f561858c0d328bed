#![doc = include_str!("../README.md")]

pub mod average_stress;
pub mod beam_theory;
pub mod biaxial;
pub mod brazilian;
pub mod checkpoint;
mod checkpoint_error;
mod checkpoint_layouts;
pub mod compression;
mod compression_config;
mod compression_rig;
pub mod crack_opening;
mod decomposed_drive;
pub mod decomposed_loading;
pub mod error;
pub mod flexure;
mod flexure_config;
mod flexure_rig;
pub mod fracture_energy;
pub(crate) mod harness;
pub mod hondros;
pub mod lattice;
mod loading_loop;
mod loading_recorder;
pub mod measurements;
mod platens;
pub mod post_peak_energy;
pub mod protocol;
mod results;
mod reuse_error;
pub mod run_config;
mod samples;
mod saved_scene;
pub mod servo_control;
mod servo_gains;
mod servo_kicks;
mod servo_tracking;
mod servo_watch;
mod specimen_input;
mod stage_figures;
pub mod strain_gauge;
pub mod strength_envelope;
mod student_t;
pub mod tension;
mod tension_config;
mod tension_rig;
pub mod trajectory_store;
pub mod wall_servo;

pub use average_stress::{Region, Tensor2, average_stress, average_stress_of};
pub use beam_theory::{
    SHEAR_COEFFICIENT_RECTANGLE, flexural_strain, flexural_stress, four_point_compliance,
};
pub use biaxial::{BiaxialConfig, BiaxialResult, run_biaxial, run_biaxial_observed};
pub use brazilian::{
    BrazilianConfig, BrazilianResult, Jaws, run_brazilian, run_brazilian_observed,
};
pub use checkpoint::{
    BiaxialCheckpoint, BrazilianCheckpoint, CHECKPOINT_FORMAT, CHECKPOINT_MAGIC, Checkpoint,
    CheckpointConfig, CompressionCheckpoint, FlexureCheckpoint, FlexureStage, GaugeState,
    LoadingProgress, SavableLaw, TensionCheckpoint,
};
pub use checkpoint_error::CheckpointError;
pub use checkpoint_layouts::{CompressionSampleFormat2, SavedSample};
pub use compression::{run_compression, run_compression_observed, run_compression_reusing};
pub use compression_config::CompressionConfig;
pub use crack_opening::CrackOpening;
pub use decomposed_drive::DecomposedRun;
pub use decomposed_loading::{
    GrippedState, WalledState, run_compression_decomposed, run_flexure_decomposed,
    run_tension_decomposed,
};
pub use error::ProtocolError;
pub use flexure::{run_flexure, run_flexure_observed, run_flexure_reusing};
pub use flexure_config::{DeflectionReference, FlexureConfig, SUPPORT_FRICTION, SupportKind};
pub use fracture_energy::{FractureEnergy, integrate_stress_opening};
pub use hondros::{hondros_diameter_stress, hondros_stress};
pub use lattice::{HexLattice, hex_lattice_moduli};
pub use loading_loop::Observers;
pub use measurements::{
    BreakCounts, CurvePoint, EnergySummary, ForceSegment, Measurements, Peak, StopReason,
    force_network,
};
pub use post_peak_energy::PostPeakEnergy;
pub use protocol::Protocol;
pub use results::{CompressionResult, FlexureResult, TensionResult};
pub use reuse_error::ReuseError;
pub use run_config::{ProtocolConfig, RunConfig};
pub use samples::{
    BiaxialSample, BrazilianSample, CompressionSample, FlexureSample, TensionSample,
};
pub use servo_control::{LateralControl, PlatenControl, ServoGains};
pub use servo_tracking::{
    AroundPeak, RateError, RateWindow, ServoTracking, break_series, no_break_since,
};
pub use stage_figures::{Confinement, Seating};
pub use strain_gauge::Gauge;
pub use strength_envelope::{
    EnvelopeError, HoekBrownFit, MohrCoulombFit, fit_hoek_brown, fit_mohr_coulomb,
};
pub use tension::{run_tension, run_tension_observed, run_tension_reusing};
pub use tension_config::TensionConfig;
pub use trajectory_store::{ReuseTotals, RunReuse, StrengthFamily, TrajectoryStore};
