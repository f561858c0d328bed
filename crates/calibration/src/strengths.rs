//! The bond strengths of the flat joints: [`Strengths`], the three values (σ_t, c, φ) one DEM
//! run is made with (and the only type that carries them above the contact law: a run's key
//! and record, the pipeline's calibrated values, the paper's in
//! [`PaperCalibration`](crate::PaperCalibration)), and [`FamilyMember`], one (c, φ) member of
//! the admissible family of the indentation inversion with its Drucker–Prager origin, which
//! becomes the strengths of a run once σ_t is chosen ([`FamilyMember::at_tensile_strength`]).

use serde::{Deserialize, Serialize};

/// The bond strengths of a run (paper Table 4's calibrated entries).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Strengths {
    /// Tensile strength σ_t (Pa).
    pub tensile_strength: f64,
    /// Cohesion c (Pa).
    pub cohesion: f64,
    /// Friction angle φ (rad).
    pub friction_angle: f64,
}

/// One (c, φ) member of the admissible family of the indentation inversion, in the flat joint's
/// terms, with its Drucker–Prager origin (not a run's strengths: it has no σ_t).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FamilyMember {
    /// Mohr–Coulomb cohesion c (Pa): the flat joint's cohesion.
    pub cohesion: f64,
    /// Mohr–Coulomb friction angle φ (rad): the flat joint's friction angle.
    pub friction_angle: f64,
    /// Drucker–Prager α of the inversion.
    pub alpha: f64,
    /// Drucker–Prager cohesion c_s (Pa).
    pub dp_cohesion: f64,
    /// Inversion objective J_min(α).
    pub objective: f64,
}

impl FamilyMember {
    /// The pair interpolated linearly between `a` and `b` at `t` ∈ [0, 1].
    #[must_use]
    pub fn lerp(a: &Self, b: &Self, t: f64) -> Self {
        let l = |x: f64, y: f64| x + t * (y - x);
        Self {
            cohesion: l(a.cohesion, b.cohesion),
            friction_angle: l(a.friction_angle, b.friction_angle),
            alpha: l(a.alpha, b.alpha),
            dp_cohesion: l(a.dp_cohesion, b.dp_cohesion),
            objective: l(a.objective, b.objective),
        }
    }

    /// The bond strengths of a DEM run: this pair's c and φ with σ_t = `tensile_strength` (Pa).
    #[must_use]
    pub fn at_tensile_strength(&self, tensile_strength: f64) -> Strengths {
        Strengths {
            tensile_strength,
            cohesion: self.cohesion,
            friction_angle: self.friction_angle,
        }
    }
}
