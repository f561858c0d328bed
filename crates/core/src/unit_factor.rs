//! Dimensionless factors whose neutral value is 1 (the interface strength factor of the flat
//! joint, the particle scale of a rig): serde's `default` and `skip_serializing_if` helpers, so
//! that a file written before the factor existed reads as 1 and a factor of 1 leaves a file
//! byte for byte as it was.

use crate::Real;

/// The neutral factor, 1 (serde `default`).
#[must_use]
pub fn one() -> Real {
    1.0
}

/// Whether `x` is exactly 1, bit for bit (serde `skip_serializing_if`).
#[inline(always)]
#[must_use]
#[allow(clippy::trivially_copy_pass_by_ref)] // serde's skip_serializing_if passes a reference
pub fn is_one(x: &Real) -> bool {
    x.to_bits() == 1.0f64.to_bits()
}
