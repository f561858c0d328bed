//! The paper's two UHPC mixtures as data (Yang et al. 2026, Tables 2–4, §3, §4.3), and the same
//! structure for one's own mixture (JSON or TOML file).
//!
//! A preset holds the mix proportions (Table 2), the paste's micro-indentation statistics
//! (Table 3), the DEM inputs (Table 4), the experimental [`Targets`] and the paper's own
//! calibrated values and predictions ([`PaperCalibration`]), so that a report can put ours next
//! to theirs. SI units throughout: Pa, kg/m³, radians, strains as fractions.

use mesodem_core::checks::{in_closed, in_open, in_range, non_negative, positive};
use mesodem_packing::{
    DEFAULT_INSTALLATION_GAP, InstallationGap, Mixture, Paste, PhaseSpec, paper_mixture,
};
use serde::{Deserialize, Serialize};

use crate::error::{CalibrationError, Result};
use crate::strengths::Strengths;
use crate::targets::Targets;

/// Mix proportions (kg/m³; HRWR as a fraction of the binder's mass), paper Table 2.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Proportions {
    /// Cement.
    pub cement: f64,
    /// Fly ash.
    pub fly_ash: f64,
    /// Microsilica.
    pub microsilica: f64,
    /// Limestone powder.
    pub limestone: f64,
    /// Coarse aggregate.
    pub coarse_aggregate: f64,
    /// Fine aggregate.
    pub fine_aggregate: f64,
    /// Water.
    pub water: f64,
    /// High-range water reducer solids, fraction of the binder mass (1.45 % → 0.0145).
    pub hrwr: f64,
}

impl Proportions {
    /// Binder mass: cement + fly ash + microsilica + limestone (kg/m³).
    #[must_use]
    pub fn binder(&self) -> f64 {
        self.cement + self.fly_ash + self.microsilica + self.limestone
    }

    /// Water-to-binder ratio (the paper states 0.19 for its mixtures; Table 2 gives 0.145 and
    /// 0.135 with all powders counted, so "binder" there excludes part of the limestone).
    #[must_use]
    pub fn water_binder_ratio(&self) -> f64 {
        self.water / self.binder()
    }

    fn validate(&self) -> Result<()> {
        let fields = [
            ("proportions.cement", self.cement),
            ("proportions.fly_ash", self.fly_ash),
            ("proportions.microsilica", self.microsilica),
            ("proportions.limestone", self.limestone),
            ("proportions.coarse_aggregate", self.coarse_aggregate),
            ("proportions.fine_aggregate", self.fine_aggregate),
            ("proportions.water", self.water),
            ("proportions.hrwr", self.hrwr),
        ];
        for (field, value) in fields {
            non_negative(field, value)?;
        }
        positive("proportions.binder", self.binder())?;
        Ok(())
    }
}

/// Micro-indentation statistics of the paste, paper Table 3 (mean ± sample standard deviation
/// over the accepted indents of a 10 × 10 grid).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IndentationStatistics {
    /// Mean indentation modulus M (Pa).
    pub modulus_mean: f64,
    /// Standard deviation of M (Pa).
    pub modulus_std: f64,
    /// Mean hardness H (Pa).
    pub hardness_mean: f64,
    /// Standard deviation of H (Pa).
    pub hardness_std: f64,
    /// Indents in the grid (100).
    pub indents: usize,
    /// Fraction discarded by quality control (about 0.05).
    pub discarded_fraction: f64,
}

impl IndentationStatistics {
    fn validate(&self) -> Result<()> {
        positive("indentation.modulus_mean", self.modulus_mean)?;
        positive("indentation.hardness_mean", self.hardness_mean)?;
        for (field, v) in [
            ("indentation.modulus_std", self.modulus_std),
            ("indentation.hardness_std", self.hardness_std),
        ] {
            non_negative(field, v)?;
        }
        if self.indents < 4 {
            return Err(CalibrationError::TooFewIndents {
                found: self.indents,
                required: 4,
            });
        }
        in_range(
            "indentation.discarded_fraction",
            self.discarded_fraction,
            0.0,
            0.9,
        )?;
        Ok(())
    }
}

