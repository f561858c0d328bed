//! The paper's mixtures and specimen geometries (Yang et al., Appl. Sci. 2026, 16, 1230).
//!
//! **Design choices** (the paper's Fig. 8 gives the gradings only as curves):
//!
//! - *Aggregate*: coarse (nominal maximum 6.3 mm) and fine (median 0.4 mm) in the mass ratio of
//!   Table 2 (M20L30: 493 : 330 kg/m³, so 59.9 % coarse). Assumed sieve curves, in mm and
//!   % passing: fine 0.15/0, 0.3/30, 0.4/50, 0.6/75, 1.18/100; coarse 1.18/0, 2.36/10,
//!   4.75/60, 6.3/100. Capped so the largest disk is at most a third of the specimen's smaller
//!   side ([`AGGREGATE_CAP_FRACTION`]): 3.33 mm in the 10 mm deep beam (moving 39.1 % of the
//!   aggregate volume, two thirds of the coarse fraction, to smaller sizes), none in the 20 mm
//!   wide prisms.
//! - *Numerical paste*: the enlarged paste keeps a log-normal shape (σ_ln = 0.25, truncated at
//!   d₅₀/1.8 and 1.8·d₅₀) and takes the scale that gives about 25,000 particles in the
//!   20 × 40 mm specimen together with the aggregates at a solid fraction of 0.84: d₅₀ = 0.162 mm,
//!   a factor of 14.5
//!   above the OPC d₅₀ of 11.2 µm ([`paste_scale_for_count`] states the rule).

use mesodem_core::Phase;
use mesodem_core::checks::positive;
use serde::{Deserialize, Serialize};

use crate::error::PackingError;
use crate::{Mixture, NumberTable, PhaseSpec, SieveCurve, SizeDistribution};

/// Largest admissible particle diameter as a fraction of the specimen's smaller side.
pub const AGGREGATE_CAP_FRACTION: f64 = 1.0 / 3.0;

/// Volume median of the numerical paste distribution (m).
pub const PASTE_MEDIAN: f64 = 0.162e-3;

/// Which of the paper's pastes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Paste {
    /// Ternary binder, 20 % microsilica + 30 % limestone: E = 35 GPa (Table 4).
    M20L30,
    /// Quaternary binder, 17.5 % fly ash + 7.5 % silica fume + 5 % limestone: E = 32 GPa.
    F17_5M7_5L5,
}

impl Paste {
    /// Paste Young's modulus of Table 4 (Pa).
    #[must_use]
    pub fn modulus(self) -> f64 {
        match self {
            Paste::M20L30 => 35e9,
            Paste::F17_5M7_5L5 => 32e9,
        }
    }

    /// Coarse and fine aggregate masses of Table 2 (kg/m³).
    #[must_use]
    pub fn aggregate_masses(self) -> (f64, f64) {
        match self {
            Paste::M20L30 => (493.0, 330.0),
            Paste::F17_5M7_5L5 => (516.0, 344.0),
        }
    }
}

/// Log-normal paste distribution with volume median `median` (m).
#[must_use]
pub fn paste_distribution(median: f64) -> SizeDistribution {
    SizeDistribution::LogNormal {
        median,
        sigma: 0.25,
        min: median / 1.8,
        max: median * 1.8,
    }
}

/// The combined aggregate sieve curve (fine + coarse in the mass ratio of Table 2).
pub fn aggregate_distribution(paste: Paste) -> Result<SizeDistribution, PackingError> {
    let (coarse, fine) = paste.aggregate_masses();
    let fc = coarse / (coarse + fine);
    let sizes_mm = [0.15, 0.3, 0.4, 0.6, 1.18, 2.36, 4.75, 6.3];
    let fine_pass = [0.0, 0.30, 0.50, 0.75, 1.0, 1.0, 1.0, 1.0];
    let coarse_pass = [0.0, 0.0, 0.0, 0.0, 0.0, 0.10, 0.60, 1.0];
    let d = sizes_mm.iter().map(|x| x * 1e-3).collect();
    let p = fine_pass
        .iter()
        .zip(&coarse_pass)
        .map(|(f, c)| (1.0 - fc) * f + fc * c)
        .collect();
    Ok(SizeDistribution::Sieve(SieveCurve::new(d, p)?))
}

