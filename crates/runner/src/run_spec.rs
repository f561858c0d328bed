//! A run description (`RunSpec`): one protocol run described by a TOML file: which test, which mixture, specimen scale and
//! seed, the bond strengths, and optionally the rig's own configuration table (the
//! `mesodem-protocols` config structs, every key optional). Format: `docs/guide.md`.
//!
//! ```toml
//! protocol = "Compression"        # Flexure | Compression | Tension | Brazilian | Biaxial
//! mixture = "M20L30"              # M20L30 | F17.5M7.5L5 | a path to a preset .json/.toml
//! scale = "Quick"                 # Quick | Standard | Paper
//! seed = 7
//!
//! [strengths]
//! tensile_strength = 15e6         # Pa
//! cohesion = 180e6                # Pa
//! friction_angle_deg = 11.35      # degrees (file surface only)
//!
//! [compression]                   # optional: CompressionConfig keys
//! post_peak_fraction = 0.7
//! ```
//!
//! `Brazilian` splits the largest disk of the prism (diameter its width, carved about its
//! centre, cut to its bonded skeleton) between platens with the supports' friction; its table
//! is `[brazilian]` (`BrazilianConfig`). `Biaxial` compresses the prism between four
//! frictionless walls, the side walls holding `confining_stress` (σ₃); its table is
//! `[biaxial]` (`BiaxialConfig`) and its curve is q = σ₁ − σ₃ against the axial strain.

use std::path::{Path, PathBuf};

use mesodem_protocols::{
    BiaxialConfig, BrazilianConfig, CompressionConfig, FlexureConfig, ProtocolConfig, TensionConfig,
};
use serde::{Deserialize, Serialize};

use crate::error::{Result, RunnerError};
use mesodem_calibration::MixturePreset;
use mesodem_calibration::RigConfigs;
use mesodem_calibration::RunOutcome;
use mesodem_calibration::ServoReading;
use mesodem_calibration::run_protocol_with_servo;
use mesodem_calibration::{Strengths, TestSpecimen, beam_specimen, prism_specimen};
use mesodem_packing::SpecimenScale;
use mesodem_protocols::Protocol;

/// Bond strengths as written in the file (angle in degrees).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FileStrengths {
    /// σ_t (Pa).
    pub tensile_strength: f64,
    /// c (Pa).
    pub cohesion: f64,
    /// φ (degrees).
    pub friction_angle_deg: f64,
}

impl FileStrengths {
    /// The strengths of the run (φ in radians).
    #[must_use]
    pub fn strengths(&self) -> Strengths {
        Strengths {
            tensile_strength: self.tensile_strength,
            cohesion: self.cohesion,
            friction_angle: self.friction_angle_deg.to_radians(),
        }
    }
}

/// The description of one run, as its TOML file gives it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// Which test.
    pub protocol: Protocol,
    /// A preset name or a preset file path (relative to the run file).
    pub mixture: String,
    /// Specimen scale.
    pub scale: SpecimenScale,
    /// Genesis seed.
    pub seed: u64,
    /// Bond strengths.
    pub strengths: FileStrengths,
    /// Flexure rig configuration (default: the paper's, scaled to the beam).
    pub flexure: Option<FlexureConfig>,
    /// Compression rig configuration.
    pub compression: Option<CompressionConfig>,
    /// Tension rig configuration.
    pub tension: Option<TensionConfig>,
    /// Brazilian rig configuration.
    pub brazilian: Option<BrazilianConfig>,
    /// Biaxial rig configuration.
    pub biaxial: Option<BiaxialConfig>,
}

/// A finished run of a [`RunSpec`].
#[derive(Debug, Clone)]
pub struct RunSpecOutcome {
    /// The specimen tested.
    pub specimen: TestSpecimen,
    /// The run.
    pub outcome: RunOutcome,
    /// The rig settings used.
    pub settings: RigConfigs,
    /// A compression run under `[compression.control.LateralStrainRate]`: the servo's
    /// set-point tracking, the energy dissipated after the peak and K/U after it
    /// ([`ServoReading`]); `None` for every other run.
    pub servo: Option<ServoReading>,
}

impl RunSpec {
    /// Parses and checks a run description (`origin` names it in errors).
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self> {
        let s: Self = toml::from_str(text).map_err(|e| RunnerError::input(origin, e))?;
        for c in [
            s.flexure.as_ref().map(ProtocolConfig::validate),
            s.compression.as_ref().map(ProtocolConfig::validate),
            s.tension.as_ref().map(ProtocolConfig::validate),
            s.brazilian.as_ref().map(ProtocolConfig::validate),
            s.biaxial.as_ref().map(ProtocolConfig::validate),
        ] {
            if let Some(Err(e)) = c {
                return Err(e.into());
            }
        }
        Ok(s)
    }

