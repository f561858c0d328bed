//! The settings of one pipeline run ([`PipelineConfig`]): the specimen scale and seed, the
//! indentation data, each stage's settings, the rig, the (c, φ) family walked, the flexural
//! reading, multi-fidelity, the lab tests and trajectory reuse.

use mesodem_protocols::SupportKind;
use serde::{Deserialize, Serialize};

use crate::compression_stage::CompressionStageParams;
use crate::deformability_stage::DeformabilityParams;
use crate::flexural_reading::FlexuralReading;
use crate::flexure_stage::FlexureStageParams;
use crate::indentation_stage::{FamilySource, IndentationSource, IndentationStageParams};
use crate::mixture_preset::MixturePreset;
use crate::rig_configs::RigConfigs;
use crate::specimens::SpecimenScale;
use crate::stage_reuse::ReuseSettings;

/// Settings of a pipeline run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PipelineConfig {
    /// Specimen size.
    pub scale: SpecimenScale,
    /// Seed of the genesis (and of the synthetic indentation grid by default).
    pub seed: u64,
    /// Indentation data; `None`: the SYNTHETIC grid from the preset's Table 3 statistics.
    pub indentation: Option<IndentationSource>,
    /// Stage (a) settings.
    pub indentation_params: IndentationStageParams,
    /// Stage (b) settings.
    pub flexure: FlexureStageParams,
    /// Stage (c) settings.
    pub compression: CompressionStageParams,
    /// Rig settings; `None`: [`RigConfigs::paper`] at `scale` with the preset's damping.
    /// [`Self::supports`] and [`Self::support_friction`] apply on top ([`Self::rig`]).
    pub protocols: Option<RigConfigs>,
    /// How the flexure beam is seated: on two frictional circles (the default, the rig the
    /// paper's calibrated σt are reproduced with) or on a pin and a roller, the lab's rig
    /// ([`SupportKind`]; `docs/validation.md`, "The flexure rig"). Not serialised at the
    /// default, so the fingerprints of earlier runs stay valid.
    #[serde(default, skip_serializing_if = "SupportKind::is_frictional")]
    pub supports: SupportKind,
    /// Coulomb friction of the flexure supports and punches (and of the Brazilian platens);
    /// `None`: the rig's ([`RigConfigs::support_friction`], 0.5). Not serialised when `None`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub support_friction: Option<f64>,
    /// Which (c, φ) family stages (b) and (c) walk: the inversion's, or the paper's published
    /// ranges (judges the DEM stages apart from the hardness scaling).
    #[serde(default)]
    pub family: FamilySource,
    /// The deformability stage (E*, κ* matched to the concrete's E and ν on the prism before
    /// any strength); `None` keeps the affine estimate of the contact moduli.
    #[serde(default = "default_deformability")]
    pub deformability: Option<DeformabilityParams>,
    /// How the flexural strength target is read from the rig's punch load (the paper's reading,
    /// one punch's force, by default; see [`FlexuralReading`]). Stage (b) matches the ASTM
    /// strength [`FlexuralReading::astm_target`] of the target.
    #[serde(default)]
    pub flexural_reading: FlexuralReading,
    /// Multi-fidelity ([`find_root_from_coarse`](crate::find_root_from_coarse)): the whole pipeline is first run at this
    /// (coarser) scale, and each DEM stage at `scale` starts from its solution. `None` (the
    /// default): every stage searches from its own bracket.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coarse: Option<SpecimenScale>,
    /// Tests beyond the paper at the calibrated strengths (issue 28): the Brazilian splitting
    /// of the largest disk of the prism ([`Protocol::Brazilian`](mesodem_protocols::Protocol::Brazilian)), reported beside the direct
    /// tension, and the confined (biaxial) compression of the prism at the confining stresses
    /// [`LAB_CONFINING_STRESSES`](crate::LAB_CONFINING_STRESSES) ([`Protocol::Biaxial`](mesodem_protocols::Protocol::Biaxial)), with its Mohr–Coulomb and
    /// Hoek–Brown envelopes in the report; the direct tension continued into the softening
    /// branch to 5 % of the peak, with its fracture energy G_F = ∫σ dw
    /// ([`LabRig::Softening`](crate::LabRig::Softening), [`MixtureSummary::softening`](crate::MixtureSummary::softening)), and the compression
    /// under the lateral-strain-rate servo into the post-peak
    /// ([`LabRig::ServoCompression`](crate::LabRig::ServoCompression), [`MixtureSummary::servo_compression`](crate::MixtureSummary::servo_compression)). Default `false`.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub lab_tests: bool,
    /// Exact trajectory reuse across the runs of a stage ([`StageStores`](crate::StageStores); default a
    /// snapshot every 2,000 loading steps, two runs kept). A run setting, not an input: it
    /// changes no result and is not serialised (nor part of a resume fingerprint).
    #[serde(skip)]
    pub trajectory_reuse: ReuseSettings,
    /// Every DEM run on a scene decomposed over ranks (`--ranks-per-run`; the ranks are the
    /// job's, [`MixtureJob::ranks`](crate::MixtureJob::ranks), which must be given exactly
    /// when this is set). Part of a resume's fingerprint: the figures of decomposed runs
    /// differ from plain runs' by rounding. The rank count is not (any count gives the same
    /// bits). Default `false`, not serialised then.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub decomposed: bool,
}