/// The paper's two-phase mixture: paste 65 %, aggregate 35 % of the solid volume, Table 4
/// properties (paste 2100 kg/m³, E of the paste, ν 0.20; aggregate 2700 kg/m³, 70 GPa, 0.17),
/// paste of volume median `paste_median` (m).
pub fn paper_mixture(paste: Paste, paste_median: f64) -> Result<Mixture, PackingError> {
    positive("paste median", paste_median)?;
    Mixture::new(vec![
        PhaseSpec {
            phase: Phase::Paste,
            volume_fraction: 0.65,
            density: 2100.0,
            modulus: paste.modulus(),
            poisson: 0.20,
            sizes: paste_distribution(paste_median),
        },
        PhaseSpec {
            phase: Phase::Aggregate,
            volume_fraction: 0.35,
            density: 2700.0,
            modulus: 70e9,
            poisson: 0.17,
            sizes: aggregate_distribution(paste)?,
        },
    ])
}

/// Expected number of disks of distribution `dist` in `solid_area` (m²):
/// N = A / ⟨πd²/4⟩_number.
pub fn expected_count(dist: &SizeDistribution, solid_area: f64) -> Result<f64, PackingError> {
    let t = NumberTable::new(dist)?;
    let n = 2000;
    let mean_area: f64 = (0..n)
        .map(|i| {
            let d = t.quantile((i as f64 + 0.5) / n as f64);
            0.25 * std::f64::consts::PI * d * d
        })
        .sum::<f64>()
        / n as f64;
    Ok(solid_area / mean_area)
}

/// Scaling rule of the enlarged paste: multiplying every size by s divides the particle
/// count by s² (2-D), so the factor that turns `count_now` particles into `count_target` is
/// s = √(count_now / count_target).
pub fn paste_scale_for_count(count_now: f64, count_target: f64) -> Result<f64, PackingError> {
    positive("count_now", count_now)?;
    positive("count_target", count_target)?;
    Ok((count_now / count_target).sqrt())
}

/// A rectangular specimen geometry (m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Geometry {
    /// Width (x, m).
    pub width: f64,
    /// Height (y, m).
    pub height: f64,
}

impl Geometry {
    /// Flexure beam of the paper: 45 × 10 mm.
    pub const FLEXURE: Geometry = Geometry::new(45e-3, 10e-3);
    /// Compression and tension prisms of the paper: 20 × 40 mm.
    pub const PRISM: Geometry = Geometry::new(20e-3, 40e-3);
    /// Quick flexure beam for tests: 9 × 2 mm (the paper's aspect ratio, a fifth of the size).
    pub const QUICK_FLEXURE: Geometry = Geometry::new(9e-3, 2e-3);
    /// Quick prism for tests: 4 × 8 mm.
    pub const QUICK_PRISM: Geometry = Geometry::new(4e-3, 8e-3);

    /// The geometry `width` × `height` (m).
    #[must_use]
    pub const fn new(width: f64, height: f64) -> Self {
        Self { width, height }
    }

    /// Both sides multiplied by `factor`.
    #[must_use]
    pub fn scaled(self, factor: f64) -> Self {
        Self::new(factor * self.width, factor * self.height)
    }

    /// Area (m²).
    #[must_use]
    pub fn area(&self) -> f64 {
        self.width * self.height
    }

    /// Largest admissible particle diameter, [`AGGREGATE_CAP_FRACTION`] of the smaller side.
    #[must_use]
    pub fn particle_cap(&self) -> f64 {
        AGGREGATE_CAP_FRACTION * self.width.min(self.height)
    }
}

/// The shape of a specimen: the four-point flexure beam, or the prism of the compression,
/// tension and Brazilian tests (one packing procedure for all prisms, Yang et al. §4.3.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SpecimenShape {
    /// Four-point flexure beam.
    Beam,
    /// Prism (compression, tension, Brazilian).
    Prism,
}

