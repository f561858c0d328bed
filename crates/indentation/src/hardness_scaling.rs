//! Hardness scaling H = h_s(c_s, α)·Π_H(α, η) of a cohesive–frictional porous solid
//! (Cariou, Ulm & Dormieux 2008; Bobko et al. 2011; paper Eqs. 11–14;
//! `docs/indentation.md §"Microporomechanics"`).
//!
//! - Solid hardness (paper Eq. 13): h_s/c_s = A(1 + Bα + Cα³ + Dα¹⁰).
//! - Π_H(α, η) = Π_1(η) + α(1 − η)Π_2(α, η) (paper Eq. 14).
//!
//! [`HardnessCoefficients::limit_analysis`] is computed by this project:
//! yield design of the Berkovich-equivalent cone (70.32°, frictionless) on a porous
//! Drucker–Prager half-space, lower and upper bounds by second-order cone programming
//! (Makrodimopoulos & Martin 2006, 2007; `mesodem-yield-design`, example `hardness_table`), fitted
//! in the form above on α ∈ [0, 0.75] (self-consistent; Mori–Tanaka [0, 0.6]), η ∈ [0.55, 1]. The
//! data files are `data/hardness_limit_analysis_scs.toml` (and `_mt` for Mori–Tanaka) with the
//! computed brackets and their meshes beside them in `*_points.csv`; the provenance string
//! (version, meshes, bounds gap, fit error) is copied into every output. See `docs/indentation.md`
//! §8. It is not the pipeline's default: on the paper's grids the inversion's optimum follows the
//! table's edge (α = 0.6, then 0.75 after the extension; c 4–12 MPa), the hardness has no finite
//! value from α = √3/2 on, and the porous frictional criterion is unconfirmed against its primary
//! source (§8.5 lists what is missing).
//!
//! The published coefficients (Bobko et al. 2011) could not be read. The default is the
//! reconstruction, [`HardnessCoefficients::reconstruction`]
//! (labelled UNCONFIRMED): A, B, C, D = 4.76438, 2.50604, 2.57705, 1.64544 (low-confidence
//! recollection); Π_1 = the linear-comparison pure-shear strength ratio, SCS
//! √(3η(2η − 1)/(2 + η)), MT η/√(1 + 2(1 − η)/3); Π_2 = S(η) = √(2η − 1) (SCS) or η (MT), a
//! placeholder. Any other table can be read from TOML or JSON
//! ([`HardnessCoefficients::from_file`]).

use crate::elastic_scaling::PorousScheme;
use crate::error::{IndentationError, Result};
use serde::{Deserialize, Serialize};
use std::ops::RangeInclusive;
use std::path::Path;

/// What any hardness scaling must provide to the inversion (the scaling of Cariou, Ulm &
/// Dormieux 2008 and Bobko et al. 2011).
pub trait HardnessScaling {
    /// Π_H(α, η) = H/h_s.
    fn pi_h(&self, alpha: f64, eta: f64) -> f64;
    /// h_s/c_s as a function of α.
    fn h_s_over_c_s(&self, alpha: f64) -> f64;
    /// The α range the scaling was calibrated on (no extrapolation beyond it).
    fn valid_alpha(&self) -> RangeInclusive<f64>;
    /// Solid percolation threshold η_0.
    fn percolation_threshold(&self) -> f64;
    /// Where the coefficients come from, copied into every output.
    fn coefficients_source(&self) -> String;
}

/// h_s/c_s = a(1 + bα + cα³ + dα¹⁰) (Bobko et al. 2011; Yang et al. 2026, Eq. 13).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SolidHardness {
    /// A.
    pub a: f64,
    /// B.
    pub b: f64,
    /// C.
    pub c: f64,
    /// D.
    pub d: f64,
}

/// Form of Π_1(η).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "form", rename_all = "snake_case")]
pub enum Pi1 {
    /// Linear-comparison pure-shear strength ratio of the scheme (DERIVED placeholder).
    LinearComparisonShear,
    /// S(η)·Σ_k a_k (1 − η)^k, with S(η) = √(2η − 1) (SCS) or η (MT); a_0 must be 1.
    Polynomial {
        /// a_k.
        coefficients: Vec<f64>,
    },
}

