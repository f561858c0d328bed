//! The genesis parameters: outline, mixture, seed, target solid fraction and packing
//! pressure, balance and the installation gap g_i (Itasca fistPkg material genesis; Yang et al.
//! 2026, §4.3.2; `docs/theory.md §"Genesis"`).

use mesodem_contact::{ElasticProps, FlatJointParams, PhaseTable, estimate_deformability};
use mesodem_core::Phase;
use mesodem_core::checks::{at_least, in_closed, in_open, in_range, non_negative, positive};
use serde::{Deserialize, Serialize};

use super::MAX_SOLID_FRACTION;
use crate::error::PackingError;
use crate::{Geometry, Mixture, SamplingBasis};

/// Parameters of the genesis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GenesisParams {
    /// Specimen outline (m); the specimen occupies [0, width] × [0, height].
    pub geometry: Geometry,
    /// The mixture (phases, fractions, properties, size distributions).
    pub mixture: Mixture,
    /// Seed of the placement and size sampling.
    pub seed: u64,
    /// Target solid fraction Σπr²/(width·height), overlaps ignored (fistPkg cloud porosity).
    pub solid_fraction: f64,
    /// How sizes are sampled.
    pub sampling: SamplingBasis,
    /// Disk thickness t (m).
    pub thickness: f64,
    /// Local damping during genesis (Yang et al.: 0.5).
    pub damping: f64,
    /// Isotropic wall pressure the packing is brought to by grain scaling before the joints
    /// are installed (Pa; fistPkg material pressure P_m), or `None` to keep the pressure the
    /// relaxation leaves. Below jamming a relaxed packing has almost no contacts; a target
    /// solid fraction above jamming, or grain scaling, makes the contact network percolate.
    /// The paper preset uses 300 MPa, P_m/E* ≈ 0.7 % for the paste's contact modulus (fistPkg's
    /// 2-D example: 30 MPa on E* = 1.5 GPa, 2 %): far enough above jamming that the
    /// frictionless packing stops rearranging and balances in a few thousand cycles (at 1 MPa,
    /// P_m/E* ≈ 3e-5, it creeps by avalanches for 10⁵ cycles). The joints are installed
    /// force-free and the wall overlaps removed, so none of this pressure stays in the specimen.
    pub packing_pressure: Option<f64>,
    /// Relative tolerance on the packing pressure (fistPkg: 1 %; the paper preset: 10 %, as the
    /// pressure only sets how far above jamming the joints are installed).
    pub pressure_tolerance: f64,
    /// Balanced-ratio tolerance (Yang et al.: 1e-5).
    pub balance_tol: f64,
    /// Cycle cap of each balanced solve.
    pub max_cycles: u64,
    /// Flat joints are installed, faces touching (g₀ = 0), on every pair whose gap is at most
    /// this installation gap g_i (fistPkg `fjm_igap`), given as a ratio to a named length of
    /// the mixture ([`InstallationGap`]; the paper preset: [`DEFAULT_INSTALLATION_GAP`]).
    pub installation_gap: InstallationGap,
    /// Strengths and options of the installed joints; their E* and κ* are replaced by the
    /// estimate from each phase's E and ν ([`deformability_from_mixture`]).
    pub joint: FlatJointParams,
    /// Remove the walls at the end and balance again.
    pub release: bool,
    /// Keep only the largest cluster of particles connected by bonded joints (drops rattlers,
    /// which carry no joint and would fly off under gravity or loading).
    pub keep_largest_cluster: bool,
    /// Worker threads.
    pub threads: usize,
    /// Attempts per particle to find a spot with little overlap.
    pub placement_attempts: u32,
}

impl GenesisParams {
    /// The paper's procedure for `geometry` and `mixture`, joint strengths of M20L30
    /// (σ_t = 15 MPa, c = 180 MPa, φ = 11.35°, μ = 0; N_r = 2), seed `seed`, flat joints
    /// installed on pairs closer than `installation_gap` ([`InstallationGap`]; the paper
    /// preset's is [`DEFAULT_INSTALLATION_GAP`]): the one way a caller sets the gap. The gap is
    /// checked with the rest by [`GenesisParams::validate`], which [`crate::generate`] calls.
    pub fn paper(
        geometry: Geometry,
        mixture: Mixture,
        seed: u64,
        installation_gap: InstallationGap,
    ) -> Result<Self, PackingError> {
        let placeholder = PhaseTable::uniform(ElasticProps::new(1.0, 1.0)?);
        Ok(Self {
            geometry,
            mixture,
            seed,
            solid_fraction: 0.86,
            sampling: SamplingBasis::Volume,
            thickness: 1.0,
            damping: 0.5,
            packing_pressure: Some(3e8),
            pressure_tolerance: 0.1,
            balance_tol: 1e-5,
            max_cycles: 500_000,
            installation_gap,
            joint: FlatJointParams::new(placeholder, 15e6, 180e6, 11.35f64.to_radians(), 0.0)?,
            release: true,
            keep_largest_cluster: true,
            threads: 1,
            placement_attempts: 40,
        })
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), PackingError> {
        positive("width", self.geometry.width)?;
        positive("height", self.geometry.height)?;
        if !(self.solid_fraction > 0.0 && self.solid_fraction <= MAX_SOLID_FRACTION) {
            return Err(PackingError::UnreachableSolidFraction {
                requested: self.solid_fraction,
                max: MAX_SOLID_FRACTION,
            });
        }
        positive("thickness", self.thickness)?;
        in_range("damping", self.damping, 0.0, 1.0)?;
        in_open("pressure_tolerance", self.pressure_tolerance, 0.0, 1.0)?;
        if let Some(p) = self.packing_pressure {
            positive("packing_pressure", p)?;
        }
        in_open("balance_tol", self.balance_tol, 0.0, 1.0)?;
        self.installation_gap.validate()?;
        in_closed("threads", self.threads as f64, 1.0, 1024.0)?;
        at_least(
            "max_cycles/placement_attempts",
            self.max_cycles.min(u64::from(self.placement_attempts)) as f64,
            1.0,
        )?;
        let limit = self.geometry.particle_cap();
        for p in self.mixture.phases() {
            if p.sizes.min() >= limit {
                return Err(PackingError::ParticleTooLarge {
                    diameter: p.sizes.min(),
                    limit,
                });
            }
        }
        self.joint.validate()?;
        Ok(())
    }
}