/// Size of the specimens: the paper's, or reduced so a whole calibration fits a time budget.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SpecimenScale {
    /// The paper's: beam 45 × 10 mm (§4.3.2), prism 20 × 40 mm (§4.3.3, about 25,000
    /// particles), paste volume median [`PASTE_MEDIAN`] = 0.162 mm.
    Paper,
    /// Half the paper's lengths (beam 22.5 × 5 mm, prism 10 × 20 mm), paste median doubled
    /// (0.324 mm): the same aspect ratios with about 1/16 of the particles.
    Standard,
    /// Test specimens: beam 9 × 2 mm, prism 4 × 8 mm, paste median 0.324 mm (a few hundred
    /// particles each).
    Quick,
}

impl SpecimenScale {
    /// Outline of the specimen of `shape`.
    #[must_use]
    pub fn outline(self, shape: SpecimenShape) -> Geometry {
        match shape {
            SpecimenShape::Beam => self.beam(),
            SpecimenShape::Prism => self.prism(),
        }
    }

    /// Beam outline.
    #[must_use]
    pub fn beam(self) -> Geometry {
        match self {
            Self::Paper => Geometry::FLEXURE,
            Self::Standard => Geometry::FLEXURE.scaled(0.5),
            Self::Quick => Geometry::QUICK_FLEXURE,
        }
    }

    /// Prism outline (compression, tension, Brazilian).
    #[must_use]
    pub fn prism(self) -> Geometry {
        match self {
            Self::Paper => Geometry::PRISM,
            Self::Standard => Geometry::PRISM.scaled(0.5),
            Self::Quick => Geometry::QUICK_PRISM,
        }
    }

    /// Volume median of the numerical paste (m): [`PASTE_MEDIAN`], doubled below the paper's
    /// scale.
    #[must_use]
    pub fn paste_median(self) -> f64 {
        match self {
            Self::Paper => PASTE_MEDIAN,
            Self::Standard | Self::Quick => 2.0 * PASTE_MEDIAN,
        }
    }

    /// Beam length over the paper's 45 mm: the factor the flexure rig's lengths scale by.
    #[must_use]
    pub fn beam_factor(self) -> f64 {
        self.beam().width / Geometry::FLEXURE.width
    }

    /// Genesis parameters of the specimen of `shape` for `paste`, seed `seed` (the procedure
    /// of [`crate::GenesisParams::paper`], installation gap [`crate::DEFAULT_INSTALLATION_GAP`]).
    pub fn genesis(
        self,
        shape: SpecimenShape,
        paste: Paste,
        seed: u64,
    ) -> Result<crate::GenesisParams, PackingError> {
        crate::GenesisParams::paper(
            self.outline(shape),
            paper_mixture(paste, self.paste_median())?,
            seed,
            crate::DEFAULT_INSTALLATION_GAP,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_mixture_is_valid_and_counts_about_25000_in_the_prism() {
        let m = paper_mixture(Paste::M20L30, PASTE_MEDIAN).unwrap();
        let solid = 0.84 * Geometry::PRISM.area();
        let n: f64 = m
            .phases()
            .iter()
            .map(|p| expected_count(&p.sizes, p.volume_fraction * solid).unwrap())
            .sum();
        eprintln!("expected count in the 20 × 40 mm prism: {n:.0}");
        assert!((24_000.0..26_000.0).contains(&n), "expected count {n}");
        // nothing to cap in the 20 mm prism; a lot in the 10 mm beam
        assert!(m.max_diameter() <= Geometry::PRISM.particle_cap());
        let (_, moved) = m.capped(Geometry::FLEXURE.particle_cap()).unwrap();
        let agg = moved
            .iter()
            .find(|(p, _)| *p == Phase::Aggregate)
            .unwrap()
            .1;
        // log-linear sieve interpolation: P(3.33 mm) = 46.1 % + 0.494·29.9 % = 60.9 %
        assert!((agg - 0.391).abs() < 0.002, "moved {agg}");
    }

    #[test]
    fn scale_rule_inverts_the_count() {
        let d = paste_distribution(0.17e-3);
        let n1 = expected_count(&d, 1e-4).unwrap();
        let s = paste_scale_for_count(n1, n1 / 4.0).unwrap();
        approx::assert_relative_eq!(s, 2.0, max_relative = 1e-12);
        let n2 = expected_count(&paste_distribution(0.34e-3), 1e-4).unwrap();
        approx::assert_relative_eq!(n2, n1 / 4.0, max_relative = 2e-3);
    }
}