fn default_deformability() -> Option<DeformabilityParams> {
    Some(DeformabilityParams::default())
}

impl PipelineConfig {
    /// The paper's pipeline at `scale`: Brent on σ_t (the paper's 20-run grid is an option,
    /// [`crate::flexure_stage::PAPER_GRID`]) and on c, synthetic indentation, the
    /// deformability stage.
    #[must_use]
    pub fn paper(scale: SpecimenScale, seed: u64) -> Self {
        Self {
            scale,
            seed,
            indentation: None,
            indentation_params: IndentationStageParams::default(),
            flexure: FlexureStageParams::default(),
            compression: CompressionStageParams::default(),
            protocols: None,
            supports: SupportKind::Frictional,
            support_friction: None,
            family: FamilySource::Inversion,
            deformability: default_deformability(),
            flexural_reading: FlexuralReading::OnePunch,
            coarse: None,
            lab_tests: false,
            trajectory_reuse: ReuseSettings::default(),
            decomposed: false,
        }
    }

    /// The rig of `preset`'s runs: [`Self::protocols`], or [`RigConfigs::paper`] at the scale
    /// with the preset's damping and joint friction, seated as [`Self::supports`] says at
    /// [`Self::support_friction`].
    #[must_use]
    pub fn rig(&self, preset: &MixturePreset) -> RigConfigs {
        let rig = self.protocols.clone().unwrap_or_else(|| {
            RigConfigs::paper(self.scale, preset.dem.damping, preset.dem.friction)
                .with_interface_strength(preset.dem.interface_strength_factor)
        });
        rig.with_supports(self.supports, self.support_friction)
    }

    /// The configuration of the coarse pipeline of a multi-fidelity run (`None` without
    /// [`PipelineConfig::coarse`]): the same settings at the coarse scale, with that scale's
    /// rig unless the rig was given, and no lab tests.
    #[must_use]
    pub fn coarse_config(&self) -> Option<PipelineConfig> {
        self.coarse.map(|scale| PipelineConfig {
            scale,
            coarse: None,
            lab_tests: false,
            ..self.clone()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The default pipeline's JSON (the ledger manifest's "pipeline settings") has neither
    /// seating field, so the fingerprints of runs before them stay valid; a pipeline on a
    /// frictionless pin and roller gives every mixture's rig that seating and friction, keeps
    /// the rest of the paper's rig, and carries both into its coarse pipeline.
    #[test]
    fn the_seating_reaches_every_rig_and_leaves_default_files_unchanged() {
        let preset = MixturePreset::m20l30();
        let default = PipelineConfig::paper(SpecimenScale::Standard, 2026);
        let json = serde_json::to_string(&default).unwrap();
        assert!(
            !json.contains("supports") && !json.contains("support_friction"),
            "{json}"
        );
        let paper_rig = RigConfigs::paper(
            SpecimenScale::Standard,
            preset.dem.damping,
            preset.dem.friction,
        );
        assert_eq!(default.rig(&preset), paper_rig);

        let mut pinned = PipelineConfig::paper(SpecimenScale::Paper, 2026);
        pinned.supports = SupportKind::PinAndRoller;
        pinned.support_friction = Some(0.0);
        pinned.coarse = Some(SpecimenScale::Standard);
        let rig = pinned.rig(&preset);
        assert_eq!(rig.flexure.supports, SupportKind::PinAndRoller);
        assert_eq!(rig.support_friction.to_bits(), 0.0f64.to_bits());
        let mut expected = RigConfigs::paper(
            SpecimenScale::Paper,
            preset.dem.damping,
            preset.dem.friction,
        );
        expected.flexure.supports = SupportKind::PinAndRoller;
        expected.support_friction = 0.0;
        assert_eq!(rig, expected);
        let coarse = pinned.coarse_config().unwrap().rig(&preset);
        assert_eq!(coarse.flexure.supports, SupportKind::PinAndRoller);
        assert_eq!(coarse.support_friction.to_bits(), 0.0f64.to_bits());
        let standard = RigConfigs::paper(SpecimenScale::Standard, 0.1, 0.0);
        assert_eq!(
            coarse.flexure.support_inset.to_bits(),
            standard.flexure.support_inset.to_bits()
        );
        let json = serde_json::to_string(&pinned).unwrap();
        let back: PipelineConfig = serde_json::from_str(&json).unwrap();
        assert_eq!(back, pinned);
    }
}
