//! What a genesis achieved: the stage records, the measured packing (phase fractions, solid
//! and net area fraction, coordination, joints per particle) and the provenance record a
//! specimen keeps.

use std::time::Instant;

use mesodem_contact::{FlatJoint, FlatJointedMaterial, LinearLaw, MaterialContact};
use mesodem_core::{Particles, Phase};
use serde::{Deserialize, Serialize};

use super::GenesisParams;
use crate::error::PackingError;
use crate::{Geometry, Specimen, SpecimenContact};

/// Cycles and wall time of one genesis stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GenesisStageRecord {
    /// Stage name.
    pub stage: String,
    /// Cycles run.
    pub cycles: u64,
    /// Balanced ratio at the end.
    pub ratio: f64,
    /// Wall time (s).
    pub seconds: f64,
}

/// What the genesis achieved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GenesisOutcome {
    /// Particles generated.
    pub particles: usize,
    /// Particles per phase (paste, aggregate).
    pub count_by_phase: (usize, usize),
    /// Solid area per phase over total solid area (paste, aggregate).
    pub phase_fractions: (f64, f64),
    /// Σπr² over the outline area, overlaps ignored.
    pub solid_fraction: f64,
    /// Area fraction net of contact overlaps (Itasca PFC "Measured Quantities" porosity;
    /// `docs/theory.md §"Average stress"`).
    pub area_fraction: f64,
    /// Mean number of contacts per particle, 2N_c/N_p.
    pub coordination: f64,
    /// Flat joints installed.
    pub joints: usize,
    /// Installation gap g_i used (m).
    #[serde(default)]
    pub installation_gap: f64,
    /// Flat joints per particle in the finished specimen, 2·N_joints/N_particles (the bonded
    /// network's coordination; isostatic for rigid frictionless disks at 3, Potyondy 2015
    /// links UCS/σ_t to it).
    #[serde(default)]
    pub joints_per_particle: f64,
    /// Mean wall pressure of the balanced packing when the joints were installed (Pa).
    #[serde(default)]
    pub pressure: f64,
    /// Particles removed because they were not in the largest bonded cluster.
    pub removed_particles: usize,
    /// Fraction of each phase's volume moved below the size cap (paste, aggregate).
    pub capped_volume: (f64, f64),
    /// Size cap (m).
    pub cap: f64,
    /// The stages.
    pub stages: Vec<GenesisStageRecord>,
    /// Total wall time (s).
    pub seconds: f64,
}

/// How a specimen was made: the parameters and what they achieved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GenesisRecord {
    /// The parameters (with the joint's E*, κ* as installed).
    pub params: GenesisParams,
    /// What it achieved (serialised as `report`, the key of every specimen file).
    #[serde(rename = "report")]
    pub outcome: GenesisOutcome,
    /// The law the specimen's states belong to.
    pub law: FlatJointedMaterial,
}

/// Checked on every load: the parameters ([`GenesisParams::validate`]); the law, rebuilt
/// from its parameters through the validating constructors and required to equal the stored
/// one (a deserialised law bypasses [`FlatJoint::new`], so a file could carry a negative
/// strength or a friction tangent that does not match its angle); and the outcome's measured
/// values finite and non-negative (named by their keys in the file, `report.…`).
impl crate::specimen::Provenance for GenesisRecord {
    fn validate(&self) -> Result<(), PackingError> {
        let bad = |m: String| PackingError::InvalidSpecimen(format!("provenance: {m}"));
        self.params.validate()?;
        let joint =
            FlatJoint::new(*self.law.joint.params()).map_err(|e| bad(format!("law.joint: {e}")))?;
        if joint != self.law.joint {
            return Err(bad(
                "law.joint: its derived friction tangent does not match its friction angle".into(),
            ));
        }
        let linear = LinearLaw::new(*self.law.linear.params())
            .map_err(|e| bad(format!("law.linear: {e}")))?;
        if linear != self.law.linear {
            return Err(bad("law.linear does not rebuild to itself".into()));
        }
        let r = &self.outcome;
        for (name, v) in [
            ("report.solid_fraction", r.solid_fraction),
            ("report.area_fraction", r.area_fraction),
            ("report.coordination", r.coordination),
            ("report.installation_gap", r.installation_gap),
            ("report.joints_per_particle", r.joints_per_particle),
            ("report.cap", r.cap),
            ("report.seconds", r.seconds),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(format!("{name} = {v} must be finite and >= 0")));
            }
        }
        Ok(())
    }
}

