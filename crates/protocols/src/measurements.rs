//! What every protocol measures: the stress–strain curve with energies and broken elements,
//! the peak, the secant modulus, the crack list, the contact-force network and the energy
//! ledger. All plain serde structs.

use mesodem_contact::BreakMode;
use mesodem_core::checks::{in_closed, in_open};
use mesodem_core::{Interval, InvalidValue, Particles, Vec2};
use mesodem_integrator::EnergyLedger;
use mesodem_scene::{ContactStore, Crack};
use serde::{Deserialize, Serialize};

use crate::ProtocolError;

/// One recorded point of a test. `stress` and `strain` are in the sense of the load: positive
/// in compression for the compression test, in tension for the tension test, the flexural
/// stress and equivalent flexural strain for flexure.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct CurvePoint {
    /// Step since the start of loading.
    pub step: u64,
    /// Time since the start of loading (s).
    pub time: f64,
    /// Strain (-).
    pub strain: f64,
    /// Stress (Pa).
    pub stress: f64,
    /// Elements broken in tension since the start of loading.
    pub broken_tension: u64,
    /// Elements broken in shear since the start of loading.
    pub broken_shear: u64,
    /// Kinetic energy (J).
    pub kinetic_energy: f64,
    /// Elastic energy stored in the contacts (J).
    pub stored_energy: f64,
}

impl CurvePoint {
    /// K/U, the kinetic over the stored elastic energy (-): 0 when both vanish, `f64::MAX`
    /// when only U does (JSON has no infinity).
    #[must_use]
    pub fn kinetic_to_stored(&self) -> f64 {
        if self.stored_energy > 0.0 {
            self.kinetic_energy / self.stored_energy
        } else if self.kinetic_energy > 0.0 {
            f64::MAX
        } else {
            0.0
        }
    }
}

/// Broken elements by mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct BreakCounts {
    /// Broken in tension.
    pub tension: u64,
    /// Broken in shear.
    pub shear: u64,
}

impl BreakCounts {
    /// Counts the modes of `cracks`.
    #[must_use]
    pub fn of(cracks: &[Crack]) -> Self {
        let mut c = Self::default();
        for k in cracks {
            match k.mode {
                BreakMode::Tension => c.tension += 1,
                BreakMode::Shear => c.shear += 1,
            }
        }
        c
    }

    /// Total.
    #[must_use]
    pub fn total(&self) -> u64 {
        self.tension + self.shear
    }
}

/// The peak of the curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Peak {
    /// Index of the peak in the curve.
    pub index: usize,
    /// Peak stress (Pa).
    pub stress: f64,
    /// Strain at peak (-).
    pub strain: f64,
    /// Kinetic-to-stored energy ratio at peak: the quasi-static indicator (≪ 1).
    pub kinetic_to_stored: f64,
}

/// The energy ledger at the end of loading (J), counted from the start of loading.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct EnergySummary {
    /// Kinetic energy.
    pub kinetic: f64,
    /// Stored contact energy.
    pub stored: f64,
    /// Work of walls, grips and loads.
    pub boundary_work: f64,
    /// Work of gravity.
    pub body_work: f64,
    /// Dissipated by local damping.
    pub damping: f64,
    /// Dissipated by contact friction and dashpots.
    pub friction: f64,
    /// Released by bond breakage.
    pub breakage: f64,
    /// What the ledger cannot account for.
    pub balance_error: f64,
}

impl EnergySummary {
    /// A copy of the ledger's terms.
    #[must_use]
    pub fn of(l: &EnergyLedger) -> Self {
        Self {
            kinetic: l.kinetic(),
            stored: l.stored(),
            boundary_work: l.boundary_work(),
            body_work: l.body_work(),
            damping: l.damping_dissipation(),
            friction: l.friction_dissipation(),
            breakage: l.breakage_dissipation(),
            balance_error: l.balance_error(),
        }
    }
}

/// One contact of the force network: the branch segment and the contact force.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ForceSegment {
    /// Centre of body 1 (m).
    pub a: Vec2,
    /// Centre of body 2 (m).
    pub b: Vec2,
    /// Normal force, tension positive (N).
    pub normal_force: f64,
    /// Shear force on body 2 along t̂ = k̂ × n̂ (N).
    pub shear_force: f64,
}

/// A snapshot of the disk–disk contact forces: every active contact with a non-zero force,
/// in contact-store order.
#[must_use]
pub fn force_network<S>(particles: &Particles, contacts: &ContactStore<S>) -> Vec<ForceSegment> {
    force_network_of(
        particles,
        contacts
            .iter()
            .map(|(_, i, j, _, slot)| (i.index(), j.index(), slot.force)),
    )
}

/// [`force_network`] over contacts given as (body 1, body 2, force on body 2), in the order
/// given.
#[must_use]
pub fn force_network_of(
    particles: &Particles,
    contacts: impl IntoIterator<Item = (usize, usize, Vec2)>,
) -> Vec<ForceSegment> {
    let mut out = Vec::new();
    for (i, j, f) in contacts {
        if f.length_squared() <= 0.0 {
            continue;
        }
        let (a, b) = (particles.position[i], particles.position[j]);
        let n = (b - a).normalize_or(Vec2::X);
        out.push(ForceSegment {
            a,
            b,
            normal_force: -f.dot(n),
            shear_force: f.dot(n.perp()),
        });
    }
    out
}