    /// Reads a run-description file.
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = crate::error::read_input(path)?;
        let mut s = Self::from_toml_str(&text, &path.display().to_string())?;
        if !matches!(s.mixture.as_str(), "M20L30" | "F17.5M7.5L5") {
            let p: PathBuf = path.parent().unwrap_or(Path::new(".")).join(&s.mixture);
            s.mixture = p.display().to_string();
        }
        Ok(s)
    }

    /// The mixture preset the description names.
    pub fn preset(&self) -> Result<MixturePreset> {
        match self.mixture.as_str() {
            "M20L30" => Ok(MixturePreset::m20l30()),
            "F17.5M7.5L5" => Ok(MixturePreset::f17_5m7_5l5()),
            path => crate::mixture_file::read_mixture(Path::new(path)),
        }
    }

    /// Generates the specimen and runs the test (with the servo's reading of a compression run
    /// under lateral-strain-rate control, [`RunSpecOutcome::servo`]).
    pub fn run(&self) -> Result<RunSpecOutcome> {
        let preset = self.preset()?;
        let mut settings = RigConfigs::paper(self.scale, preset.dem.damping, preset.dem.friction)
            .with_interface_strength(preset.dem.interface_strength_factor);
        if let Some(c) = &self.flexure {
            settings.flexure = c.clone();
        }
        if let Some(c) = &self.compression {
            settings.compression = c.clone();
        }
        if let Some(c) = &self.tension {
            settings.tension = c.clone();
        }
        if let Some(c) = &self.brazilian {
            settings.brazilian = c.clone();
        }
        if let Some(c) = &self.biaxial {
            settings.biaxial = c.clone();
        }
        // only the specimen this test uses: a beam for flexure, a prism otherwise (the
        // Brazilian disk is carved from it)
        let specimen = if self.protocol == Protocol::Flexure {
            beam_specimen(&preset, self.scale, self.seed)?
        } else {
            prism_specimen(&preset, self.scale, self.seed)?
        };
        let s = self.strengths.strengths();
        let (outcome, servo) =
            run_protocol_with_servo(self.protocol, &specimen.specimen, &s, &settings)?;
        Ok(RunSpecOutcome {
            specimen,
            outcome,
            settings,
            servo,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesodem_calibration::CalibrationError;

    #[test]
    fn the_documented_run_spec_parses_and_bad_keys_are_refused() {
        let text = "protocol = \"Compression\"\nmixture = \"M20L30\"\nscale = \"Quick\"\nseed = 7\n[strengths]\ntensile_strength = 15e6\ncohesion = 180e6\nfriction_angle_deg = 11.35\n[compression]\npost_peak_fraction = 0.7\n";
        let s = RunSpec::from_toml_str(text, "t").unwrap();
        assert_eq!(s.protocol, Protocol::Compression);
        assert!(s.compression.is_some() && s.flexure.is_none());
        assert!(matches!(
            RunSpec::from_toml_str(&text.replace("seed", "sead"), "t"),
            Err(RunnerError::Input { .. })
        ));
        // a rig value out of range is the protocol's refusal
        let refused = |text: String| {
            matches!(
                RunSpec::from_toml_str(&text, "t"),
                Err(RunnerError::Calibration(CalibrationError::Protocol(_)))
            )
        };
        assert!(refused(text.replace(
            "post_peak_fraction = 0.7",
            "post_peak_fraction = 1.7"
        )));
        let brazilian = text
            .replace("\"Compression\"", "\"Brazilian\"")
            .replace("[compression]", "[brazilian]");
        let b = RunSpec::from_toml_str(&brazilian, "t").unwrap();
        assert_eq!(b.protocol, Protocol::Brazilian);
        assert!(b.brazilian.is_some() && b.compression.is_none());
        assert!(refused(brazilian.replace("= 0.7", "= 0.0")));
        let biaxial = text
            .replace("\"Compression\"", "\"Biaxial\"")
            .replace("[compression]", "[biaxial]\nconfining_stress = 20e6");
        let b = RunSpec::from_toml_str(&biaxial, "t").unwrap();
        assert_eq!(b.protocol, Protocol::Biaxial);
        assert_eq!(b.biaxial.as_ref().map(|c| c.confining_stress), Some(20e6));
        assert!(refused(biaxial.replace("= 20e6", "= -1.0")));
    }

    #[test]
    fn the_shipped_scene_files_parse() {
        for (text, protocol) in [
            (
                include_str!("../scenes/compression_quick.toml"),
                Protocol::Compression,
            ),
            (
                include_str!("../scenes/compression_servo_quick.toml"),
                Protocol::Compression,
            ),
            (
                include_str!("../scenes/brazilian_quick.toml"),
                Protocol::Brazilian,
            ),
            (
                include_str!("../scenes/biaxial_quick.toml"),
                Protocol::Biaxial,
            ),
        ] {
            assert_eq!(
                RunSpec::from_toml_str(text, "scene").unwrap().protocol,
                protocol
            );
        }
        // the servo scene is under lateral-strain-rate control
        let servo = include_str!("../scenes/compression_servo_quick.toml");
        let servo = RunSpec::from_toml_str(servo, "scene").unwrap().compression;
        assert!(matches!(
            servo.map(|c| c.control),
            Some(mesodem_protocols::PlatenControl::LateralStrainRate(_))
        ));
    }
}