/// A coefficient table for one scheme and indenter; also the [`HardnessScaling`] it defines.
///
/// Π_H(α, η) = Π_1(η) + α(1 − η)Π_2(α, η) (Cariou, Ulm & Dormieux 2008; Yang et al. 2026,
/// Eq. 14) with Π_2(α, η) = S(η)·Σ_i Σ_j p2\[i\]\[j\] α^i (1 − η)^j.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HardnessCoefficients {
    /// Porous scheme (fixes η_0 and S(η)).
    pub scheme: PorousScheme,
    /// Indenter the fits are for.
    pub indenter: String,
    /// Provenance, copied into every output.
    pub source: String,
    /// True only for values read in a published source.
    pub confirmed: bool,
    /// Solid hardness coefficients.
    pub h_s: SolidHardness,
    /// Π_1.
    pub pi_1: Pi1,
    /// Π_2 coefficient matrix p2\[i\]\[j\] (α^i (1 − η)^j).
    pub pi_2: Vec<Vec<f64>>,
    /// Largest α the fits may be used at (default 0.9, CHOSEN; the validity range
    /// of the published fits, Bobko et al. 2011, is UNCONFIRMED).
    pub alpha_max: f64,
}

impl HardnessCoefficients {
    /// The table computed by mesodem limit analysis for the Berkovich-equivalent cone (module
    /// doc), selectable in every pipeline stage (not yet the default). Parsed from the data file
    /// compiled in.
    pub fn limit_analysis(scheme: PorousScheme) -> Self {
        let text = match scheme {
            PorousScheme::SelfConsistent => {
                include_str!("../data/hardness_limit_analysis_scs.toml")
            }
            PorousScheme::MoriTanaka => include_str!("../data/hardness_limit_analysis_mt.toml"),
        };
        Self::from_toml_str(text).expect("the shipped limit-analysis table parses (tested)")
    }

    /// mesodem's reconstruction (UNCONFIRMED) of the Bobko et al. (2011) fits for a
    /// Berkovich tip (module doc): the default of the pipeline stages.
    pub fn reconstruction(scheme: PorousScheme) -> Self {
        Self {
            scheme,
            indenter: "Berkovich (equivalent cone 70.3 deg)".into(),
            source: "reconstruction (UNCONFIRMED), see docs/indentation.md: h_s/c_s constants \
                     recalled, Pi_1 = linear-comparison shear ratio, Pi_2 = placeholder"
                .into(),
            confirmed: false,
            h_s: SolidHardness {
                a: 4.76438,
                b: 2.50604,
                c: 2.57705,
                d: 1.64544,
            },
            pi_1: Pi1::LinearComparisonShear,
            pi_2: vec![vec![1.0]],
            alpha_max: 0.9,
        }
    }

    /// Parses and validates a TOML table (same fields as the struct).
    pub fn from_toml_str(s: &str) -> Result<Self> {
        let c: Self = toml::from_str(s).map_err(|e| IndentationError::CoefficientTable {
            message: e.to_string(),
        })?;
        c.validate()?;
        Ok(c)
    }

    /// Parses and validates a JSON table.
    pub fn from_json_str(s: &str) -> Result<Self> {
        let c: Self = serde_json::from_str(s).map_err(|e| IndentationError::CoefficientTable {
            message: e.to_string(),
        })?;
        c.validate()?;
        Ok(c)
    }

    /// Reads a `.toml` or `.json` file.
    pub fn from_file(path: &Path) -> Result<Self> {
        let s = std::fs::read_to_string(path).map_err(|e| IndentationError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        if path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("json"))
        {
            Self::from_json_str(&s)
        } else {
            Self::from_toml_str(&s)
        }
    }

    /// Checks A > 0, finite coefficients, 0 < α_max < √3 and Π_1(1) = 1.
    pub fn validate(&self) -> Result<()> {
        let bad = |m: String| Err(IndentationError::CoefficientTable { message: m });
        let h = self.h_s;
        if !(h.a > 0.0) || ![h.a, h.b, h.c, h.d].iter().all(|v| v.is_finite()) {
            return bad(format!(
                "h_s coefficients must be finite with A > 0, got {h:?}"
            ));
        }
        if !(self.alpha_max > 0.0 && self.alpha_max < 3f64.sqrt()) {
            return bad(format!(
                "alpha_max = {} must be in (0, sqrt 3)",
                self.alpha_max
            ));
        }
        if self.pi_2.iter().flatten().any(|v| !v.is_finite()) {
            return bad("pi_2 coefficients must be finite".into());
        }
        if let Pi1::Polynomial { coefficients } = &self.pi_1
            && (coefficients.iter().any(|v| !v.is_finite())
                || coefficients
                    .first()
                    .is_none_or(|a0| (a0 - 1.0).abs() > 1e-9))
        {
            return bad(
                "pi_1 polynomial needs finite coefficients and a_0 = 1 (Pi_1(1) = 1)".into(),
            );
        }
        Ok(())
    }

