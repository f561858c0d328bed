//! Synthetic indentation curves with known properties, for tests, examples and benchmarks.
//!
//! Construction (the inverse of [`crate::oliver_pharr()`], Oliver & Pharr 1992): A_c = P_max/H,
//! h_c = A⁻¹(A_c), S = 2β E_r √A_c/√π, h_max = h_c + ε P_max/S, and the unloading law
//! P = B (h − h_f)^m with h_max − h_f = m P_max/S and B = P_max/(h_max − h_f)^m, so that S = dP/dh
//! at h_max exactly. Loading follows Kick's law P ∝ h² (Kick 1885) up to (1 − creep)·h_max, the
//! hold creeps to h_max at constant load, unloading is sampled uniformly in depth, an optional
//! thermal-drift hold keeps the load constant. Measured depth = true depth + C_f·P + ḣ_drift·t +
//! noise.

use crate::area_function::AreaFunction;
use crate::curve::IndentationCurve;
use crate::error::{IndentationError, Result};
use crate::segment::SegmentKind;
use mesodem_core::checks::{at_least, positive};
use mesodem_core::{Interval, InvalidValue};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

/// A sudden depth jump at constant load during loading (pop-in, pore collapse).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PopIn {
    /// Load at the jump as a fraction of P_max.
    pub load_fraction: f64,
    /// Size of the depth jump (m).
    pub depth_jump: f64,
}

/// Settings of [`synthetic_curve`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SyntheticCurveParams {
    /// True reduced modulus E_r (Pa).
    pub reduced_modulus: f64,
    /// True hardness H (Pa).
    pub hardness: f64,
    /// Unloading exponent m.
    pub unloading_exponent: f64,
    /// Peak load (N).
    pub p_max: f64,
    /// ε used to place h_max (0.75).
    pub epsilon: f64,
    /// β used to compute S (1).
    pub beta: f64,
    /// Samples on loading.
    pub loading_points: usize,
    /// Samples in the hold at peak (≥ 1).
    pub hold_points: usize,
    /// Samples on unloading.
    pub unloading_points: usize,
    /// Samples in the thermal-drift hold (0 = none).
    pub drift_hold_points: usize,
    /// Load of the drift hold as a fraction of P_max (unloading ends there when there is one).
    pub drift_hold_load_fraction: f64,
    /// Depth crept during the hold, as a fraction of h_max.
    pub creep_fraction: f64,
    /// Sampling interval (s).
    pub sample_interval: f64,
    /// Thermal drift rate added to the depth (m/s).
    pub drift_rate: f64,
    /// Frame compliance added to the depth (m/N).
    pub frame_compliance: f64,
    /// Standard deviation of Gaussian depth noise (m).
    pub depth_noise: f64,
    /// Standard deviation of Gaussian load noise (N).
    pub load_noise: f64,
    /// Optional pop-in on loading.
    pub pop_in: Option<PopIn>,
    /// RNG seed (ChaCha8).
    pub seed: u64,
}

impl Default for SyntheticCurveParams {
    /// A paper-like indent: E_r 31 GPa, H 0.865 GPa, m 1.4, P_max 7.5 N (h_max ≈ 19 µm), 15 Hz.
    fn default() -> Self {
        Self {
            reduced_modulus: 31e9,
            hardness: 0.865e9,
            unloading_exponent: 1.4,
            p_max: 7.5,
            epsilon: 0.75,
            beta: 1.0,
            loading_points: 400,
            hold_points: 45,
            unloading_points: 300,
            drift_hold_points: 0,
            drift_hold_load_fraction: 0.1,
            creep_fraction: 0.005,
            sample_interval: 1.0 / 15.0,
            drift_rate: 0.0,
            frame_compliance: 0.0,
            depth_noise: 0.0,
            load_noise: 0.0,
            pop_in: None,
            seed: 1,
        }
    }
}