/// DEM inputs of paper Table 4 (the strengths come from the calibration).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DemInputs {
    /// Paste density (kg/m³; 2100).
    pub paste_density: f64,
    /// Paste Young's modulus (Pa; 35 / 32 GPa).
    pub paste_modulus: f64,
    /// Paste Poisson ratio (0.20).
    pub paste_poisson: f64,
    /// Aggregate density (kg/m³; 2700).
    pub aggregate_density: f64,
    /// Aggregate Young's modulus (Pa; 70 GPa).
    pub aggregate_modulus: f64,
    /// Aggregate Poisson ratio (0.17).
    pub aggregate_poisson: f64,
    /// Aggregate volume fraction of the solid (0.35).
    pub aggregate_fraction: f64,
    /// Residual friction coefficient μ of unbonded elements (0).
    pub friction: f64,
    /// Local damping coefficient during loading (0.1).
    pub damping: f64,
    /// Installation gap g_i of the flat joints (PFC `fjm_igap`; not stated by the paper;
    /// default 0.2 of the paste's number-median diameter, [`DEFAULT_INSTALLATION_GAP`]).
    #[serde(default)]
    pub installation_gap: InstallationGap,
    /// Elements N_r along each flat joint (not stated by the paper; `None`: PFC2D's default of
    /// 2, which the genesis installs). Written to a file only when set.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub elements: Option<usize>,
    /// Interface (ITZ) strength factor β of the paste–aggregate joints: their σ_t and c are
    /// β times the run's (`mesodem_contact::FlatJointParams::interface_strength_factor`).
    /// The paper gives every phase pair the same strengths: 1, the default, written to a
    /// file only when it differs (so files and hashes of earlier runs are unchanged).
    #[serde(
        default = "mesodem_core::unit_factor::one",
        skip_serializing_if = "mesodem_core::unit_factor::is_one"
    )]
    pub interface_strength_factor: f64,
}

impl DemInputs {
    fn validate(&self) -> Result<()> {
        self.installation_gap.validate()?;
        positive("dem.paste_density", self.paste_density)?;
        positive("dem.paste_modulus", self.paste_modulus)?;
        positive("dem.aggregate_density", self.aggregate_density)?;
        positive("dem.aggregate_modulus", self.aggregate_modulus)?;
        in_open("dem.paste_poisson", self.paste_poisson, -1.0, 0.5)?;
        in_open("dem.aggregate_poisson", self.aggregate_poisson, -1.0, 0.5)?;
        in_open("dem.aggregate_fraction", self.aggregate_fraction, 0.0, 1.0)?;
        non_negative("dem.friction", self.friction)?;
        in_range("dem.damping", self.damping, 0.0, 1.0)?;
        if let Some(n) = self.elements {
            let limit = mesodem_contact::MAX_ELEMENTS;
            in_closed("dem.elements", n as f64, 1.0, limit as f64)?;
        }
        positive(
            "dem.interface_strength_factor",
            self.interface_strength_factor,
        )?;
        Ok(())
    }
}

/// The paper's own calibration and predictions (PFC2D 6.0), for comparison only.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperCalibration {
    /// The calibrated bond strengths: σ_t matching the flexural strength (15 / 16.5 MPa), c
    /// chosen from compression (180 / 170 MPa) and that pair's φ (11.35° / 24.39°). Flattened:
    /// a preset file keeps its keys `tensile_strength`, `cohesion`, `friction_angle` (Pa, rad).
    #[serde(flatten)]
    pub strengths: Strengths,
    /// Cohesion range of the indentation inversion (Pa; 100–200 MPa).
    pub cohesion_range: [f64; 2],
    /// Friction-angle range of the inversion (rad; 10–20° / 23–27°).
    pub friction_angle_range: [f64; 2],
    /// Predicted direct-tension strength (Pa; 8.56 / 9.19 MPa).
    pub tensile_prediction: f64,
    /// Strain at that peak (fraction; 0.0186 % / 0.0199 %).
    pub tensile_prediction_strain: f64,
}

/// One mixture: proportions, indentation statistics, DEM inputs, targets, the paper's values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MixturePreset {
    /// Name used in reports and file names (`M20L30`).
    pub name: String,
    /// Which of the paper's gradings (aggregate sieve curves and numerical paste) the packing
    /// uses; the phase properties come from [`DemInputs`].
    pub grading: Paste,
    /// Mix proportions (Table 2).
    pub proportions: Proportions,
    /// Paste micro-indentation statistics (Table 3).
    pub indentation: IndentationStatistics,
    /// DEM inputs (Table 4).
    pub dem: DemInputs,
    /// Experimental targets.
    pub targets: Targets,
    /// The paper's calibration, when the mixture is one of the paper's (`None` otherwise).
    pub paper: Option<PaperCalibration>,
}

