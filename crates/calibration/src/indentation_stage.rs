//! Stage (a) of the pipeline (Yang et al. 2026, §4.3.1): micro-indentation → the admissible
//! cohesion–friction family of the paste, and the few (c, φ) pairs the flexure sweep uses.
//!
//! Input: curve files (Oliver–Pharr and quality control by `mesodem-indentation`), measured
//! (M, H) pairs, or — the built-in default, because the paper's raw curves are not public — a
//! **synthetic** grid: (M, H) drawn independently from normal distributions with the means and
//! standard deviations of paper Table 3, seeded (ChaCha8), as many as the paper kept (100 minus
//! the ~5 % discarded). Every output of a synthetic source says so ([`IndentationSource::label`]).
//!
//! The inversion is `mesodem_indentation::inversion::invert` with the hardness-scaling
//! coefficient table it ships (by default mesodem's reconstruction, UNCONFIRMED;
//! the table computed by mesodem limit analysis, `HardnessCoefficients::limit_analysis`, is
//! the option `paper --hardness limit-analysis` until its friction range covers the
//! inversion's optimum, see `docs/indentation.md §"Hardness by limit analysis"`; provenance
//! copied into every output). Its
//! admissible family of Drucker–Prager (α, c_s) is converted to Mohr–Coulomb (φ, c) in the
//! inversion's [`FrictionConvention`]; the flat joint's bonded envelope τ_c = c + σ tan φ takes
//! those. The pairs for the flexure sweep are chosen to span the family's cohesion range
//! evenly (paper §4.3.2: "c values spanned the entire range").

use std::path::PathBuf;

use mesodem_core::{Interval, InvalidValue};
use mesodem_indentation::IdealBerkovich;
use mesodem_indentation::elastic_scaling::PorousScheme;
use mesodem_indentation::friction::FrictionConvention;
use mesodem_indentation::grid_analysis::{GridAnalysis, GridParams, analyse_folder};
use mesodem_indentation::grid_statistics::MeanStd;
use mesodem_indentation::hardness_scaling::HardnessCoefficients;
use mesodem_indentation::inversion::{IndentValue, InversionParams, InversionResult, invert};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

use crate::error::{CalibrationError, Result};
use crate::mixture_preset::IndentationStatistics;
use crate::strengths::FamilyMember;

/// Where the indentation data come from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum IndentationSource {
    /// SYNTHETIC: a seeded grid drawn from the preset's Table 3 statistics.
    Synthetic {
        /// RNG seed.
        seed: u64,
    },
    /// Measured (M, H) pairs (Pa).
    Pairs(Vec<IndentValue>),
    /// A folder of force–depth curve files (txt, csv, tsv, dat).
    Folder(PathBuf),
}

impl IndentationSource {
    /// `true` for the synthetic default.
    #[must_use]
    pub fn is_synthetic(&self) -> bool {
        matches!(self, Self::Synthetic { .. })
    }

    /// A label for reports, saying SYNTHETIC where it is.
    #[must_use]
    pub fn label(&self) -> String {
        match self {
            Self::Synthetic { seed } => format!(
                "SYNTHETIC grid drawn from paper Table 3 means and standard deviations (seed {seed}); not measured data"
            ),
            Self::Pairs(v) => format!("{} measured (M, H) pairs", v.len()),
            Self::Folder(p) => format!("curve files in {}", p.display()),
        }
    }
}

/// Which (c, φ) family the strength stages walk.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum FamilySource {
    /// The admissible family of this run's indentation inversion.
    #[default]
    Inversion,
    /// The paper's published ranges (Yang et al. 2026 §4.3.1: c 100–200 MPa; φ 10–20° for
    /// M20L30, 23–27° for F17.5M7.5L5), as the line [`paper_family`].
    Paper,
}

/// The paper's (c, φ) family as `members` points on the line from (c_min, φ_max) to
/// (c_max, φ_min): φ falls as c rises, as along an inversion's admissible family, and the
/// paper's chosen pairs lie on it within 0.7° (180 MPa → 12.0° against 11.35°; 170 MPa →
/// 24.2° against 24.39°). Not from an inversion: α, c_s and the objective are set to the
/// Mohr–Coulomb values' stand-ins 0, c and 0.
#[must_use]
pub fn paper_family(
    paper: &crate::mixture_preset::PaperCalibration,
    members: usize,
) -> Vec<FamilyMember> {
    let [c0, c1] = paper.cohesion_range;
    let [f0, f1] = paper.friction_angle_range;
    let n = members.max(2);
    (0..n)
        .map(|k| {
            let t = k as f64 / (n - 1) as f64;
            let cohesion = c0 + t * (c1 - c0);
            FamilyMember {
                cohesion,
                friction_angle: f1 + t * (f0 - f1),
                alpha: 0.0,
                dp_cohesion: cohesion,
                objective: 0.0,
            }
        })
        .collect()
}