/// Why a test ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum StopReason {
    /// The stress fell below the configured fraction of the peak after the peak.
    PostPeakDrop,
    /// The configured strain (or deflection) limit was reached.
    StrainLimit,
    /// The configured lateral-strain limit of a servo-controlled compression was reached
    /// ([`crate::LateralControl::max_lateral_strain`]).
    LateralStrainLimit,
    /// The step cap `run.max_steps` was reached first: the result is not finished.
    MaxSteps,
    /// The lateral-strain servo lost the lateral strain: ten quiet windows of its time constant
    /// in a row missed the set-point by more than 10 % ([`crate::servo_control`], "Losing the
    /// set-point").
    LateralControlLost,
}

/// What every protocol returns besides its curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measurements {
    /// Why the test ended.
    pub stop: StopReason,
    /// The step cap in force.
    pub max_steps: u64,
    /// Loading steps run.
    pub steps: u64,
    /// Time step (s).
    pub time_step: f64,
    /// The peak (largest stress of the curve); `None` when no point was recorded.
    pub peak: Option<Peak>,
    /// Secant modulus between the configured fractions of the peak on the rising branch (Pa;
    /// 2-D plane-stress reading, stress = force/(length·t)); `None` when the window was not
    /// crossed.
    pub modulus: Option<f64>,
    /// Broken elements by mode at the end.
    pub breaks: BreakCounts,
    /// Every element broken during loading (position, particles, element, mode, step).
    pub cracks: Vec<Crack>,
    /// Contact-force network at the peak.
    pub network_at_peak: Vec<ForceSegment>,
    /// Contact-force network at the end.
    pub network_final: Vec<ForceSegment>,
    /// Energy ledger at the end of loading.
    pub energy: EnergySummary,
}

impl Measurements {
    /// `true` unless the step cap ended the test.
    #[must_use]
    pub fn finished(&self) -> bool {
        self.stop != StopReason::MaxSteps
    }

    /// `Ok(self)` when the test ended by its stop rule, [`ProtocolError::NotFinished`] when the
    /// step cap ended it.
    pub fn require_finished(self) -> Result<Self, ProtocolError> {
        if self.finished() {
            Ok(self)
        } else {
            Err(ProtocolError::NotFinished {
                max_steps: self.max_steps,
            })
        }
    }
}

/// Where the rising branch of `stress` first reaches `level`: the fractional index
/// (interpolated between samples), or `None`.
#[must_use]
pub fn first_crossing(stress: &[f64], level: f64) -> Option<f64> {
    if stress.first().is_some_and(|&s| s >= level) {
        return Some(0.0);
    }
    for k in 1..stress.len() {
        let (a, b) = (stress[k - 1], stress[k]);
        if a < level && b >= level {
            let t = if b > a { (level - a) / (b - a) } else { 1.0 };
            return Some((k - 1) as f64 + t);
        }
    }
    None
}

/// `values` linearly interpolated at the fractional index `at`.
#[must_use]
pub fn interpolate(values: &[f64], at: f64) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let k = (at.floor().max(0.0) as usize).min(values.len() - 1);
    let t = at - k as f64;
    if k + 1 < values.len() {
        values[k] + t * (values[k + 1] - values[k])
    } else {
        values[k]
    }
}

/// The fractional indices where the rising branch crosses `low·peak` and `high·peak`
/// (peak = the largest stress), or `None`.
#[must_use]
pub fn secant_window(stress: &[f64], low: f64, high: f64) -> Option<(f64, f64)> {
    let peak = stress.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !(peak.is_finite() && peak > 0.0) {
        return None;
    }
    let a = first_crossing(stress, low * peak)?;
    let b = first_crossing(stress, high * peak)?;
    (b > a).then_some((a, b))
}

/// Checks the stop rule of a stress–strain test: `post_peak_fraction` in (0, 1), then the
/// strain limit (when given) in [1e-12, 0.5]; the errors name those fields.
pub(crate) fn validate_stop_rule(
    post_peak_fraction: f64,
    max_strain: Option<f64>,
) -> Result<(), ProtocolError> {
    in_open("post_peak_fraction", post_peak_fraction, 0.0, 1.0)?;
    if let Some(e) = max_strain {
        in_closed("max_strain", e, 1e-12, 0.5)?;
    }
    Ok(())
}

/// Checks a secant-modulus window `w` (fractions of the peak): both entries in (0, 1), the
/// second above the first; the error names `field`.
pub(crate) fn validate_window(field: &'static str, w: [f64; 2]) -> Result<(), ProtocolError> {
    in_open(field, w[0], 0.0, 1.0)?;
    in_open(field, w[1], 0.0, 1.0)?;
    if w[1] <= w[0] {
        // the second entry lies above the first, both in (0, 1)
        return Err(InvalidValue {
            name: field,
            value: w[1],
            range: Interval::open(w[0], 1.0),
        }
        .into());
    }
    Ok(())
}

/// Secant slope Δy/Δx of two curves between the fractional indices of `window`.
#[must_use]
pub fn secant(x: &[f64], y: &[f64], window: (f64, f64)) -> Option<f64> {
    let dx = interpolate(x, window.1) - interpolate(x, window.0);
    let dy = interpolate(y, window.1) - interpolate(y, window.0);
    let s = dy / dx;
    (s.is_finite() && dx.abs() > 0.0).then_some(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn secant_of_a_line_is_its_slope() {
        let x: Vec<f64> = (0..20).map(|k| 1e-5 * k as f64).collect();
        let mut y: Vec<f64> = x.iter().map(|e| 3e10 * e).collect();
        y.extend([1e5, 0.0]);
        let mut x2 = x.clone();
        x2.extend([2e-4, 2.1e-4]);
        let w = secant_window(&y, 0.1, 0.4).unwrap();
        let e = secant(&x2, &y, w).unwrap();
        assert!((e / 3e10 - 1.0).abs() < 1e-12);
        assert!(secant_window(&[0.0, 0.0], 0.1, 0.4).is_none());
    }
}
