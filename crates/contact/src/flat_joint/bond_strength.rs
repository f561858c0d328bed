//! The bonded strengths of one joint's phase pair: within a phase the paper's σ_t and c, across
//! two phases (paste–aggregate) β·σ_t and β·c with β the interface (ITZ) strength factor
//! ([`FlatJointParams::interface_strength_factor`]; docs/theory.md, "Flat joint: breakage").

use mesodem_core::Real;

use super::FlatJointParams;

/// The bonded strengths an element's break test compares with: σ_t and c (Pa) of the joint's
/// phase pair ([`FlatJointParams::interface_strength_factor`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct BondStrength {
    /// Tensile strength (Pa).
    pub(crate) tensile: Real,
    /// Cohesion (Pa).
    pub(crate) cohesion: Real,
}

impl BondStrength {
    /// Within one phase and across two: `[(σ_t, c), (β·σ_t, β·c)]`.
    pub(crate) fn of(params: &FlatJointParams) -> [Self; 2] {
        let (tensile, cohesion) = params.interface_strengths();
        [
            Self {
                tensile: params.tensile_strength,
                cohesion: params.cohesion,
            },
            Self { tensile, cohesion },
        ]
    }
}