fn deg(x: f64) -> f64 {
    x.to_radians()
}

const TABLE4_AGGREGATE: (f64, f64, f64) = (2700.0, 70e9, 0.17);

impl MixturePreset {
    /// M20L30: 20 % microsilica + 30 % limestone (Tables 2–4; experiments §3.1; paper
    /// calibration §4.3.2–4.3.4).
    #[must_use]
    pub fn m20l30() -> Self {
        Self {
            name: "M20L30".into(),
            grading: Paste::M20L30,
            proportions: Proportions {
                cement: 784.0,
                fly_ash: 0.0,
                microsilica: 157.0,
                limestone: 235.0,
                coarse_aggregate: 493.0,
                fine_aggregate: 330.0,
                water: 171.0,
                hrwr: 0.0145,
            },
            indentation: IndentationStatistics {
                modulus_mean: 35.15e9,
                modulus_std: 0.915e9,
                hardness_mean: 0.655e9,
                hardness_std: 0.027e9,
                indents: 100,
                discarded_fraction: 0.05,
            },
            dem: Self::table4(35e9),
            targets: Targets::paper(8e6, 140e6, 43.10e9),
            paper: Some(PaperCalibration {
                strengths: Strengths {
                    tensile_strength: 15e6,
                    cohesion: 180e6,
                    friction_angle: deg(11.35),
                },
                cohesion_range: [100e6, 200e6],
                friction_angle_range: [deg(10.0), deg(20.0)],
                tensile_prediction: 8.56e6,
                tensile_prediction_strain: 0.0186e-2,
            }),
        }
    }

    /// F17.5M7.5L5: 17.5 % fly ash + 7.5 % silica fume + 5 % limestone.
    #[must_use]
    pub fn f17_5m7_5l5() -> Self {
        Self {
            name: "F17.5M7.5L5".into(),
            grading: Paste::F17_5M7_5L5,
            proportions: Proportions {
                cement: 946.0,
                fly_ash: 166.0,
                microsilica: 71.0,
                limestone: 47.0,
                coarse_aggregate: 516.0,
                fine_aggregate: 344.0,
                water: 166.0,
                hrwr: 0.0125,
            },
            indentation: IndentationStatistics {
                modulus_mean: 32.33e9,
                modulus_std: 1.504e9,
                hardness_mean: 0.865e9,
                hardness_std: 0.106e9,
                indents: 100,
                discarded_fraction: 0.05,
            },
            dem: Self::table4(32e9),
            targets: Targets::paper(10e6, 155e6, 47.53e9),
            paper: Some(PaperCalibration {
                strengths: Strengths {
                    tensile_strength: 16.5e6,
                    cohesion: 170e6,
                    friction_angle: deg(24.39),
                },
                cohesion_range: [100e6, 200e6],
                friction_angle_range: [deg(23.0), deg(27.0)],
                tensile_prediction: 9.19e6,
                tensile_prediction_strain: 0.0199e-2,
            }),
        }
    }

    /// Both of the paper's mixtures, M20L30 first.
    #[must_use]
    pub fn paper_mixtures() -> Vec<Self> {
        vec![Self::m20l30(), Self::f17_5m7_5l5()]
    }

    fn table4(paste_modulus: f64) -> DemInputs {
        let (aggregate_density, aggregate_modulus, aggregate_poisson) = TABLE4_AGGREGATE;
        DemInputs {
            paste_density: 2100.0,
            paste_modulus,
            paste_poisson: 0.20,
            aggregate_density,
            aggregate_modulus,
            aggregate_poisson,
            aggregate_fraction: 0.35,
            friction: 0.0,
            damping: 0.1,
            installation_gap: DEFAULT_INSTALLATION_GAP,
            elements: None,
            interface_strength_factor: 1.0,
        }
    }

    /// Checks every field (the targets with [`Targets::validate`]).
    pub fn validate(&self) -> Result<()> {
        if self.name.trim().is_empty() {
            return Err(CalibrationError::EmptyName { field: "name" });
        }
        self.proportions.validate()?;
        self.indentation.validate()?;
        self.dem.validate()?;
        self.targets.validate()
    }

