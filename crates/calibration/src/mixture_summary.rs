//! What one mixture's pipeline gives: its summary ([`MixtureSummary`], the JSON record of the
//! calibrated parameters, predictions, runs and timings) and the calibration with the final
//! runs' networks and cracks ([`MixtureCalibration`]).

use serde::{Deserialize, Serialize};

use crate::deformability_stage::DeformabilityCalibration;
use crate::flexural_reading::FlexuralReading;
use crate::indentation_stage::{FamilySource, IndentationStage};
use crate::lab_runs::{ServoRun, SofteningRun};
use crate::mixture_preset::MixturePreset;
use crate::rig_configs::RigConfigs;
use crate::root_finding::RootResult;
use crate::run_record::{RunOutcome, RunRecord};
use crate::specimens::{MixtureSpecimens, SpecimenScale};
use crate::stage_reuse::StageReuse;
use crate::strengths::Strengths;

/// Wall time of one stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StageTime {
    /// Stage name.
    pub stage: String,
    /// Wall time (s).
    pub seconds: f64,
}

/// The calibrated parameters and predictions of one mixture (serde; the JSON summary).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MixtureSummary {
    /// The preset (targets and the paper's values included).
    pub preset: MixturePreset,
    /// Specimen scale.
    pub scale: SpecimenScale,
    /// Seed.
    pub seed: u64,
    /// Rig settings used.
    pub protocols: RigConfigs,
    /// Particles in the beam and the prism (after the skeleton reduction) and removed from
    /// each.
    pub specimen_particles: [usize; 2],
    /// Floaters and islands removed from the beam and the prism.
    pub specimen_removed: [usize; 2],
    /// Genesis seeds of the beam and the prism, and the attempts they took (a seed whose
    /// genesis fails is replaced, see `specimens::GENESIS_ATTEMPTS`).
    pub specimen_seeds: [(u64, u32); 2],
    /// Genesis wall time of the beam and the prism (s).
    pub genesis_seconds: [f64; 2],
    /// Installation gap g_i of the beam's and the prism's joints (m).
    #[serde(default)]
    pub installation_gap: [f64; 2],
    /// Flat joints per particle of the beam and the prism (2·joints/particles).
    #[serde(default)]
    pub joints_per_particle: [f64; 2],
    /// The deformability stage, when run.
    #[serde(default)]
    pub deformability: Option<DeformabilityCalibration>,
    /// Which (c, φ) family stages (b) and (c) walked.
    #[serde(default)]
    pub family: FamilySource,
    /// The inversion's family range, `[[c_min, c_max], [φ_min, φ_max]]` (Pa, rad), kept beside
    /// the paper's when the paper's family was walked.
    #[serde(default)]
    pub inversion_family_range: Option<[[f64; 2]; 2]>,
    /// Stage (a).
    pub indentation: IndentationStage,
    /// Grid runs (pair-major, σ_t-minor).
    pub flexure_grid: Vec<RunRecord>,
    /// Root finder of stage (b).
    pub flexure_root: RootResult,
    /// Runs of stage (b)'s root finder.
    pub flexure_runs: Vec<RunRecord>,
    /// Runs of stage (c).
    pub compression_runs: Vec<RunRecord>,
    /// Root finder of stage (c), when the family bracketed the target.
    pub compression_root: Option<RootResult>,
    /// Whether the family bracketed the compressive target.
    pub compression_bracketed: bool,
    /// The calibrated strengths.
    pub calibrated: Strengths,
    /// Flexural strength at the calibrated σ_t (Pa), ASTM reading (total punch load).
    pub flexural_strength: f64,
    /// The reading the flexural target was matched under.
    #[serde(default)]
    pub flexural_reading: FlexuralReading,
    /// Flexural strength at the calibrated σ_t under `flexural_reading` (Pa): the number
    /// compared with the target.
    #[serde(default)]
    pub flexural_strength_read: f64,
    /// Compressive strength, strain at peak and secant modulus at the calibrated strengths.
    pub compression: RunRecord,
    /// The tension prediction.
    pub tension: RunRecord,
    /// Stage wall times.
    pub stage_times: Vec<StageTime>,
    /// Total wall time (s).
    pub wall_seconds: f64,
    /// The coarse pipeline of a multi-fidelity run ([`PipelineConfig::coarse`](crate::PipelineConfig::coarse)), whose
    /// solution each stage started from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coarse: Option<Box<MixtureSummary>>,
    /// The Brazilian splitting run at the calibrated strengths ([`PipelineConfig::lab_tests`](crate::PipelineConfig::lab_tests)):
    /// its peak stress is the splitting strength 2P/(πDt).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub splitting: Option<RunRecord>,
    /// Loading steps the stages took from earlier runs instead of recomputing them
    /// ([`StageStores`](crate::StageStores)): per stage, steps reused over the steps of all its runs.
    #[serde(default)]
    pub trajectory_reuse: StageReuse,
    /// The biaxial runs at the calibrated strengths ([`PipelineConfig::lab_tests`](crate::PipelineConfig::lab_tests)), one per
    /// confining stress of [`LAB_CONFINING_STRESSES`]; each record's `confined` holds its
    /// strength point (σ₃, σ₁).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub confined: Vec<RunRecord>,
    /// The direct tension at the calibrated strengths continued into the softening branch
    /// down to 5 % of the peak ([`PipelineConfig::lab_tests`](crate::PipelineConfig::lab_tests),
    /// [`LabRig::Softening`](crate::LabRig::Softening)), with its fracture energy
    /// G_F = ∫σ dw over the crack opening (Hillerborg, Modéer & Petersson 1976), the opening
    /// at the end, the final stress over the peak and the gauge length (SI).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub softening: Option<SofteningRun>,
    /// The compression at the calibrated strengths under the lateral-strain-rate servo into
    /// the post-peak ([`PipelineConfig::lab_tests`](crate::PipelineConfig::lab_tests),
    /// [`LabRig::ServoCompression`](crate::LabRig::ServoCompression)): whether the post-peak
    /// stop was reached, the lowest stress over the peak, the energy dissipated after the
    /// peak, the set-point error and K/U after the peak (SI).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub servo_compression: Option<ServoRun>,
}

/// The confining stresses of the lab tests' biaxial series (Pa; issue 28: 0, 10, 20, 40 MPa).
pub const LAB_CONFINING_STRESSES: [f64; 4] = [0.0, 10e6, 20e6, 40e6];

impl MixtureSummary {
    /// DEM runs of stages (b), (c) and (d): the flexure grid and root finder, the compression
    /// runs and the tension prediction.
    #[must_use]
    pub fn runs_per_stage(&self) -> [usize; 3] {
        [
            self.flexure_grid.len() + self.flexure_runs.len(),
            self.compression_runs.len(),
            1,
        ]
    }
}

/// A mixture's pipeline result: the summary and the final runs' networks and cracks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MixtureCalibration {
    /// The serde summary.
    pub summary: MixtureSummary,
    /// The specimens (for the VTK particle files).
    pub specimens: MixtureSpecimens,
    /// The flexure run at the calibrated σ_t.
    pub flexure: RunOutcome,
    /// The compression run at the calibrated strengths.
    pub compression: RunOutcome,
    /// The tension prediction.
    pub tension: RunOutcome,
}
