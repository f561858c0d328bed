//! Strength envelopes from confined peaks (σ₃, σ₁): Mohr–Coulomb with confidence intervals
//! for c and φ, and Hoek–Brown for intact rock for comparison.
//!
//! ## Mohr–Coulomb
//!
//! In principal stresses (compression positive) the Mohr–Coulomb criterion τ = c + σ tan φ is
//! the straight line (Jaeger, Cook & Zimmerman 2007, *Fundamentals of Rock Mechanics*, 4th ed.,
//! ch. 4)
//!
//! ```text
//! σ₁ = q + k·σ₃,   k = (1 + sin φ)/(1 − sin φ),   q = 2c·cos φ/(1 − sin φ) = 2c·√k
//! ```
//!
//! so a least-squares line through the points gives k and q, and then
//! sin φ = (k − 1)/(k + 1) and c = q/(2√k). The line's standard errors (n points, x̄ the mean
//! σ₃, S_xx = Σ(σ₃ − x̄)², s² = Σ residual²/(n − 2)) are
//! se(k)² = s²/S_xx, se(q)² = s²(1/n + x̄²/S_xx), cov(q, k) = −x̄·s²/S_xx (Draper & Smith 1998,
//! *Applied Regression Analysis*, 3rd ed., ch. 1). They carry over to φ and c by the delta
//! method (first-order propagation):
//!
//! ```text
//! dφ/dk = 1/((k + 1)√k),   ∂c/∂q = 1/(2√k),   ∂c/∂k = −q/(4k^{3/2}),
//! se(c)² = (∂c/∂q)² se(q)² + (∂c/∂k)² se(k)² + 2 (∂c/∂q)(∂c/∂k) cov(q, k)
//! ```
//!
//! and each interval is the estimate ± t_{(1+γ)/2, n−2}·se (Student's t, γ the confidence).
//! With two points the line is exact and there is no interval.
//!
//! ## Hoek–Brown
//!
//! For intact rock (s = 1, a = ½) the Hoek–Brown criterion is σ₁ = σ₃ + σ_c·√(m·σ₃/σ_c + 1)
//! (Hoek & Brown 1997, Int J Rock Mech Min Sci 34:1165). Squared it is linear in σ₃,
//! (σ₁ − σ₃)² = m·σ_c·σ₃ + σ_c², and Hoek & Brown (1997) fit σ_c and m by least
//! squares on that form: intercept σ_c², slope m·σ_c. It needs three points (one to spare
//! for the residual).

use mesodem_core::InvalidValue;
use mesodem_core::checks::in_open;
use serde::{Deserialize, Serialize};

use crate::student_t;

/// Why an envelope cannot be fitted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EnvelopeError {
    /// Fewer points than the envelope needs.
    #[error("the {envelope} envelope needs at least {needed} (σ3, σ1) points, got {got}")]
    TooFewPoints {
        /// `"Mohr–Coulomb"` or `"Hoek–Brown"`.
        envelope: &'static str,
        /// Points needed.
        needed: usize,
        /// Points given.
        got: usize,
    },
    /// A point is not finite, or its σ₁ lies below its σ₃.
    #[error("point {index}: (σ3, σ1) = ({sigma3}, {sigma1}) Pa; both must be finite with σ1 ≥ σ3")]
    InvalidPoint {
        /// Index of the point.
        index: usize,
        /// Its σ₃ (Pa).
        sigma3: f64,
        /// Its σ₁ (Pa).
        sigma1: f64,
    },
    /// Every point has the same σ₃: the slope is undetermined.
    #[error("every point has σ3 = {sigma3} Pa: at least two confining stresses are needed")]
    OneConfinement {
        /// The common σ₃ (Pa).
        sigma3: f64,
    },
    /// The fit exists but is not a material of that envelope (φ ≤ 0, c ≤ 0, σ_c² ≤ 0, m ≤ 0).
    #[error("the fitted {what} of the {envelope} envelope is {value}, must be > {limit}")]
    NonPhysical {
        /// `"Mohr–Coulomb"` or `"Hoek–Brown"`.
        envelope: &'static str,
        /// The fitted quantity.
        what: &'static str,
        /// Its value.
        value: f64,
        /// The bound it must exceed.
        limit: f64,
    },
    /// The confidence level lies outside (0, 1).
    #[error(transparent)]
    Invalid(#[from] InvalidValue),
}

