//! What one mixture's pipeline gives: its summary ([`MixtureSummary`], the JSON record of the
//! calibrated parameters, predictions, runs and timings) and the calibration with the final
//! runs' networks and cracks ([`MixtureCalibration`]).

use serde::{Deserialize, Serialize};

use crate::deformability_stage::DeformabilityCalibration;
use crate::flexural_reading::FlexuralReading;
use crate::indentation_stage::{FamilySource, IndentationStage};
use crate::lab_rig::LabRig;
use crate::lab_runs::{LabRunOutcomes, ServoRun, SofteningRun};
use crate::mixture_preset::MixturePreset;
use crate::rig_configs::RigConfigs;
use crate::root_finding::RootResult;
use crate::run_key::RunKey;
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

/// The DEM runs of a resumed pipeline that an earlier stretch had made, per stage: the
/// pipeline read them back from its ledger ([`crate::RunStore::finished_before`]), so its
/// stage times hold only the reading. Distinct runs, counted as [`MixtureSummary::stage_costs`]
/// counts them; the coarse pipeline's are in its own summary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct LedgerRuns {
    /// Flexure runs (grid and root finder).
    pub flexure: usize,
    /// Compression runs.
    pub compression: usize,
    /// The tension prediction (0 or 1).
    pub tension: usize,
    /// The lab tests' runs (Brazilian and biaxial).
    pub lab_tests: usize,
}

impl LedgerRuns {
    /// Runs of every stage.
    #[must_use]
    pub fn total(&self) -> usize {
        self.flexure + self.compression + self.tension + self.lab_tests
    }
}

/// One row of the report's stage table ([`MixtureSummary::stage_costs`]): what this stretch
/// of the pipeline spent on a stage, and what the stage's pieces cost when they were made.
#[derive(Debug, Clone, PartialEq)]
pub struct StageCost {
    /// Stage name (as in [`MixtureSummary::stage_times`]).
    pub stage: String,
    /// This stretch's wall time of the stage (s): near 0 for pieces read back from a ledger.
    pub seconds: f64,
    /// The wall seconds the stage's pieces recorded when they were made, summed: the genesis
    /// of the two specimens, the deformability stage, each distinct DEM run's protocol call
    /// (each run is one thread, so its wall seconds are core-seconds; runs made in parallel
    /// overlap). The same whichever stretch made each piece; `None` for a stage that records
    /// none (indentation).
    pub recorded_seconds: Option<f64>,
    /// Distinct DEM runs of the stage; `None` for a stage without DEM runs.
    pub runs: Option<usize>,
    /// Of them, taken from the ledger (made by an earlier stretch, [`LedgerRuns`]).
    pub from_ledger: usize,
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
    /// A resumed pipeline: its runs that an earlier stretch had made ([`LedgerRuns`]);
    /// `None` (and absent from the JSON) when every run was made in this stretch.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub from_ledger: Option<LedgerRuns>,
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

    /// The distinct DEM runs of each stage that makes them, as their records are kept here,
    /// each with the key it was run and stored under: flexure (grid and root finder; a grid
    /// run made again at the answer is one run), compression, tension and the lab tests (the
    /// splitting and confined runs, and the softening tension and servo compression keyed by
    /// their lab rig: they share protocol and strengths with the pipeline's own runs). The
    /// coarse pipeline's are in its summary.
    #[must_use]
    pub fn stage_runs(&self) -> [(&'static str, Vec<(RunKey, &RunRecord)>); 4] {
        fn keyed(r: &RunRecord) -> (RunKey, &RunRecord) {
            (r.key(), r)
        }
        fn lab(rig: LabRig, r: &RunRecord) -> (RunKey, &RunRecord) {
            (r.key().with_lab_rig(rig), r)
        }
        fn distinct<'r>(
            runs: impl IntoIterator<Item = (RunKey, &'r RunRecord)>,
        ) -> Vec<(RunKey, &'r RunRecord)> {
            let mut seen = std::collections::HashSet::new();
            runs.into_iter().filter(|(k, _)| seen.insert(*k)).collect()
        }
        [
            (
                "flexure",
                distinct(
                    self.flexure_grid
                        .iter()
                        .chain(&self.flexure_runs)
                        .map(keyed),
                ),
            ),
            (
                "compression",
                distinct(self.compression_runs.iter().map(keyed)),
            ),
            ("tension", distinct([keyed(&self.tension)])),
            (
                "lab tests",
                distinct(
                    self.splitting
                        .iter()
                        .chain(&self.confined)
                        .map(keyed)
                        .chain(
                            self.softening
                                .iter()
                                .map(|r| lab(LabRig::Softening, &r.record)),
                        )
                        .chain(
                            self.servo_compression
                                .iter()
                                .map(|r| lab(LabRig::ServoCompression, &r.record)),
                        ),
                ),
            ),
        ]
    }

    /// The stage table of the report: one row per entry of [`Self::stage_times`] (this
    /// stretch's laps) with what the stage's pieces recorded ([`StageCost`]). For a pipeline
    /// run in one stretch the recorded seconds are a part of the laps; for a resumed one the
    /// laps of stages read back from the ledger are near 0 and the recorded seconds are what
    /// the calibration cost.
    #[must_use]
    pub fn stage_costs(&self) -> Vec<StageCost> {
        let ledger = self.from_ledger.unwrap_or_default();
        let runs = self.stage_runs();
        self.stage_times
            .iter()
            .map(|t| {
                let (recorded_seconds, runs, from_ledger) = match t.stage.as_str() {
                    "genesis" => (Some(self.genesis_seconds.iter().sum()), None, 0),
                    "deformability" => (self.deformability.as_ref().map(|d| d.seconds), None, 0),
                    "coarse pipeline" => match &self.coarse {
                        Some(c) => {
                            let rows = c.stage_costs();
                            (
                                Some(rows.iter().filter_map(|r| r.recorded_seconds).sum()),
                                Some(rows.iter().filter_map(|r| r.runs).sum()),
                                rows.iter().map(|r| r.from_ledger).sum(),
                            )
                        }
                        None => (None, None, 0),
                    },
                    stage => match runs.iter().find(|(name, _)| *name == stage) {
                        Some((name, records)) => (
                            Some(records.iter().map(|(_, r)| r.wall_seconds).sum()),
                            Some(records.len()),
                            match *name {
                                "flexure" => ledger.flexure,
                                "compression" => ledger.compression,
                                "tension" => ledger.tension,
                                _ => ledger.lab_tests,
                            },
                        ),
                        None => (None, None, 0),
                    },
                };
                StageCost {
                    stage: t.stage.clone(),
                    seconds: t.seconds,
                    recorded_seconds,
                    runs,
                    from_ledger,
                }
            })
            .collect()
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
    /// The lab tests' runs ([`PipelineConfig::lab_tests`](crate::PipelineConfig::lab_tests)),
    /// for their VTK files; `None` without the lab tests.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lab: Option<Box<LabRunOutcomes>>,
}