/// Settings of stage (a).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IndentationStageParams {
    /// Inversion settings (friction convention, Π_M scheme, admissible tolerance…).
    pub inversion: InversionParams,
    /// Hardness-scaling coefficients (default: the shipped reconstruction, UNCONFIRMED; the
    /// computed limit-analysis table (α ≤ 0.75) puts the paper's grids on its α edge, with c
    /// 4–12 MPa, so it is not yet the default:
    /// `docs/indentation.md §"Consequence for the paper's grids"`).
    pub coefficients: HardnessCoefficients,
    /// How many (c, φ) pairs to pick for the flexure sweep (paper: 5).
    pub pairs: usize,
}

impl Default for IndentationStageParams {
    fn default() -> Self {
        Self {
            inversion: InversionParams::default(),
            coefficients: HardnessCoefficients::reconstruction(PorousScheme::SelfConsistent),
            pairs: 5,
        }
    }
}

/// Output of stage (a).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IndentationStage {
    /// Where the data came from (SYNTHETIC when it is).
    pub source: String,
    /// `true` when the data are synthetic.
    pub synthetic: bool,
    /// The (M, H) values inverted (Pa).
    pub values: Vec<IndentValue>,
    /// Indents read but not used (quality control, failed analysis); 0 for pairs.
    pub discarded: usize,
    /// Mean ± std of M over the values.
    pub modulus: Option<MeanStd>,
    /// Mean ± std of H over the values.
    pub hardness: Option<MeanStd>,
    /// The α ↔ φ convention of the (c, φ) pairs.
    pub friction_convention: FrictionConvention,
    /// The full inversion result (profile, admissible set, provenance of the coefficients).
    pub inversion: InversionResult,
    /// The admissible family as (c, φ), in increasing cohesion.
    pub family: Vec<FamilyMember>,
    /// The pairs chosen for the flexure sweep, in increasing cohesion.
    pub selected: Vec<FamilyMember>,
}

/// Draws the synthetic grid: `round(indents·(1 − discarded))` (M, H) pairs from independent
/// normals with the statistics' means and standard deviations, truncated to positive values by
/// redrawing.
pub fn synthetic_values(stats: &IndentationStatistics, seed: u64) -> Result<Vec<IndentValue>> {
    let n = ((stats.indents as f64) * (1.0 - stats.discarded_fraction)).round() as usize;
    let normal = |mean: f64, std: f64, field: &'static str| {
        Normal::new(mean, std).map_err(|_| InvalidValue {
            name: field,
            value: std,
            range: Interval::NON_NEGATIVE,
        })
    };
    let m = normal(stats.modulus_mean, stats.modulus_std, "modulus_std")?;
    let h = normal(stats.hardness_mean, stats.hardness_std, "hardness_std")?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut draw = |d: &Normal<f64>| loop {
        let v = d.sample(&mut rng);
        if v > 0.0 {
            break v;
        }
    };
    Ok((0..n)
        .map(|_| IndentValue {
            modulus: draw(&m),
            hardness: draw(&h),
        })
        .collect())
}

/// Picks `k` members spanning the family's cohesion range: for each of `k` evenly spaced
/// cohesion levels from the smallest to the largest, the member nearest to it (each member at
/// most once). `family` must be in increasing cohesion.
#[must_use]
pub fn spanning_pairs(family: &[FamilyMember], k: usize) -> Vec<FamilyMember> {
    if family.len() <= k || k == 0 {
        return family.to_vec();
    }
    let (lo, hi) = (family[0].cohesion, family[family.len() - 1].cohesion);
    let mut taken = vec![false; family.len()];
    let mut out = Vec::with_capacity(k);
    for q in 0..k {
        let level = if k == 1 {
            0.5 * (lo + hi)
        } else {
            lo + (hi - lo) * q as f64 / (k - 1) as f64
        };
        let best = (0..family.len()).filter(|&i| !taken[i]).min_by(|&a, &b| {
            (family[a].cohesion - level)
                .abs()
                .total_cmp(&(family[b].cohesion - level).abs())
        });
        if let Some(i) = best {
            taken[i] = true;
            out.push(family[i]);
        }
    }
    out.sort_by(|a, b| a.cohesion.total_cmp(&b.cohesion));
    out
}

