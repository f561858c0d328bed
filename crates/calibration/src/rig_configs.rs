//! The rig settings of the pipeline's DEM runs: each protocol's rig at a specimen scale, the
//! frictions of supports, platens and unbonded elements, and the work–precision study's
//! expected error of each run's numerical settings.

use mesodem_packing::SpecimenScale;
use mesodem_packing::presets::PASTE_MEDIAN;
use mesodem_protocols::{
    BiaxialConfig, BrazilianConfig, CheckpointConfig, CompressionConfig, FlexureConfig, Protocol,
    RunConfig, SupportKind, TensionConfig,
};
use mesodem_study::{ErrorBands, ExpectedError, KnobValues};
use serde::{Deserialize, Serialize};

/// The rig configurations of the pipeline: one per protocol, plus the frictions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RigConfigs {
    /// Flexure rig (lengths scaled to the beam). Its `supports`
    /// ([`mesodem_protocols::SupportKind`]) is frictional unless set: the pin-and-roller
    /// seating is a probe (`examples/forward_check.rs --pin-and-roller`), absent from the
    /// files of frictional rigs, which therefore keep their bytes.
    pub flexure: FlexureConfig,
    /// Compression rig.
    pub compression: CompressionConfig,
    /// Tension rig.
    pub tension: TensionConfig,
    /// Brazilian rig ([`Protocol::Brazilian`], not a calibration stage: a run description's
    /// `[brazilian]` table; absent from older files, which read as the default).
    #[serde(default)]
    pub brazilian: BrazilianConfig,
    /// Biaxial rig ([`Protocol::Biaxial`], not a calibration stage: a run description's
    /// `[biaxial]` table, σ₃ its `confining_stress`; absent from older files, which read as
    /// the default). Its walls are the compression platens' (friction `platen_friction`).
    #[serde(default)]
    pub biaxial: BiaxialConfig,
    /// Coulomb friction of the flexure supports and punches, and of the Brazilian platens.
    /// The paper does not give it; frictionless circular supports leave a random beam free to
    /// drift sideways, so its seating never balances (unless the beam is pinned,
    /// `flexure.supports`), and a disk between frictionless flat platens turns and slides out
    /// (default 0.5).
    pub support_friction: f64,
    /// Coulomb friction of the compression platens (paper: frictionless, 0).
    pub platen_friction: f64,
    /// Residual friction μ of unbonded elements (paper Table 4: 0).
    pub joint_friction: f64,
    /// Interface (ITZ) strength factor β of the paste–aggregate joints (σ_t, c scaled by β;
    /// `mesodem_contact::FlatJointParams::interface_strength_factor`). The paper: 1, every
    /// phase pair the same strengths; left out of files at 1, which therefore keep their
    /// bytes (these settings are read back from JSON and TOML only).
    #[serde(
        default = "mesodem_core::unit_factor::one",
        skip_serializing_if = "mesodem_core::unit_factor::is_one"
    )]
    pub interface_strength_factor: f64,
    /// Paste volume median of the specimens over the paper's
    /// (`mesodem_packing::presets::PASTE_MEDIAN`): the work–precision study's particle scale,
    /// used only to look up the expected error of each run (default 1).
    #[serde(default = "mesodem_core::unit_factor::one")]
    pub particle_scale: f64,
}

/// Grip speed of the pipeline's tension runs over the paper's 10 mm/s: the fastest of the
/// work–precision study (`docs/performance.md`, quick study of 2026-12-17) whose tensile peak
/// moves by ≤ 1 % against the reference at half the paper's rate (×4: 0.63 %; ×8: 1.1 %).
/// Compression and flexure keep the paper's rates: their rate effect is not resolved on quick
/// specimens.
pub const TENSION_VELOCITY_FACTOR: f64 = 4.0;

impl RigConfigs {
    /// The paper's rigs at `scale`, loading damping `damping` (Table 4: 0.1), seating damping
    /// 0.7, each run single-threaded; the tension grips at [`TENSION_VELOCITY_FACTOR`] × the
    /// paper's 10 mm/s (the work–precision study's loading-rate answer).
    #[must_use]
    pub fn paper(scale: SpecimenScale, damping: f64, joint_friction: f64) -> Self {
        // every rig's loading stage at `damping`, each run single-threaded
        let loading = |run: &mut RunConfig| {
            run.damping = damping;
            run.threads = 1;
        };
        let mut flexure = FlexureConfig::default().scaled(scale.beam_factor());
        flexure.seat_damping = Some(0.7);
        loading(&mut flexure.run);
        let mut compression = CompressionConfig::default();
        loading(&mut compression.run);
        let mut tension = TensionConfig::default();
        tension.grip_velocity *= TENSION_VELOCITY_FACTOR;
        loading(&mut tension.run);
        let mut brazilian = BrazilianConfig::default();
        loading(&mut brazilian.run);
        let mut biaxial = BiaxialConfig::default();
        loading(&mut biaxial.run);
        Self {
            flexure,
            compression,
            tension,
            brazilian,
            biaxial,
            support_friction: mesodem_protocols::SUPPORT_FRICTION,
            platen_friction: 0.0,
            joint_friction,
            interface_strength_factor: 1.0,
            particle_scale: scale.paste_median() / PASTE_MEDIAN,
        }
    }