/// A least-squares line y = a + b·x with its standard errors (`None` with two points).
struct Line {
    a: f64,
    b: f64,
    /// (se(a), se(b), cov(a, b), s) and the degrees of freedom n − 2, when n > 2.
    errors: Option<(f64, f64, f64, f64, f64)>,
}

/// The least-squares line of `y(point)` on σ₃ over `points`, after the checks both envelopes
/// make: at least `needed` points, each finite with σ₁ ≥ σ₃.
fn fit_points(
    points: &[[f64; 2]],
    envelope: &'static str,
    needed: usize,
    y: impl Fn(&[f64; 2]) -> f64,
) -> Result<Line, EnvelopeError> {
    if points.len() < needed {
        return Err(EnvelopeError::TooFewPoints {
            envelope,
            needed,
            got: points.len(),
        });
    }
    check_points(points)?;
    let x: Vec<f64> = points.iter().map(|p| p[0]).collect();
    let y: Vec<f64> = points.iter().map(y).collect();
    fit_line(&x, &y)
}

fn check_points(points: &[[f64; 2]]) -> Result<(), EnvelopeError> {
    for (index, &[sigma3, sigma1]) in points.iter().enumerate() {
        if !(sigma3.is_finite() && sigma1.is_finite() && sigma1 >= sigma3) {
            return Err(EnvelopeError::InvalidPoint {
                index,
                sigma3,
                sigma1,
            });
        }
    }
    Ok(())
}

/// Ordinary least squares of y on x (Draper & Smith 1998, ch. 1).
fn fit_line(x: &[f64], y: &[f64]) -> Result<Line, EnvelopeError> {
    let n = x.len() as f64;
    let mx = x.iter().sum::<f64>() / n;
    let my = y.iter().sum::<f64>() / n;
    let sxx: f64 = x.iter().map(|v| (v - mx) * (v - mx)).sum();
    let sxy: f64 = x.iter().zip(y).map(|(u, v)| (u - mx) * (v - my)).sum();
    let scale = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if sxx <= (1e-12 * scale) * (1e-12 * scale) * n {
        return Err(EnvelopeError::OneConfinement { sigma3: mx });
    }
    let b = sxy / sxx;
    let a = my - b * mx;
    let errors = (x.len() > 2).then(|| {
        let ssr: f64 = x
            .iter()
            .zip(y)
            .map(|(u, v)| (v - a - b * u) * (v - a - b * u))
            .sum();
        let dof = n - 2.0;
        let s2 = ssr / dof;
        (
            (s2 * (1.0 / n + mx * mx / sxx)).sqrt(),
            (s2 / sxx).sqrt(),
            -mx * s2 / sxx,
            s2.sqrt(),
            dof,
        )
    });
    Ok(Line { a, b, errors })
}

/// A Mohr–Coulomb envelope σ₁ = q + k·σ₃ fitted to confined peaks (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MohrCoulombFit {
    /// Points fitted.
    pub points: usize,
    /// Intercept q: the envelope's unconfined strength (Pa).
    pub intercept: f64,
    /// Slope k = (1 + sin φ)/(1 − sin φ) (-).
    pub slope: f64,
    /// Cohesion c = q/(2√k) (Pa).
    pub cohesion: f64,
    /// Friction angle φ = asin((k − 1)/(k + 1)) (rad).
    pub friction_angle: f64,
    /// Confidence level γ of the intervals (-).
    pub confidence: f64,
    /// Standard errors of (q, k) (Pa, -); `None` with two points.
    pub standard_errors: Option<[f64; 2]>,
    /// Residual standard deviation s of σ₁ (Pa); `None` with two points.
    pub residual_sd: Option<f64>,
    /// Interval of c at confidence γ (Pa); `None` with two points.
    pub cohesion_interval: Option<[f64; 2]>,
    /// Interval of φ at confidence γ (rad); `None` with two points.
    pub friction_angle_interval: Option<[f64; 2]>,
}