/// Runs stage (a): reads or draws the values, inverts them, converts and picks the pairs.
pub fn invert_indentation(
    source: &IndentationSource,
    stats: &IndentationStatistics,
    params: &IndentationStageParams,
) -> Result<IndentationStage> {
    let (values, discarded) = match source {
        IndentationSource::Synthetic { seed } => (synthetic_values(stats, *seed)?, 0),
        IndentationSource::Pairs(v) => (v.clone(), 0),
        IndentationSource::Folder(dir) => {
            let analysis: GridAnalysis =
                analyse_folder(dir, &IdealBerkovich, &GridParams::default())?;
            let v = analysis.accepted_values();
            let discarded = analysis.rows.len() - v.len();
            (v, discarded)
        }
    };
    if values.len() < 4 {
        return Err(CalibrationError::TooFewIndents {
            found: values.len(),
            required: 4,
        });
    }
    let inversion = invert(&values, &params.coefficients, &params.inversion)?;
    let mut family: Vec<FamilyMember> = inversion
        .admissible
        .iter()
        .filter_map(|p| {
            let phi = p.friction_angle_deg?.to_radians();
            let c = p.mohr_coulomb_cohesion?;
            (c.is_finite()
                && c > 0.0
                && phi.is_finite()
                && (0.0..std::f64::consts::FRAC_PI_2).contains(&phi))
            .then_some(FamilyMember {
                cohesion: c,
                friction_angle: phi,
                alpha: p.alpha,
                dp_cohesion: p.cohesion,
                objective: p.objective,
            })
        })
        .collect();
    family.sort_by(|a, b| a.cohesion.total_cmp(&b.cohesion));
    if family.is_empty() {
        return Err(CalibrationError::EmptyFamily {
            reason: format!(
                "{} admissible members, none with a Mohr-Coulomb angle in the {:?} convention",
                inversion.admissible.len(),
                params.inversion.friction_convention
            ),
        });
    }
    let selected = spanning_pairs(&family, params.pairs);
    let m: Vec<f64> = values.iter().map(|v| v.modulus).collect();
    let h: Vec<f64> = values.iter().map(|v| v.hardness).collect();
    Ok(IndentationStage {
        source: source.label(),
        synthetic: source.is_synthetic(),
        modulus: MeanStd::of(&m),
        hardness: MeanStd::of(&h),
        values,
        discarded,
        friction_convention: params.inversion.friction_convention,
        inversion,
        family,
        selected,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::MixturePreset;

    #[test]
    fn synthetic_grid_follows_table_3_and_is_seeded() {
        let s = MixturePreset::m20l30().indentation;
        let a = synthetic_values(&s, 3).unwrap();
        assert_eq!(a, synthetic_values(&s, 3).unwrap());
        assert_ne!(a, synthetic_values(&s, 4).unwrap());
        assert_eq!(a.len(), 95);
        let m = MeanStd::of(&a.iter().map(|v| v.modulus).collect::<Vec<_>>()).unwrap();
        // mean within 4 standard errors of Table 3's 35.15 GPa
        assert!((m.mean - 35.15e9).abs() < 4.0 * 0.915e9 / (95f64).sqrt());
        assert!((m.std / 0.915e9 - 1.0).abs() < 0.3);
    }

    #[test]
    fn spanning_pairs_cover_the_range_evenly() {
        let fam: Vec<FamilyMember> = (0..21)
            .map(|k| FamilyMember {
                cohesion: 100e6 + 5e6 * k as f64,
                friction_angle: 0.2,
                alpha: 0.1,
                dp_cohesion: 1.0,
                objective: 0.0,
            })
            .collect();
        let s = spanning_pairs(&fam, 5);
        let c: Vec<f64> = s.iter().map(|p| p.cohesion / 1e6).collect();
        assert_eq!(c, vec![100.0, 125.0, 150.0, 175.0, 200.0]);
        assert_eq!(spanning_pairs(&fam[..3], 5).len(), 3);
    }

    #[test]
    fn synthetic_stage_gives_a_labelled_family() {
        let p = MixturePreset::m20l30();
        let src = IndentationSource::Synthetic { seed: 2026 };
        let params = IndentationStageParams {
            inversion: InversionParams {
                alpha_step: 0.05,
                ..InversionParams::default()
            },
            ..IndentationStageParams::default()
        };
        let st = invert_indentation(&src, &p.indentation, &params).unwrap();
        assert!(st.synthetic && st.source.contains("SYNTHETIC"));
        assert!(!st.family.is_empty() && !st.selected.is_empty());
        assert!(st.selected.len() <= 5);
        assert!(
            st.selected
                .windows(2)
                .all(|w| w[0].cohesion <= w[1].cohesion)
        );
        eprintln!(
            "family: {} members, c {:.1}–{:.1} MPa, phi {:.2}–{:.2} deg; {}",
            st.family.len(),
            st.family[0].cohesion / 1e6,
            st.family[st.family.len() - 1].cohesion / 1e6,
            st.family[0].friction_angle.to_degrees(),
            st.family[st.family.len() - 1].friction_angle.to_degrees(),
            st.inversion.coefficients_source
        );
        assert!(matches!(
            invert_indentation(&IndentationSource::Pairs(vec![]), &p.indentation, &params),
            Err(CalibrationError::TooFewIndents { found: 0, .. })
        ));
    }
}