/// Contact properties (E*, κ*) of each phase from its E and ν, by the affine estimate of
/// `estimate_deformability` for a random disk packing (coordination 4, porosity 0.16, λ = 1;
/// affine Voigt 1889 estimate, DERIVED in `docs/theory.md §"Affine elastic estimate"`).
/// An estimate: the elastic protocol calibrates it.
pub fn deformability_from_mixture(
    mixture: &Mixture,
) -> Result<PhaseTable<ElasticProps>, PackingError> {
    let one = |phase: Phase| -> Result<ElasticProps, PackingError> {
        let p = mixture
            .phase(phase)
            .or_else(|| mixture.phases().first())
            .ok_or(PackingError::FractionsDoNotSumToOne { sum: 0.0 })?;
        let est = estimate_deformability(p.modulus, p.poisson, 4.0, 0.16, 1.0)?;
        Ok(ElasticProps::new(est.modulus, est.stiffness_ratio)?)
    };
    Ok(PhaseTable {
        paste: one(Phase::Paste)?,
        aggregate: one(Phase::Aggregate)?,
    })
}

/// The length an installation gap is a ratio of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum GapReference {
    /// The number-median diameter of the paste phase (of the finest phase when the mixture has
    /// no paste): the grain size that sets the bonded network's connectivity.
    PasteMedianDiameter,
    /// One metre: the ratio is the gap itself (m).
    Metre,
}

/// Installation gap g_i of a flat-jointed material (PFC fistPkg `fjm_igap`, procedure
/// `_mpAssignFJ` of `ft.fis`): flat joints go, faces touching, on every grain pair whose centre gap
/// g_c = d − R₁ − R₂ is at most g_i = `ratio` × the `reference` length.
///
/// fistPkg's default is 0 (touching pairs only). Potyondy (2015) names a positive installation
/// gap as the way to raise the bonded network's connectivity and with it UCS/σ_t; Yang et al.
/// (2026) do not state theirs, so mesodem's default is a calibration choice
/// ([`DEFAULT_INSTALLATION_GAP`], defended by the forward check in docs/validation.md).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InstallationGap {
    /// g_i over the reference length (-), ≥ 0.
    pub ratio: f64,
    /// The reference length.
    pub reference: GapReference,
}

/// Default installation gap: 0.2 of the paste's number-median diameter (CHOSEN; Potyondy 2015
/// names a positive installation gap as the way to raise the bonded network's connectivity;
/// fistPkg's `fjm_igap` defaults to 0). At 0.02 (the previous default) the bonded network has
/// 4.1–4.5 joints per particle, barely above isostatic, and compression specimens fail by grain
/// rotation at a third of the paper's strength; at 0.2 they have about 4.9 and reach the paper's
/// regime (MEASURED; docs/validation.md, "Packing" and the forward check).
pub const DEFAULT_INSTALLATION_GAP: InstallationGap = InstallationGap {
    ratio: 0.2,
    reference: GapReference::PasteMedianDiameter,
};

impl Default for InstallationGap {
    fn default() -> Self {
        DEFAULT_INSTALLATION_GAP
    }
}

impl InstallationGap {
    /// A gap of `ratio` × the paste's number-median diameter.
    #[must_use]
    pub fn of_paste_median(ratio: f64) -> Self {
        Self {
            ratio,
            reference: GapReference::PasteMedianDiameter,
        }
    }

    /// An absolute gap (m).
    #[must_use]
    pub fn absolute(gap: f64) -> Self {
        Self {
            ratio: gap,
            reference: GapReference::Metre,
        }
    }

    /// Checks the ratio (finite, ≥ 0).
    pub fn validate(&self) -> Result<(), PackingError> {
        non_negative("installation_gap.ratio", self.ratio)?;
        Ok(())
    }

    /// The gap g_i = `ratio` × the reference length of `mixture` (m). The ratio is taken as
    /// it is: [`InstallationGap::validate`] checks it, once for a genesis, in
    /// [`GenesisParams::validate`] before [`crate::generate`] calls this.
    pub fn length(&self, mixture: &Mixture) -> Result<f64, PackingError> {
        let reference = match self.reference {
            GapReference::Metre => 1.0,
            GapReference::PasteMedianDiameter => paste_median_diameter(mixture)?,
        };
        Ok(self.ratio * reference)
    }
}

/// Number-median diameter of the paste phase, or of the finest phase when there is no paste (m).
pub fn paste_median_diameter(mixture: &Mixture) -> Result<f64, PackingError> {
    let median = |p: &crate::PhaseSpec| -> Result<f64, PackingError> {
        Ok(crate::NumberTable::new(&p.sizes)?.quantile(0.5))
    };
    if let Some(p) = mixture.phase(Phase::Paste) {
        return median(p);
    }
    mixture
        .phases()
        .iter()
        .map(median)
        .collect::<Result<Vec<f64>, PackingError>>()
        .map(|m| m.into_iter().fold(f64::INFINITY, f64::min))
}