/// A genesis specimen.
pub type GeneratedSpecimen = Specimen<MaterialContact, GenesisRecord>;

/// Flat joints per particle, 2·N_joints/N_particles (0 for an empty specimen).
#[must_use]
pub fn joints_per_particle(p: &Particles, contacts: &[SpecimenContact<MaterialContact>]) -> f64 {
    let joints = contacts
        .iter()
        .filter(|c| matches!(c.state, MaterialContact::Joint(_)))
        .count();
    2.0 * joints as f64 / p.len().max(1) as f64
}

/// The measured packing of `p` and its `contacts` on the outline `g`; the gap, joints per
/// particle, pressure and removed particles are left at zero for the caller to set.
#[allow(clippy::too_many_arguments)]
pub(crate) fn measure<S>(
    p: &Particles,
    contacts: &[SpecimenContact<S>],
    g: Geometry,
    joints: usize,
    capped_volume: (f64, f64),
    cap: f64,
    stages: Vec<GenesisStageRecord>,
    start: Instant,
) -> GenesisOutcome {
    let pi = std::f64::consts::PI;
    let (mut paste, mut agg, mut np, mut na) = (0.0, 0.0, 0, 0);
    for k in 0..p.len() {
        let a = pi * p.radius[k] * p.radius[k];
        match p.phase[k] {
            Phase::Paste => {
                paste += a;
                np += 1;
            }
            Phase::Aggregate => {
                agg += a;
                na += 1;
            }
        }
    }
    let total = paste + agg;
    let mut lens = 0.0;
    let mut touching = 0usize;
    for c in contacts {
        let (i, j) = (c.i as usize, c.j as usize);
        let (r1, r2) = (p.radius[i], p.radius[j]);
        let d = (p.position[j] - p.position[i]).length();
        if d < r1 + r2 {
            touching += 1;
            lens += lens_area(r1, r2, d);
        }
    }
    GenesisOutcome {
        particles: p.len(),
        count_by_phase: (np, na),
        phase_fractions: (paste / total, agg / total),
        solid_fraction: total / g.area(),
        area_fraction: (total - lens) / g.area(),
        coordination: 2.0 * touching as f64 / p.len().max(1) as f64,
        joints,
        installation_gap: 0.0,
        joints_per_particle: 0.0,
        pressure: 0.0,
        removed_particles: 0,
        capped_volume,
        cap,
        stages,
        seconds: start.elapsed().as_secs_f64(),
    }
}

/// Area of the intersection of two disks of radii r₁, r₂ at centre distance d (Itasca PFC
/// "Measured Quantities" porosity correction; `docs/theory.md §"Average stress"`).
fn lens_area(r1: f64, r2: f64, d: f64) -> f64 {
    if d >= r1 + r2 {
        return 0.0;
    }
    let (r, s) = (r1.min(r2), r1.max(r2));
    if d <= s - r {
        return std::f64::consts::PI * r * r;
    }
    let a1 = r1
        * r1
        * ((d * d + r1 * r1 - r2 * r2) / (2.0 * d * r1))
            .clamp(-1.0, 1.0)
            .acos();
    let a2 = r2
        * r2
        * ((d * d + r2 * r2 - r1 * r1) / (2.0 * d * r2))
            .clamp(-1.0, 1.0)
            .acos();
    let k = 0.5
        * ((-d + r1 + r2) * (d + r1 - r2) * (d - r1 + r2) * (d + r1 + r2))
            .max(0.0)
            .sqrt();
    a1 + a2 - k
}
