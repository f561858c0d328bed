//! Shared parameter checks. Each returns the value on success, or a [`CoreError`] naming the
//! parameter, the value and the limit, so constructors can chain them with `?`.

use crate::CoreError;

/// `value` must be finite.
pub fn finite(name: &'static str, value: f64) -> Result<f64, CoreError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(CoreError::NotFinite { name, value })
    }
}

/// `value` must be finite and `> 0`.
pub fn positive(name: &'static str, value: f64) -> Result<f64, CoreError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(CoreError::NotPositive { name, value })
    }
}

/// `value` must be finite and `>= 0`.
pub fn non_negative(name: &'static str, value: f64) -> Result<f64, CoreError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(CoreError::Negative { name, value })
    }
}

/// `value` must be finite and in `[min, max)`.
pub fn in_range(name: &'static str, value: f64, min: f64, max: f64) -> Result<f64, CoreError> {
    if value.is_finite() && value >= min && value < max {
        Ok(value)
    } else {
        Err(CoreError::OutOfRange {
            name,
            value,
            min,
            max,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checks_name_the_value() {
        assert_eq!(positive("E", 2.0), Ok(2.0));
        assert!(matches!(
            positive("E", 0.0),
            Err(CoreError::NotPositive { name: "E", .. })
        ));
        assert!(positive("E", f64::NAN).is_err());
        assert!(non_negative("c", 0.0).is_ok());
        assert!(non_negative("c", -1e-30).is_err());
        assert!(in_range("phi", 1.0, 0.0, 1.0).is_err());
        assert!(in_range("phi", f64::INFINITY, 0.0, f64::INFINITY).is_err());
        assert!(finite("x", f64::NEG_INFINITY).is_err());
    }
}
