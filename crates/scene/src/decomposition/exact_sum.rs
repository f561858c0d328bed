//! Exact, order-independent sums of floating-point terms: fixed-point integers (docs/scale-out.md,
//! "Sums that stay deterministic").
//!
//! Each term x is rounded once to the grid 2⁻⁸⁰ (`round(x·2⁸⁰)`, an exact scaling followed by
//! one rounding that depends on x alone) and accumulated as an `i128`. Integer addition is
//! associative and commutative, so the total does not depend on the order of the terms, on how
//! they were split among chunks, threads or ranks, or on the order in which partial totals are
//! merged; the total is converted to `f64` once, with one rounding to nearest.
//!
//! Range and resolution: a term is kept to 2⁻⁸⁰ ≈ 8.3·10⁻²⁵ (absolute), the total is exact while
//! |Σ| < 2⁴⁷ ≈ 1.4·10¹⁴ (in the unit of the terms: N, N·m or J). Outside that the accumulator
//! wraps (modular arithmetic stays associative, so every rank count still agrees, but the value
//! is meaningless); no mesodem quantity comes near it. A non-finite term makes the total NaN.
//! Cost: a few integer operations on the bits of the term and one 128-bit add.

/// log₂ of the resolution: terms are kept to 2^−`FIXED_POINT_BITS`.
pub const FIXED_POINT_BITS: i32 = 80;

/// 2⁸⁰ and 2⁻⁸⁰ as `f64` (exact powers of two).
const SCALE: f64 = (1u128 << FIXED_POINT_BITS) as f64;
const INV_SCALE: f64 = 1.0 / SCALE;

/// A fixed-point sum of `f64` terms (see the module doc).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ExactSum {
    fixed: i128,
    non_finite: bool,
}

impl ExactSum {
    /// The empty sum.
    pub const ZERO: Self = Self {
        fixed: 0,
        non_finite: false,
    };

    /// Adds the term `x`.
    #[inline]
    pub fn add(&mut self, x: f64) {
        if x.is_finite() {
            self.fixed = self.fixed.wrapping_add(to_fixed(x));
        } else {
            self.non_finite = true;
        }
    }

    /// Adds another sum (partial totals of chunks, threads or ranks, in any order).
    #[inline]
    pub fn merge(&mut self, other: Self) {
        self.fixed = self.fixed.wrapping_add(other.fixed);
        self.non_finite |= other.non_finite;
    }

    /// The total as `f64` (NaN when a term was not finite).
    #[must_use]
    pub fn value(self) -> f64 {
        if self.non_finite {
            f64::NAN
        } else {
            self.fixed as f64 * INV_SCALE
        }
    }

    /// Appends the sum as [`EXACT_SUM_BYTES`] bytes (for a reduction over ranks): the
    /// integer, little-endian, then the non-finite flag.
    pub fn to_bytes(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.fixed.to_le_bytes());
        out.push(u8::from(self.non_finite));
    }

    /// Reads what [`ExactSum::to_bytes`] wrote; `None` when `bytes` is too short.
    pub fn from_bytes(bytes: &[u8]) -> Option<Self> {
        let fixed = i128::from_le_bytes(bytes.get(..16)?.try_into().ok()?);
        let non_finite = *bytes.get(16)? != 0;
        Some(Self { fixed, non_finite })
    }
}

/// `round(x·2⁸⁰)` for a finite `x`, rounding half away from zero and saturating at the `i128`
/// range: bitwise `(x * 2⁸⁰).round() as i128`, from the bits of `x` (the cast and `round` are
/// library calls on baseline x86-64, a third of the cost of a decomposed step when used).
#[inline]
fn to_fixed(x: f64) -> i128 {
    let bits = x.to_bits();
    let exponent = ((bits >> 52) & 0x7ff) as i32;
    if exponent == 0 {
        // zero or subnormal: |x·2⁸⁰| < 2⁻⁹⁴², which rounds to 0
        return 0;
    }
    // x = ±m·2^(exponent − 1075) with the 53-bit integer m
    let m = (bits & ((1u64 << 52) - 1)) | (1u64 << 52);
    let shift = exponent - 1075 + FIXED_POINT_BITS;
    let magnitude: i128 = if shift >= 0 {
        if shift > 74 {
            // m·2^shift ≥ 2¹²⁷
            i128::MAX
        } else {
            i128::from(m) << shift
        }
    } else if shift < -63 {
        0
    } else {
        let r = (-shift) as u32;
        let (q, rest) = (m >> r, m & ((1u64 << r) - 1));
        i128::from(q + u64::from(rest >= 1u64 << (r - 1)))
    };
    if bits >> 63 == 1 {
        // a saturated magnitude becomes i128::MIN, as the cast saturates
        if magnitude == i128::MAX {
            i128::MIN
        } else {
            -magnitude
        }
    } else {
        magnitude
    }
}