    /// The same preset with another installation gap (a probe of the flat joints' reach),
    /// its DEM inputs validated.
    pub fn with_installation_gap(mut self, gap: InstallationGap) -> Result<Self> {
        self.dem.installation_gap = gap;
        self.dem.validate()?;
        Ok(self)
    }

    /// The same preset with another residual friction coefficient μ of unbonded elements,
    /// its DEM inputs validated.
    pub fn with_residual_friction(mut self, friction: f64) -> Result<Self> {
        self.dem.friction = friction;
        self.dem.validate()?;
        Ok(self)
    }

    /// The same preset with `elements` elements N_r along each flat joint (a probe of the
    /// joints' resolution), its DEM inputs validated.
    pub fn with_joint_elements(mut self, elements: usize) -> Result<Self> {
        self.dem.elements = Some(elements);
        self.dem.validate()?;
        Ok(self)
    }

    /// The same preset with interface (ITZ) strength factor `factor` on the paste–aggregate
    /// joints of its DEM runs (a probe of the paper's equal strengths for every phase pair),
    /// its DEM inputs validated.
    pub fn with_interface_strength(mut self, factor: f64) -> Result<Self> {
        self.dem.interface_strength_factor = factor;
        self.dem.validate()?;
        Ok(self)
    }

    /// A file-system-safe form of the name (`F17.5M7.5L5` → `F17_5M7_5L5`).
    #[must_use]
    pub fn slug(&self) -> String {
        self.name
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
            .collect()
    }

    /// The paper's calibrated strengths of this mixture, for a run at them (`stage` names it
    /// in the error): [`CalibrationError::MissingInput`] when it is not one of the paper's.
    pub fn paper_strengths(&self, stage: &'static str) -> Result<Strengths> {
        let paper = self.paper.ok_or(CalibrationError::MissingInput {
            stage,
            what: "one of the paper's mixtures (its calibrated strengths)",
        })?;
        Ok(paper.strengths)
    }

