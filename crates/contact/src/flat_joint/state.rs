//! Per-contact history of a flat joint (flat-joint note §A.3).

use mesodem_core::{Real, Vec2};
use serde::{Deserialize, Serialize};

use super::params::MAX_ELEMENTS;
use crate::BreakMode;

/// History of one flat-jointed interface: fixed geometry and stiffness from installation, the
/// accumulated relative motion, and per-element bond flags and shear forces (bit e of each mask
/// is element e; elements are numbered along +t̂ from ξ = −R).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FlatJointState {
    /// Normal stiffness per unit area k_n (Pa/m).
    pub kn: Real,
    /// Shear stiffness per unit area k_s (Pa/m).
    pub ks: Real,
    /// Interface half-length R = λ·min(R₁, R₂) (m).
    pub radius: Real,
    /// Contact gap g_c at installation (m).
    pub installed_gap: Real,
    /// Initial surface gap g₀ (m).
    pub initial_gap: Real,
    /// Contact normal n̂ at installation.
    pub installed_normal: Vec2,
    /// Rotation of body 1 since installation, ∫ω₁dt (rad).
    pub rotation1: Real,
    /// Rotation of body 2 since installation, ∫ω₂dt (rad).
    pub rotation2: Real,
    /// Relative shear displacement δ_s since installation at the last update (m).
    pub shear_displacement: Real,
    /// Number of elements N_r.
    pub elements: u8,
    /// Bonded elements.
    pub bonded: u32,
    /// Elements that broke in tension.
    pub broken_tension: u32,
    /// Elements that broke in shear.
    pub broken_shear: u32,
    /// Unbonded elements whose shear force sat on the Coulomb limit at the last update.
    pub slipping: u32,
    /// Element shear forces on body 2 along t̂ (N); entries past `elements` stay zero.
    pub shear: [Real; MAX_ELEMENTS],
}

impl FlatJointState {
    /// Surface gap at the interface centre, g_s = g₀ + g_c − g_c(installation) (m).
    #[inline]
    #[must_use]
    pub fn surface_gap(&self, contact_gap: Real) -> Real {
        self.initial_gap + contact_gap - self.installed_gap
    }

    /// Relative bend rotation θ_b = ∫(ω₂ − ω₁)dt since installation (rad).
    #[inline]
    #[must_use]
    pub fn bend(&self) -> Real {
        self.rotation2 - self.rotation1
    }

    /// Number of bonded elements.
    #[must_use]
    pub fn bonded_count(&self) -> u32 {
        self.bonded.count_ones()
    }

    /// `true` when element `e` is bonded.
    #[must_use]
    pub fn is_bonded(&self, e: usize) -> bool {
        self.bonded >> e & 1 == 1
    }

    /// How element `e` broke, if it did.
    #[must_use]
    pub fn break_mode(&self, e: usize) -> Option<BreakMode> {
        if self.broken_tension >> e & 1 == 1 {
            Some(BreakMode::Tension)
        } else if self.broken_shear >> e & 1 == 1 {
            Some(BreakMode::Shear)
        } else {
            None
        }
    }

    /// Fraction of elements that are no longer bonded (0 intact … 1 fully broken).
    #[must_use]
    pub fn damage(&self) -> Real {
        1.0 - Real::from(self.bonded_count()) / Real::from(self.elements)
    }

    /// Element length h = 2R/N_r (m).
    #[inline]
    #[must_use]
    pub fn element_length(&self) -> Real {
        2.0 * self.radius / Real::from(self.elements)
    }

    /// Centroid coordinate ξ_e = −R + (e + ½)h of element `e` along t̂ (m).
    #[inline]
    #[must_use]
    pub fn centroid(&self, e: usize) -> Real {
        -self.radius + (e as Real + 0.5) * self.element_length()
    }
}