impl SyntheticCurveParams {
    /// The segment each sample belongs to by construction, as an instrument labels it:
    /// `loading_points` loading, `hold_points` hold (the last one at h_max, P_max),
    /// `unloading_points` unloading, `drift_hold_points` thermal-drift hold.
    pub fn sample_kinds(&self) -> Vec<SegmentKind> {
        [
            (SegmentKind::Loading, self.loading_points),
            (SegmentKind::Hold, self.hold_points),
            (SegmentKind::Unloading, self.unloading_points),
            (SegmentKind::ThermalDriftHold, self.drift_hold_points),
        ]
        .into_iter()
        .flat_map(|(k, n)| std::iter::repeat_n(k, n))
        .collect()
    }
}

/// The exact values behind a synthetic curve (true depth, without drift/compliance/noise).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SyntheticTruth {
    /// h_max (m).
    pub h_max: f64,
    /// h_f (m).
    pub h_f: f64,
    /// B (N/m^m).
    pub b: f64,
    /// S at h_max (N/m).
    pub stiffness: f64,
    /// h_c (m).
    pub contact_depth: f64,
    /// A_c (m²).
    pub contact_area: f64,
}

/// Builds a curve from known properties (see the module doc).
pub fn synthetic_curve<A: AreaFunction + ?Sized>(
    params: &SyntheticCurveParams,
    area: &A,
) -> Result<(IndentationCurve, SyntheticTruth)> {
    let q = params;
    positive("reduced_modulus", q.reduced_modulus)?;
    positive("hardness", q.hardness)?;
    positive("p_max", q.p_max)?;
    positive("sample_interval", q.sample_interval)?;
    // points per segment: hold ≥ 1, loading and unloading ≥ 4
    for (name, points, least) in [
        ("hold_points", q.hold_points, 1.0),
        ("loading_points", q.loading_points, 4.0),
        ("unloading_points", q.unloading_points, 4.0),
    ] {
        at_least(name, points as f64, least)?;
    }
    let m = q.unloading_exponent;
    let contact_area = q.p_max / q.hardness;
    let contact_depth = area.contact_depth_for_area(contact_area);
    let stiffness =
        2.0 * q.beta * q.reduced_modulus * contact_area.sqrt() / std::f64::consts::PI.sqrt();
    let h_max = contact_depth + q.epsilon * q.p_max / stiffness;
    let h_f = h_max - m * q.p_max / stiffness;
    if !(h_f > 0.0) {
        // small enough that h_f = h_max − m·P_max/S > 0
        return Err(InvalidValue {
            name: "unloading_exponent",
            value: m,
            range: Interval::open(f64::NEG_INFINITY, h_max * stiffness / q.p_max),
        }
        .into());
    }
    let b = q.p_max / (h_max - h_f).powf(m);
    let h_load = h_max * (1.0 - q.creep_fraction);
    let (mut h, mut p) = (Vec::new(), Vec::new());
    for i in 0..q.loading_points {
        let x = i as f64 / q.loading_points as f64;
        let load = q.p_max * x * x;
        let mut depth = h_load * x;
        if let Some(pi) = q.pop_in
            && load <= pi.load_fraction * q.p_max
        {
            depth -= pi.depth_jump;
        }
        h.push(depth.max(0.0));
        p.push(load);
    }
    for j in 0..q.hold_points {
        let f = (j + 1) as f64 / q.hold_points as f64;
        h.push(h_load + (h_max - h_load) * f);
        p.push(q.p_max);
    }
    let p_end = if q.drift_hold_points > 0 {
        q.drift_hold_load_fraction * q.p_max
    } else {
        0.0
    };
    let h_end = h_f + (p_end / b).powf(1.0 / m);
    for j in 1..=q.unloading_points {
        let d = h_max - (h_max - h_end) * j as f64 / q.unloading_points as f64;
        h.push(d);
        p.push(b * (d - h_f).max(0.0).powf(m));
    }
    for _ in 0..q.drift_hold_points {
        h.push(h_end);
        p.push(p_end);
    }
    let t: Vec<f64> = (0..h.len()).map(|k| k as f64 * q.sample_interval).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(q.seed);
    let nh = Normal::new(0.0, q.depth_noise.max(0.0)).map_err(|_| InvalidValue {
        name: "depth_noise",
        value: q.depth_noise,
        range: Interval::NON_NEGATIVE,
    })?;
    let np = Normal::new(0.0, q.load_noise.max(0.0)).map_err(|_| InvalidValue {
        name: "load_noise",
        value: q.load_noise,
        range: Interval::NON_NEGATIVE,
    })?;
    for k in 0..h.len() {
        h[k] += q.frame_compliance * p[k] + q.drift_rate * t[k] + nh.sample(&mut rng);
        p[k] += np.sample(&mut rng);
    }
    let curve = IndentationCurve::new(h, p, Some(t))?;
    Ok((
        curve,
        SyntheticTruth {
            h_max,
            h_f,
            b,
            stiffness,
            contact_depth,
            contact_area,
        },
    ))
}