impl MohrCoulombFit {
    /// σ₁ on the envelope at `sigma3` (Pa).
    #[must_use]
    pub fn strength(&self, sigma3: f64) -> f64 {
        self.intercept + self.slope * sigma3
    }
}

/// Fits the Mohr–Coulomb envelope to the peaks `points` = [σ₃, σ₁] (Pa, compression positive;
/// at least two, with two distinct σ₃) with intervals at confidence `confidence` ∈ (0, 1)
/// (module docs). Errors: too few points, a non-finite point or σ₁ < σ₃, one σ₃ only, or a
/// fit with φ ≤ 0 (k ≤ 1) or c ≤ 0.
pub fn fit_mohr_coulomb(
    points: &[[f64; 2]],
    confidence: f64,
) -> Result<MohrCoulombFit, EnvelopeError> {
    const MC: &str = "Mohr–Coulomb";
    in_open("confidence", confidence, 0.0, 1.0)?;
    let line = fit_points(points, MC, 2, |p| p[1])?;
    let (q, k) = (line.a, line.b);
    let non_physical = |what, value, limit| EnvelopeError::NonPhysical {
        envelope: MC,
        what,
        value,
        limit,
    };
    if k.is_nan() || k <= 1.0 {
        return Err(non_physical("slope k (φ > 0 needs k > 1)", k, 1.0));
    }
    if q.is_nan() || q <= 0.0 {
        return Err(non_physical("intercept q (c > 0 needs q > 0, Pa)", q, 0.0));
    }
    let root = k.sqrt();
    let cohesion = q / (2.0 * root);
    let friction_angle = ((k - 1.0) / (k + 1.0)).asin();
    let mut fit = MohrCoulombFit {
        points: points.len(),
        intercept: q,
        slope: k,
        cohesion,
        friction_angle,
        confidence,
        standard_errors: None,
        residual_sd: None,
        cohesion_interval: None,
        friction_angle_interval: None,
    };
    if let Some((se_q, se_k, cov, s, dof)) = line.errors {
        let t = student_t::quantile(0.5 * (1.0 + confidence), dof);
        let dphi = 1.0 / ((k + 1.0) * root);
        let (dcq, dck) = (1.0 / (2.0 * root), -q / (4.0 * k * root));
        let se_phi = dphi * se_k;
        let var_c = dcq * dcq * se_q * se_q + dck * dck * se_k * se_k + 2.0 * dcq * dck * cov;
        let se_c = var_c.max(0.0).sqrt();
        fit.standard_errors = Some([se_q, se_k]);
        fit.residual_sd = Some(s);
        fit.cohesion_interval = Some([cohesion - t * se_c, cohesion + t * se_c]);
        fit.friction_angle_interval =
            Some([friction_angle - t * se_phi, friction_angle + t * se_phi]);
    }
    Ok(fit)
}

/// A Hoek–Brown envelope of intact rock, σ₁ = σ₃ + σ_c·√(m·σ₃/σ_c + 1) (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HoekBrownFit {
    /// Points fitted.
    pub points: usize,
    /// Uniaxial compressive strength σ_c (Pa).
    pub uniaxial_strength: f64,
    /// Material constant m (-).
    pub m: f64,
    /// Root-mean-square residual of σ₁ over the points (Pa).
    pub rms_residual: f64,
}

