//! Grid statistics: mean and sample standard deviation of M and H over the accepted indents
//! (paper Table 3 reports mean ± standard deviation over about 95 of 100 indents).

use serde::{Deserialize, Serialize};

/// Mean and sample standard deviation (n − 1 denominator) of a set of values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MeanStd {
    /// Arithmetic mean.
    pub mean: f64,
    /// Sample standard deviation (0 for a single value).
    pub std: f64,
    /// Number of values.
    pub count: usize,
}

impl MeanStd {
    /// Of `values`; `None` when empty. Two-pass formula.
    pub fn of(values: &[f64]) -> Option<Self> {
        let n = values.len();
        if n == 0 {
            return None;
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        let ss: f64 = values.iter().map(|v| (v - mean).powi(2)).sum();
        let std = if n > 1 {
            (ss / (n - 1) as f64).sqrt()
        } else {
            0.0
        };
        Some(Self {
            mean,
            std,
            count: n,
        })
    }
}

/// Summary of a grid of indents.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GridStatistics {
    /// Indentation modulus M over accepted indents (Pa).
    pub indentation_modulus: Option<MeanStd>,
    /// Hardness H over accepted indents (Pa).
    pub hardness: Option<MeanStd>,
    /// Indents accepted.
    pub accepted: usize,
    /// Indents rejected (quality control or failed analysis).
    pub rejected: usize,
}

impl GridStatistics {
    /// From the accepted (M, H) pairs and the number rejected.
    pub fn new(accepted: &[(f64, f64)], rejected: usize) -> Self {
        let m: Vec<f64> = accepted.iter().map(|p| p.0).collect();
        let h: Vec<f64> = accepted.iter().map(|p| p.1).collect();
        Self {
            indentation_modulus: MeanStd::of(&m),
            hardness: MeanStd::of(&h),
            accepted: accepted.len(),
            rejected,
        }
    }

    /// Fraction of indents discarded.
    pub fn discarded_fraction(&self) -> f64 {
        let n = self.accepted + self.rejected;
        if n == 0 {
            0.0
        } else {
            self.rejected as f64 / n as f64
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_std_known_values() {
        let s = MeanStd::of(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]).unwrap();
        assert!((s.mean - 5.0).abs() < 1e-15);
        assert!((s.std - (32.0_f64 / 7.0).sqrt()).abs() < 1e-14);
        assert!(MeanStd::of(&[]).is_none());
    }
}