    /// The two-phase packing mixture: the gradings of [`Self::grading`] with the paste of
    /// volume median `paste_median` (m), phase properties and fractions from [`DemInputs`].
    pub fn packing_mixture(&self, paste_median: f64) -> Result<Mixture> {
        let base = paper_mixture(self.grading, paste_median)?;
        let d = &self.dem;
        let phases: Vec<PhaseSpec> = base
            .phases()
            .iter()
            .cloned()
            .map(|mut p| {
                match p.phase {
                    mesodem_core::Phase::Paste => {
                        p.volume_fraction = 1.0 - d.aggregate_fraction;
                        p.density = d.paste_density;
                        p.modulus = d.paste_modulus;
                        p.poisson = d.paste_poisson;
                    }
                    mesodem_core::Phase::Aggregate => {
                        p.volume_fraction = d.aggregate_fraction;
                        p.density = d.aggregate_density;
                        p.modulus = d.aggregate_modulus;
                        p.poisson = d.aggregate_poisson;
                    }
                }
                p
            })
            .collect();
        Ok(Mixture::new(phases)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_are_valid_and_match_the_tables() {
        for p in MixturePreset::paper_mixtures() {
            p.validate().unwrap();
            let m = p.packing_mixture(0.162e-3).unwrap();
            assert_eq!(m.phases().len(), 2);
        }
        let m = MixturePreset::m20l30();
        // names encode the replacement fractions of Table 2: 157/784 = 20 %, 235/784 = 30 %
        assert!((m.proportions.microsilica / m.proportions.cement - 0.20).abs() < 0.003);
        assert!((m.proportions.limestone / m.proportions.cement - 0.30).abs() < 0.003);
        let f = MixturePreset::f17_5m7_5l5();
        assert!((f.proportions.fly_ash / f.proportions.cement - 0.175).abs() < 0.003);
        assert_eq!(f.slug(), "F17_5M7_5L5");
        let paper = f.paper.unwrap();
        assert!((paper.strengths.friction_angle.to_degrees() - 24.39).abs() < 1e-12);
        assert!((paper.tensile_prediction_strain - 1.99e-4).abs() < 1e-18);
    }

    #[test]
    fn joint_elements_are_checked_and_absent_from_files_unless_set() {
        let m = MixturePreset::m20l30();
        for bad in [0, mesodem_contact::MAX_ELEMENTS + 1] {
            let e = m.clone().with_joint_elements(bad).unwrap_err();
            assert!(
                matches!(&e, CalibrationError::Invalid(v) if v.to_string().contains("dem.elements")),
                "{e}"
            );
        }
        let four = m.clone().with_joint_elements(4).unwrap();
        assert_eq!(four.dem.elements, Some(4));
        // the default writes no `elements` key, so files and hashes of earlier runs are unchanged
        let json = serde_json::to_string(&m).unwrap();
        assert!(!json.contains("elements"), "{json}");
        let back: MixturePreset = serde_json::from_str(&json).unwrap();
        assert_eq!(back, m);
        let json4 = serde_json::to_string(&four).unwrap();
        assert!(json4.contains("\"elements\":4"), "{json4}");
        assert_eq!(serde_json::from_str::<MixturePreset>(&json4).unwrap(), four);
    }

    /// The interface factor is checked, absent from the preset's and the rig's files at the
    /// paper's 1 (so their bytes and hashes are unchanged), and reaches the rig of the
    /// pipeline and the law of a run: β·σ_t and β·c on joints across phases.
    #[test]
    #[allow(clippy::float_cmp)] // the factors are set and read back bit for bit
    fn interface_strength_is_checked_absent_from_files_unless_set_and_reaches_the_law() {
        let m = MixturePreset::m20l30();
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = m.clone().with_interface_strength(bad).unwrap_err();
            assert!(
                matches!(&e, CalibrationError::Invalid(v) if v.name == "dem.interface_strength_factor"),
                "{e}"
            );
        }
        let json = serde_json::to_string(&m).unwrap();
        assert!(!json.contains("interface"), "{json}");
        let half = m.clone().with_interface_strength(0.5).unwrap();
        let json = serde_json::to_string(&half).unwrap();
        assert!(json.contains("\"interface_strength_factor\":0.5"), "{json}");
        assert_eq!(serde_json::from_str::<MixturePreset>(&json).unwrap(), half);

        use mesodem_packing::SpecimenScale;
        let config = crate::PipelineConfig::paper(SpecimenScale::Quick, 2026);
        let paper_rig = config.rig(&m);
        assert_eq!(paper_rig.interface_strength_factor, 1.0);
        let rig_json = serde_json::to_string(&paper_rig).unwrap();
        assert!(!rig_json.contains("interface"), "{rig_json}");
        let rig = config.rig(&half);
        assert_eq!(rig.interface_strength_factor, 0.5);
        let back: crate::RigConfigs =
            serde_json::from_str(&serde_json::to_string(&rig).unwrap()).unwrap();
        assert_eq!(back, rig);

        let base = mesodem_packing::genesis::genesis_law(
            &mesodem_packing::GenesisParams::paper(
                SpecimenScale::Quick.beam(),
                m.packing_mixture(SpecimenScale::Quick.paste_median())
                    .unwrap(),
                5,
                m.dem.installation_gap,
            )
            .unwrap(),
        )
        .unwrap();
        let s = m.paper_strengths("test").unwrap();
        let law = crate::material(&base, &s, 0.0, rig.interface_strength_factor).unwrap();
        let p = law.joint.params();
        assert_eq!(p.interface_strength_factor, 0.5);
        assert_eq!(
            p.interface_strengths(),
            (0.5 * s.tensile_strength, 0.5 * s.cohesion)
        );
        assert_eq!(p.friction_angle.to_bits(), s.friction_angle.to_bits());
        let one = crate::material(&base, &s, 0.0, 1.0).unwrap();
        assert_eq!(
            one.joint.params().interface_strengths(),
            (s.tensile_strength, s.cohesion)
        );
    }

    #[test]
    fn paper_strengths_are_the_papers_calibration_or_a_typed_error() {
        let m = MixturePreset::m20l30();
        let paper = m.paper.unwrap();
        let expected = Strengths {
            tensile_strength: 15e6,
            cohesion: 180e6,
            friction_angle: 11.35_f64.to_radians(),
        };
        assert_eq!(paper.strengths, expected);
        assert_eq!(m.paper_strengths("test").unwrap(), expected);
        let own = MixturePreset { paper: None, ..m };
        assert!(matches!(
            own.paper_strengths("test"),
            Err(CalibrationError::MissingInput { stage: "test", .. })
        ));
    }
}