    fn s(&self, eta: f64) -> f64 {
        match self.scheme {
            PorousScheme::SelfConsistent => (2.0 * eta - 1.0).max(0.0).sqrt(),
            PorousScheme::MoriTanaka => eta.max(0.0),
        }
    }

    /// Π_1(η).
    pub fn pi_1(&self, eta: f64) -> f64 {
        if eta <= self.scheme.percolation_threshold() {
            return 0.0;
        }
        match &self.pi_1 {
            Pi1::LinearComparisonShear => match self.scheme {
                PorousScheme::SelfConsistent => {
                    (3.0 * eta * (2.0 * eta - 1.0) / (2.0 + eta)).sqrt()
                }
                PorousScheme::MoriTanaka => eta / (1.0 + 2.0 * (1.0 - eta) / 3.0).sqrt(),
            },
            Pi1::Polynomial { coefficients } => {
                let phi = 1.0 - eta;
                self.s(eta) * coefficients.iter().rev().fold(0.0, |acc, a| acc * phi + a)
            }
        }
    }

    /// Π_2(α, η).
    pub fn pi_2(&self, alpha: f64, eta: f64) -> f64 {
        if eta <= self.scheme.percolation_threshold() {
            return 0.0;
        }
        let phi = 1.0 - eta;
        let poly: f64 = self.pi_2.iter().rev().fold(0.0, |acc, row| {
            acc * alpha + row.iter().rev().fold(0.0, |a, c| a * phi + c)
        });
        self.s(eta) * poly
    }
}

impl HardnessScaling for HardnessCoefficients {
    fn pi_h(&self, alpha: f64, eta: f64) -> f64 {
        self.pi_1(eta) + alpha * (1.0 - eta) * self.pi_2(alpha, eta)
    }
    fn h_s_over_c_s(&self, alpha: f64) -> f64 {
        let h = self.h_s;
        h.a * (1.0 + h.b * alpha + h.c * alpha.powi(3) + h.d * alpha.powi(10))
    }
    fn valid_alpha(&self) -> RangeInclusive<f64> {
        0.0..=self.alpha_max
    }
    fn percolation_threshold(&self) -> f64 {
        self.scheme.percolation_threshold()
    }
    fn coefficients_source(&self) -> String {
        self.source.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Definitional constraints (Cariou, Ulm & Dormieux 2008; `docs/indentation.md §"Hardness
    /// scaling constraints"`): Π_H(α, 1) = 1,
    /// Π_H = 0 at η ≤ 1/2 (SCS), Π_1 ∝ √(2η − 1) near 1/2, monotone in η, Π_2 ≥ 0.
    #[test]
    fn reconstruction_satisfies_the_constraints() {
        for scheme in [PorousScheme::SelfConsistent, PorousScheme::MoriTanaka] {
            let c = HardnessCoefficients::reconstruction(scheme);
            for a in [0.0, 0.3, 0.9] {
                assert!((c.pi_h(a, 1.0) - 1.0).abs() < 1e-15);
                let mut last = 0.0;
                for k in 1..=100 {
                    let eta = f64::from(k) / 100.0;
                    let p = c.pi_h(a, eta);
                    assert!(p >= last && c.pi_2(a, eta) >= 0.0);
                    last = p;
                }
            }
        }
        let c = HardnessCoefficients::reconstruction(PorousScheme::SelfConsistent);
        assert!(c.pi_h(0.5, 0.5).abs() < 1e-15);
        let (e1, e2) = (0.5 + 1e-6, 0.5 + 4e-6);
        assert!((c.pi_1(e2) / c.pi_1(e1) - 2.0).abs() < 1e-5);
    }

    #[test]
    fn table_round_trips_through_toml_and_json() {
        let c = HardnessCoefficients::reconstruction(PorousScheme::SelfConsistent);
        let t = toml::to_string(&c).unwrap();
        assert_eq!(HardnessCoefficients::from_toml_str(&t).unwrap(), c);
        let j = serde_json::to_string(&c).unwrap();
        assert_eq!(HardnessCoefficients::from_json_str(&j).unwrap(), c);
        let bad = t.replace("alpha_max = 0.9", "alpha_max = 2.5");
        assert!(matches!(
            HardnessCoefficients::from_toml_str(&bad),
            Err(IndentationError::CoefficientTable { .. })
        ));
        assert!(matches!(
            HardnessCoefficients::from_toml_str("nonsense ="),
            Err(IndentationError::CoefficientTable { .. })
        ));
    }
}

#[cfg(test)]
mod limit_analysis_tests {
    use super::*;