    /// These settings with interface strength factor `factor` on the paste–aggregate joints
    /// (a preset's [`crate::DemInputs::interface_strength_factor`]); an invalid one is
    /// refused by the contact law when the first run is built.
    #[must_use]
    pub fn with_interface_strength(&self, factor: f64) -> Self {
        let mut s = self.clone();
        s.interface_strength_factor = factor;
        s
    }

    /// These settings with the flexure beam seated on `supports` and, where given, every
    /// support, punch and Brazilian platen at Coulomb friction `support_friction` (the
    /// pipeline's [`PipelineConfig::supports`](crate::PipelineConfig::supports) and the
    /// forward check's probes). A negative or non-finite friction is refused by the wall law
    /// when the first flexure run is built.
    #[must_use]
    pub fn with_supports(&self, supports: SupportKind, support_friction: Option<f64>) -> Self {
        let mut s = self.clone();
        s.flexure.supports = supports;
        if let Some(mu) = support_friction {
            s.support_friction = mu;
        }
        s
    }

    /// These settings with the biaxial rig's side walls holding `sigma3` (Pa): the rig of one
    /// run of a confined series ([`crate::LAB_CONFINING_STRESSES`]); an invalid one is refused
    /// by the rig's validation when the run starts.
    #[must_use]
    pub fn with_confining_stress(&self, sigma3: f64) -> Self {
        let mut s = self.clone();
        s.biaxial.confining_stress = sigma3;
        s
    }

    /// These settings with every rig's DEM run stepping on `threads` worker threads (the
    /// pipeline's rigs run single-threaded, [`Self::paper`]); results do not depend on it. A
    /// count outside [1, 1024] is refused by the run's validation when the first run starts.
    #[must_use]
    pub fn with_run_threads(&self, threads: usize) -> Self {
        let mut s = self.clone();
        for run in [
            &mut s.flexure.run,
            &mut s.compression.run,
            &mut s.tension.run,
            &mut s.brazilian.run,
            &mut s.biaxial.run,
        ] {
            run.threads = threads;
        }
        s
    }

    /// These settings with `protocol`'s loading loop checkpointed by `checkpoint` (a run
    /// store's checkpoint file, [`crate::RunStore::run`]).
    #[must_use]
    pub fn with_checkpoint(&self, protocol: Protocol, checkpoint: CheckpointConfig) -> Self {
        let mut s = self.clone();
        let run = match protocol {
            Protocol::Flexure => &mut s.flexure.run,
            Protocol::Compression => &mut s.compression.run,
            Protocol::Tension => &mut s.tension.run,
            Protocol::Brazilian => &mut s.brazilian.run,
            Protocol::Biaxial => &mut s.biaxial.run,
        };
        run.checkpoint = Some(checkpoint);
        s
    }

    /// The work–precision setting of `protocol`'s runs with flat joints of `elements` elements:
    /// time-step safety and loading damping of the rig, loading velocity over the paper's, and
    /// [`Self::particle_scale`].
    #[must_use]
    pub fn study_knob_values(&self, protocol: Protocol, elements: usize) -> KnobValues {
        let (run, velocity) = match protocol {
            Protocol::Flexure => (&self.flexure.run, self.flexure.punch_velocity),
            Protocol::Compression => (&self.compression.run, self.compression.platen_velocity),
            Protocol::Tension => (&self.tension.run, self.tension.grip_velocity),
            Protocol::Brazilian => (&self.brazilian.run, self.brazilian.platen_velocity),
            Protocol::Biaxial => (&self.biaxial.run, self.biaxial.platen_velocity),
        };
        KnobValues {
            time_step_safety: run.time_step_safety,
            velocity_factor: velocity / protocol.paper_velocity(),
            damping: run.damping,
            elements,
            particle_scale: self.particle_scale,
        }
    }

    /// The expected error of `protocol`'s runs from the work–precision study
    /// ([`ErrorBands::study`]); `None` where the study has no bands for the protocol.
    #[must_use]
    pub fn expected_error(&self, protocol: Protocol, elements: usize) -> Option<ExpectedError> {
        ErrorBands::study().expected(protocol, &self.study_knob_values(protocol, elements))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The pin-and-roller option is absent from a frictional rig's JSON (the summaries' and
    /// the ledger manifest's bytes stay those of the files before it), files without it read
    /// as frictional, and a pinned rig reads back pinned.
    #[test]
    fn the_pin_and_roller_option_leaves_frictional_rigs_files_unchanged() {
        let rigs = RigConfigs::paper(SpecimenScale::Standard, 0.1, 0.0);
        assert_eq!(rigs.flexure.supports, SupportKind::Frictional);
        let json = serde_json::to_string(&rigs).unwrap();
        assert!(!json.contains("supports"), "{json}");
        let back: RigConfigs = serde_json::from_str(&json).unwrap();
        assert_eq!(back, rigs);
        let mut pinned = rigs.clone();
        pinned.flexure.supports = SupportKind::PinAndRoller;
        pinned.support_friction = 0.0;
        let json = serde_json::to_string(&pinned).unwrap();
        assert!(json.contains("\"supports\":\"PinAndRoller\""), "{json}");
        let back: RigConfigs = serde_json::from_str(&json).unwrap();
        assert_eq!(back, pinned);
    }
}