impl HoekBrownFit {
    /// σ₁ on the envelope at `sigma3` (Pa); σ₃ where the root's argument is negative (below
    /// the envelope's tensile strength σ_c/m).
    #[must_use]
    pub fn strength(&self, sigma3: f64) -> f64 {
        let c = self.uniaxial_strength;
        sigma3 + c * (self.m * sigma3 / c + 1.0).max(0.0).sqrt()
    }
}

/// Fits the Hoek–Brown envelope of intact rock to the peaks `points` = [σ₃, σ₁] (Pa; at least
/// three, with two distinct σ₃) by least squares on (σ₁ − σ₃)² = m·σ_c·σ₃ + σ_c² (Hoek & Brown
/// 1997). Errors as [`fit_mohr_coulomb`], and a fit with σ_c² ≤ 0 or m ≤ 0.
pub fn fit_hoek_brown(points: &[[f64; 2]]) -> Result<HoekBrownFit, EnvelopeError> {
    const HB: &str = "Hoek–Brown";
    let line = fit_points(points, HB, 3, |p| (p[1] - p[0]) * (p[1] - p[0]))?;
    let non_physical = |what, value| EnvelopeError::NonPhysical {
        envelope: HB,
        what,
        value,
        limit: 0.0,
    };
    if line.a.is_nan() || line.a <= 0.0 {
        return Err(non_physical("intercept σc² (Pa²)", line.a));
    }
    let sigma_c = line.a.sqrt();
    let m = line.b / sigma_c;
    if m.is_nan() || m <= 0.0 {
        return Err(non_physical("constant m", m));
    }
    let mut fit = HoekBrownFit {
        points: points.len(),
        uniaxial_strength: sigma_c,
        m,
        rms_residual: 0.0,
    };
    let ss: f64 = points
        .iter()
        .map(|p| (p[1] - fit.strength(p[0])).powi(2))
        .sum();
    fit.rms_residual = (ss / points.len() as f64).sqrt();
    Ok(fit)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// σ₁ = 2c√k + kσ₃ at the given σ₃.
    fn mohr_coulomb_points(c: f64, phi: f64, sigma3: &[f64]) -> Vec<[f64; 2]> {
        let k = (1.0 + phi.sin()) / (1.0 - phi.sin());
        sigma3
            .iter()
            .map(|&s| [s, 2.0 * c * k.sqrt() + k * s])
            .collect()
    }

    const SIGMA3: [f64; 4] = [0.0, 10e6, 20e6, 40e6];

    #[test]
    fn exact_mohr_coulomb_data_give_c_and_phi_back() {
        let (c, phi) = (30e6, 24.39f64.to_radians());
        let fit = fit_mohr_coulomb(&mohr_coulomb_points(c, phi, &SIGMA3), 0.95).unwrap();
        assert!((fit.cohesion / c - 1.0).abs() < 1e-12, "{fit:?}");
        assert!((fit.friction_angle - phi).abs() < 1e-12);
        // no scatter: the intervals close on the estimates
        let [lo, hi] = fit.cohesion_interval.unwrap();
        assert!((hi - lo) < 1e-6 * c);
        let [lo, hi] = fit.friction_angle_interval.unwrap();
        assert!((hi - lo) < 1e-9);
        // two points: the line is exact, no interval
        let two = fit_mohr_coulomb(&mohr_coulomb_points(c, phi, &SIGMA3[1..3]), 0.95).unwrap();
        assert!((two.friction_angle - phi).abs() < 1e-12);
        assert!(two.cohesion_interval.is_none() && two.residual_sd.is_none());
    }

    /// Standard normal deviates from a seeded xorshift generator (Box–Muller).
    struct Normal(u64);
    impl Normal {
        fn uniform(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        }
        fn next(&mut self) -> f64 {
            let (u, v) = (self.uniform(), self.uniform());
            (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
        }
    }

    #[test]
    fn the_95_percent_intervals_cover_the_truth_about_95_percent_of_the_time() {
        // 4 points (2 degrees of freedom), σ₁ scatter 2 MPa on 100–250 MPa peaks
        let (c, phi) = (40e6, 20f64.to_radians());
        let exact = mohr_coulomb_points(c, phi, &SIGMA3);
        let mut noise = Normal(0x9e37_79b9_7f4a_7c15);
        let trials = 4000;
        let (mut c_in, mut phi_in) = (0, 0);
        for _ in 0..trials {
            let p: Vec<[f64; 2]> = exact
                .iter()
                .map(|&[s3, s1]| [s3, s1 + 2e6 * noise.next()])
                .collect();
            let fit = fit_mohr_coulomb(&p, 0.95).unwrap();
            let [lo, hi] = fit.cohesion_interval.unwrap();
            c_in += usize::from(lo <= c && c <= hi);
            let [lo, hi] = fit.friction_angle_interval.unwrap();
            phi_in += usize::from(lo <= phi && phi <= hi);
        }
        let (fc, fp) = (
            c_in as f64 / f64::from(trials),
            phi_in as f64 / f64::from(trials),
        );
        // binomial sd at 95 %, 4000 trials: 0.34 %; the delta method is first order
        assert!((fc - 0.95).abs() < 0.015, "c coverage {fc}");
        assert!((fp - 0.95).abs() < 0.015, "φ coverage {fp}");
    }

    #[test]
    fn exact_hoek_brown_data_give_sigma_c_and_m_back() {
        let (sc, m) = (150e6, 12.0);
        let p: Vec<[f64; 2]> = SIGMA3
            .iter()
            .map(|&s| [s, s + sc * (m * s / sc + 1.0).sqrt()])
            .collect();
        let fit = fit_hoek_brown(&p).unwrap();
        assert!((fit.uniaxial_strength / sc - 1.0).abs() < 1e-10, "{fit:?}");
        assert!((fit.m / m - 1.0).abs() < 1e-9);
        assert!(fit.rms_residual < 1e-6 * sc);
        assert!((fit.strength(25e6) - (25e6 + sc * (m * 25e6 / sc + 1.0).sqrt())).abs() < 1.0);
    }

    #[test]
    fn too_few_or_degenerate_points_are_typed_errors() {
        let one = [[0.0, 100e6]];
        assert!(matches!(
            fit_mohr_coulomb(&one, 0.95),
            Err(EnvelopeError::TooFewPoints {
                needed: 2,
                got: 1,
                ..
            })
        ));
        let two = [[0.0, 100e6], [10e6, 140e6]];
        assert!(matches!(
            fit_hoek_brown(&two),
            Err(EnvelopeError::TooFewPoints {
                needed: 3,
                got: 2,
                ..
            })
        ));
        let same = [[10e6, 100e6], [10e6, 120e6], [10e6, 110e6]];
        assert!(matches!(
            fit_mohr_coulomb(&same, 0.95),
            Err(EnvelopeError::OneConfinement { .. })
        ));
        assert!(matches!(
            fit_hoek_brown(&same),
            Err(EnvelopeError::OneConfinement { .. })
        ));
        let nan = [[0.0, 100e6], [f64::NAN, 120e6]];
        assert!(matches!(
            fit_mohr_coulomb(&nan, 0.95),
            Err(EnvelopeError::InvalidPoint { index: 1, .. })
        ));
        let below = [[0.0, 100e6], [20e6, 10e6]];
        assert!(matches!(
            fit_mohr_coulomb(&below, 0.95),
            Err(EnvelopeError::InvalidPoint { index: 1, .. })
        ));
        // strength falling with confinement: φ < 0
        let falling = [[0.0, 100e6], [10e6, 105e6], [20e6, 108e6]];
        assert!(matches!(
            fit_mohr_coulomb(&falling, 0.95),
            Err(EnvelopeError::NonPhysical { .. })
        ));
        assert!(matches!(
            fit_mohr_coulomb(&two, 1.0),
            Err(EnvelopeError::Invalid(_))
        ));
    }
}