    /// Fit error stated in the Mori–Tanaka table's provenance (0.96 %).
    const MT_STATED_FIT_ERROR: f64 = 0.0096;

    /// The computed brackets shipped beside the table: (α, η, lower, upper) of H/c_s.
    fn points(scheme: PorousScheme) -> Vec<[f64; 4]> {
        let text = match scheme {
            PorousScheme::SelfConsistent => {
                include_str!("../data/hardness_limit_analysis_scs_points.csv")
            }
            PorousScheme::MoriTanaka => {
                include_str!("../data/hardness_limit_analysis_mt_points.csv")
            }
        };
        text.lines()
            .skip(1)
            .map(|l| {
                let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
                [v[0], v[1], v[2], v[3]]
            })
            .collect()
    }

    /// The computed table says so, satisfies the definitional constraints
    /// (Π_H(α, 1) = 1, Π_H(α, η_0) = 0, monotone in η and α on the fitted range) and fits the
    /// computed bracket midpoints to the error its provenance states (SCS 6.55 %, MT 0.96 %).
    #[test]
    fn shipped_limit_analysis_table_fits_its_points() {
        for (scheme, stated) in [
            (PorousScheme::SelfConsistent, 0.0655),
            (PorousScheme::MoriTanaka, MT_STATED_FIT_ERROR),
        ] {
            let c = HardnessCoefficients::limit_analysis(scheme);
            assert!(c.source.starts_with("computed by mesodem limit analysis"));
            assert!(!c.source.contains("UNCONFIRMED"));
            let pts = points(scheme);
            let a_top = pts.iter().map(|p| p[0]).fold(0.0, f64::max);
            assert!(
                (c.alpha_max - a_top).abs() < 1e-12,
                "alpha_max = the top row"
            );
            let mut worst: f64 = 0.0;
            for [a, e, lo, hi] in pts {
                let fit = c.h_s_over_c_s(a) * c.pi_h(a, e);
                worst = worst.max((fit / (0.5 * (lo + hi)) - 1.0).abs());
                assert!(lo <= hi);
            }
            assert!(worst <= stated + 5e-4, "{scheme:?}: {worst}");
            for k in 0..=(c.alpha_max / 0.05).round() as i32 {
                let a = 0.05 * f64::from(k);
                assert!((c.pi_h(a, 1.0) - 1.0).abs() < 1e-12);
                let mut last = 0.0;
                for j in 0..=100 {
                    let eta = 0.5 + 0.005 * f64::from(j);
                    let p = c.pi_h(a, eta);
                    assert!(
                        p >= last - 1e-12,
                        "{scheme:?} alpha {a} eta {eta}: {p} < {last}"
                    );
                    last = p;
                }
                if k > 0 {
                    let b = a - 0.05;
                    assert!(c.h_s_over_c_s(a) > c.h_s_over_c_s(b));
                    for eta in [0.6, 0.75, 0.9] {
                        assert!(
                            c.h_s_over_c_s(a) * c.pi_h(a, eta) > c.h_s_over_c_s(b) * c.pi_h(b, eta),
                            "H must grow with alpha ({scheme:?}, eta {eta}, alpha {a})"
                        );
                    }
                }
            }
        }
        let scs = HardnessCoefficients::limit_analysis(PorousScheme::SelfConsistent);
        assert!(scs.pi_h(0.3, 0.5).abs() < 1e-15);
    }
}