/// Bytes of one [`ExactSum`] on the wire.
pub const EXACT_SUM_BYTES: usize = 17;

#[cfg(test)]
mod tests {
    use super::*;

    fn sum(terms: &[f64]) -> ExactSum {
        let mut s = ExactSum::ZERO;
        for &t in terms {
            s.add(t);
        }
        s
    }

    #[test]
    fn the_order_and_the_split_do_not_matter() {
        // terms of very different magnitudes, whose floating-point sum depends on the order
        let terms = [1e10, 1e-10, -1e10, 3.5, 1e-3, 7e5, -2.25e-7, 1.0 / 3.0];
        let forward = sum(&terms);
        let mut rev = terms;
        rev.reverse();
        assert_eq!(forward, sum(&rev));
        let (a, b) = terms.split_at(3);
        let mut split = sum(b);
        split.merge(sum(a));
        assert_eq!(forward, split);
        let float_fwd: f64 = terms.iter().sum();
        let float_rev: f64 = rev.iter().sum();
        assert_ne!(float_fwd.to_bits(), float_rev.to_bits(), "a poor test case");
    }

    #[test]
    fn representable_terms_are_kept_exactly() {
        // multiples of 2⁻⁸⁰ below 2⁴⁷ are exact, and so is their sum
        let s = sum(&[0.5, 0.25, 1024.0, -3.0, 2f64.powi(-80)]);
        assert_eq!(s.value().to_bits(), (1021.75 + 2f64.powi(-80)).to_bits());
        assert_eq!(sum(&[1e-3]).value().to_bits(), 1e-3f64.to_bits());
    }

    #[test]
    fn the_bit_conversion_is_the_scaled_rounded_cast() {
        let reference = |x: f64| (x * SCALE).round() as i128;
        let mut cases = vec![
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            5e-324,
            2f64.powi(-81),
            -2f64.powi(-81),
            3.0 * 2f64.powi(-82),
            2f64.powi(-80),
            1.5 * 2f64.powi(-80),
            -2.5 * 2f64.powi(-80),
            1.0,
            -1.0 / 3.0,
            2f64.powi(46) * 1.999,
            2f64.powi(47),
            -2f64.powi(47),
            2f64.powi(200),
            -2f64.powi(200),
            f64::MAX,
            f64::MIN,
        ];
        let mut state = 0x2545_f491_4f6c_dd1du64;
        for _ in 0..100_000 {
            // xorshift bits: every exponent and mantissa pattern
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let x = f64::from_bits(state);
            if x.is_finite() {
                cases.push(x);
                cases.push(x * 2f64.powi(-((state % 200) as i32)));
            }
        }
        for x in cases {
            assert_eq!(to_fixed(x), reference(x), "{x:e}");
        }
    }

    #[test]
    fn a_non_finite_term_makes_the_total_nan() {
        assert!(sum(&[1.0, f64::INFINITY]).value().is_nan());
        assert!(sum(&[f64::NAN]).value().is_nan());
    }

    #[test]
    fn bytes_round_trip() {
        let s = sum(&[-123.456, 7e-20]);
        let mut b = Vec::new();
        s.to_bytes(&mut b);
        assert_eq!(b.len(), EXACT_SUM_BYTES);
        assert_eq!(ExactSum::from_bytes(&b), Some(s));
        assert_eq!(ExactSum::from_bytes(&b[..5]), None);
    }
}