/// Writes a curve as an Anton Paar–style export: `Pd [µm];Fn [mN];Time [s]`, decimal comma.
pub fn curve_to_text(curve: &IndentationCurve) -> String {
    let mut s =
        String::from("Synthetic indentation (mesodem-indentation)\nPd [µm];Fn [mN];Time [s]\n");
    for i in 0..curve.len() {
        let t = curve.time.as_ref().map_or(i as f64, |t| t[i]);
        s.push_str(
            &format!(
                "{:.9};{:.9};{:.4}\n",
                curve.depth[i] * 1e6,
                curve.load[i] * 1e3,
                t
            )
            .replace('.', ","),
        );
    }
    s
}

/// Fills `dir` with a seeded 10 × 10 grid of synthetic curves drawn from the microporomechanics
/// model: η_n ~ U(0.70, 0.80), m_s = 64 GPa (mean M ≈ 32 GPa as in paper Table 3), c_s = 150 MPa,
/// α = 0.3 with the reconstructed SCS hardness scaling, ν_s = 0.2; five indents carry a pop-in.
/// Returns the number of files written.
pub fn write_synthetic_grid(dir: &std::path::Path, seed: u64) -> Result<usize> {
    use crate::elastic_scaling::{PorousScheme, pi_m};
    use crate::hardness_scaling::{HardnessCoefficients, HardnessScaling};
    use rand::Rng;
    let sc = HardnessCoefficients::reconstruction(PorousScheme::SelfConsistent);
    let (m_s, alpha) = (64e9, 0.3);
    let h_s = 150e6 * sc.h_s_over_c_s(alpha);
    let ind = crate::oliver_pharr::IndenterElasticity::DIAMOND;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    std::fs::create_dir_all(dir).map_err(|e| IndentationError::Io {
        path: dir.display().to_string(),
        message: e.to_string(),
    })?;
    for k in 0..100 {
        let eta: f64 = rng.gen_range(0.70..0.80);
        let m = m_s * pi_m(PorousScheme::SelfConsistent, 0.2, eta);
        let e_r = 1.0 / (1.0 / m + (1.0 - ind.poisson_ratio.powi(2)) / ind.youngs_modulus);
        let p = SyntheticCurveParams {
            reduced_modulus: e_r,
            hardness: h_s * sc.pi_h(alpha, eta),
            unloading_exponent: rng.gen_range(1.3..1.6),
            depth_noise: 0.25e-9,
            load_noise: 0.25e-3,
            pop_in: (k % 20 == 7).then_some(PopIn {
                load_fraction: rng.gen_range(0.3..0.8),
                depth_jump: 300e-9,
            }),
            seed: seed.wrapping_mul(1000) + k,
            ..Default::default()
        };
        let (curve, _) = synthetic_curve(&p, &crate::area_function::IdealBerkovich)?;
        let path = dir.join(format!("indent_{:02}_{:02}.csv", k / 10, k % 10));
        crate::grid_analysis::write_text(&path, &curve_to_text(&curve))?;
    }
    Ok(100)
}
