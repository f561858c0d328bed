//! What one DEM run leaves: its compact record (the report, the CSV files and the plots use
//! it), what a biaxial run adds, and the outcome with the final particles, force network and
//! cracks (the VTK files use them), with the checks an outcome read back from a store passes.

use mesodem_protocols::{ForceSegment, Protocol, StopReason};
use mesodem_scene::Crack;
use mesodem_study::ExpectedError;
use serde::{Deserialize, Serialize};

use crate::run_key::RunKey;
use crate::strengths::Strengths;

/// The compact record of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Which test.
    pub protocol: Protocol,
    /// Bond strengths of the run.
    pub strengths: Strengths,
    /// Peak stress (Pa): flexural strength, compressive strength or tensile strength.
    pub peak_stress: f64,
    /// Strain at the peak (-).
    pub peak_strain: f64,
    /// Secant modulus over the protocol's window (Pa, 2-D), if crossed.
    pub modulus: Option<f64>,
    /// Compression only: the modulus of the central measurement region over the same window
    /// (its average stress over its displacement-gradient strain; Pa, 2-D). The paper's
    /// moduli come from strain gauges on the cylinders' middle (§2.2.1), so this is the
    /// reading to compare with them; the platen reading adds the seating of the end faces.
    #[serde(default)]
    pub region_modulus: Option<f64>,
    /// Compression only: the Poisson ratio from the side gauges over the same window.
    #[serde(default)]
    pub poisson_ratio: Option<f64>,
    /// Why the run ended.
    pub stop: StopReason,
    /// Particles in the specimen.
    pub particles: usize,
    /// Loading steps.
    pub steps: u64,
    /// Seating cycles (flexure only; 0 otherwise).
    pub seating_cycles: u64,
    /// Wall time of the protocol call (s).
    pub wall_seconds: f64,
    /// particles × (steps + seating cycles) / wall time.
    pub particle_steps_per_second: f64,
    /// Elements broken in tension / shear.
    pub broken: [u64; 2],
    /// (strain, stress) of the curve.
    pub curve: Vec<[f64; 2]>,
    /// Expected relative errors of the run's numerical settings (time step, loading velocity,
    /// damping, particle scale; N_r is the model's, not counted) from the work–precision study
    /// ([`mesodem_study::ErrorBands::study`]); `None` where the study has no bands for the protocol (flexure).
    #[serde(default)]
    pub expected_error: Option<ExpectedError>,
    /// Biaxial only: the confinement and the strength point ([`ConfinedReading`]). Always
    /// written: the ledger's entries are postcard, which has no field names to skip by.
    #[serde(default)]
    pub confined: Option<ConfinedReading>,
}

impl RunRecord {
    /// The key of the run this is the record of ([`RunKey`]: its protocol, strengths and, for
    /// a biaxial run, the confining stress of its [`ConfinedReading`]).
    #[must_use]
    pub fn key(&self) -> RunKey {
        RunKey::new(
            self.protocol,
            &self.strengths,
            self.confined.map_or(0.0, |c| c.confining_stress),
        )
    }
}

/// What a biaxial run adds to its record (its curve is q = σ₁ − σ₃ against the axial strain):
/// the strength point of the envelope and how well the confinement held
/// ([`mesodem_protocols::BiaxialResult`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ConfinedReading {
    /// The confining stress σ₃ the side walls held (Pa).
    pub confining_stress: f64,
    /// (σ₃,m, σ₁) at the peak (Pa): the point the envelopes are fitted to.
    pub strength_point: Option<[f64; 2]>,
    /// max |σ₃,m − σ₃|/σ₃ over every sample up to the peak; `None` at σ₃ = 0.
    pub confinement_error: Option<f64>,
    /// The same over the steady samples (no element broken in the interval).
    pub steady_confinement_error: Option<f64>,
}

/// A run with what the VTK and network outputs need.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunOutcome {
    /// The record.
    pub record: RunRecord,
    /// Contact-force network at the end.
    pub network_final: Vec<ForceSegment>,
    /// Broken elements.
    pub cracks: Vec<Crack>,
    /// The particles when the test ended (the configuration of `network_final`).
    pub particles_final: mesodem_core::Particles,
    /// Particle positions at the start of loading (m), the reference of the displacements.
    pub reference_positions: Vec<mesodem_core::Vec2>,
}

impl RunOutcome {
    /// Checks an outcome read back from a store against the run it must be (`protocol`,
    /// `strengths` bit for bit) and its own consistency: finite peak, curve and timings;
    /// particle arrays of one length, as many as the record counts; reference positions one
    /// per particle or none.
    pub fn validate(&self, protocol: Protocol, strengths: &Strengths) -> Result<(), String> {
        let r = &self.record;
        let bits = |s: &Strengths| {
            [
                s.tensile_strength.to_bits(),
                s.cohesion.to_bits(),
                s.friction_angle.to_bits(),
            ]
        };
        if r.protocol != protocol || bits(&r.strengths) != bits(strengths) {
            return Err(format!(
                "the entry is the {:?} run at {:?}, expected the {protocol:?} run at {strengths:?}",
                r.protocol, r.strengths
            ));
        }
        let finite = [
            r.peak_stress,
            r.peak_strain,
            r.wall_seconds,
            r.particle_steps_per_second,
        ]
        .iter()
        .all(|v| v.is_finite())
            && r.curve.iter().flatten().all(|v| v.is_finite());
        if !finite || r.curve.is_empty() {
            return Err("peak, curve or timings not finite, or the curve empty".into());
        }
        let p = &self.particles_final;
        let n = p.len();
        if !p.is_consistent()
            || n != r.particles
            || !(self.reference_positions.is_empty() || self.reference_positions.len() == n)
            || !self.reference_positions.iter().all(|x| x.is_finite())
        {
            return Err(format!(
                "{n} final particles (consistent: {}), {} reference positions, the record counts {}",
                p.is_consistent(),
                self.reference_positions.len(),
                r.particles
            ));
        }
        Ok(())
    }
}
