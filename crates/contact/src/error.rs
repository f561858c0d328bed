//! Errors raised when a contact law is built from user parameters.

/// Invalid contact-law parameters. Each variant names the field, the value and the limit.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ContactError {
    /// A parameter is NaN or infinite.
    #[error("{name} must be finite, got {value}")]
    NotFinite {
        /// Field name.
        name: &'static str,
        /// Offending value.
        value: f64,
    },
    /// A parameter lies outside its admissible range.
    #[error("{name} = {value} is outside the admissible range {range}")]
    OutOfRange {
        /// Field name.
        name: &'static str,
        /// Offending value (SI; angles in radians).
        value: f64,
        /// The admissible range, in interval notation.
        range: &'static str,
    },
    /// The number of flat-joint elements is not in `1..=max`.
    #[error("elements = {value} is outside the admissible range [1, {max}]")]
    ElementCount {
        /// Requested number of elements N_r.
        value: usize,
        /// Largest supported N_r.
        max: usize,
    },
}

/// Checks that `value` is finite and satisfies `ok`, else names `range`.
pub(crate) fn check(
    name: &'static str,
    value: f64,
    range: &'static str,
    ok: impl Fn(f64) -> bool,
) -> Result<f64, ContactError> {
    if !value.is_finite() {
        Err(ContactError::NotFinite { name, value })
    } else if !ok(value) {
        Err(ContactError::OutOfRange { name, value, range })
    } else {
        Ok(value)
    }
}

/// `value` must be finite and > 0.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64, ContactError> {
    check(name, value, "(0, ∞)", |v| v > 0.0)
}

/// `value` must be finite and ≥ 0.
pub(crate) fn non_negative(name: &'static str, value: f64) -> Result<f64, ContactError> {
    check(name, value, "[0, ∞)", |v| v >= 0.0)
}
