//! Oliver–Pharr analysis of one curve (Oliver & Pharr 1992; ISO 14577-1; paper Eqs. 1–2;
//! `docs/indentation.md §"Oliver–Pharr"`).
//!
//! 1. Unloading power law P = B (h − h_f)^m fitted on P ∈ [p_lo, p_hi]·P_max
//!    ([`crate::power_law_fit`]); h_max, P_max read at the start of unloading.
//! 2. S = dP/dh = B m (h − h_f)^(m−1) at h_max (ISO) or at P = 0.98 P_max (paper's wording).
//! 3. h_c = h_max − ε P_max/S, ε = 0.75 (Berkovich; Oliver & Pharr 1992).
//! 4. A_c = A(h_c) ([`crate::area_function`]); E_r = √π S / (2 β √A_c) (Oliver & Pharr 1992;
//!    paper Eq. 1 with β = 1).
//! 5. M = [1/E_r − (1 − ν_i²)/E_i]⁻¹ (paper Eq. 1), E = (1 − ν²) M, H = P_max/A_c (Eq. 2).
//! 6. Standard uncertainties of S, M, H, E from the fit's covariance ([`Uncertainty`]).

use crate::area_function::AreaFunction;
use crate::corrections::{drift_rate_from_hold, remove_drift, remove_frame_compliance};
use crate::curve::IndentationCurve;
use crate::error::{IndentationError, Result};
use crate::power_law_fit::{PowerLawFit, fit_power_law};
use crate::segment::SegmentSource;
use mesodem_core::checks::{at_least, finite, in_open, non_negative, positive};
use mesodem_core::{Interval, InvalidValue};
use serde::{Deserialize, Serialize};

/// Where the unloading stiffness is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum StiffnessAt {
    /// At h_max, P_max (Oliver & Pharr 1992; ISO 14577-1; default).
    MaxLoad,
    /// At the depth where the fitted law carries this fraction of P_max (paper: 0.98, Yang et
    /// al. 2026, §2.2.2).
    FractionOfMaxLoad(f64),
}

/// Elastic constants of the indenter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct IndenterElasticity {
    /// Young's modulus E_i (Pa).
    pub youngs_modulus: f64,
    /// Poisson's ratio ν_i.
    pub poisson_ratio: f64,
}

impl IndenterElasticity {
    /// Diamond, E_i = 1141 GPa, ν_i = 0.07 (Oliver & Pharr 1992).
    pub const DIAMOND: Self = Self {
        youngs_modulus: 1141e9,
        poisson_ratio: 0.07,
    };
}

impl Default for IndenterElasticity {
    fn default() -> Self {
        Self::DIAMOND
    }
}

/// Thermal-drift correction of the depth channel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum ThermalDrift {
    /// No correction (default; e.g. Anton Paar MCT data already referenced to the surface).
    Off,
    /// Rate from the curve's thermal-drift hold segment.
    FromDriftHold,
    /// A known rate (m/s).
    Rate(f64),
}

/// Settings of the Oliver–Pharr analysis; check them with [`OliverPharrParams::validate`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OliverPharrParams {
    /// Unloading fit window as fractions of P_max (default 0.40–0.98, the OEFPIL defaults;
    /// ISO 14577-1 20–98 % as OEFPIL quotes it).
    pub fit_window: (f64, f64),
    /// Where S is evaluated (default at P_max).
    pub stiffness_at: StiffnessAt,
    /// Geometry factor ε of h_c = h_max − ε P_max/S (default 0.75, Berkovich; Oliver & Pharr
    /// 1992).
    pub epsilon: f64,
    /// Correction factor β of E_r = √π S/(2 β √A) (Oliver & Pharr 1992; default 1, as in the
    /// paper's Eq. 1).
    pub beta: f64,
    /// Indenter elastic constants (default diamond).
    pub indenter: IndenterElasticity,
    /// Sample Poisson ratio for E = (1 − ν²) M; `None` leaves E out.
    pub sample_poisson_ratio: Option<f64>,
    /// Thermal-drift correction (default off).
    pub thermal_drift: ThermalDrift,
    /// Frame compliance C_f (m/N), 0 = off (default).
    pub frame_compliance: f64,
    /// Least number of points in the fit window (default 5).
    pub min_fit_points: usize,
}

impl Default for OliverPharrParams {
    fn default() -> Self {
        Self {
            fit_window: (0.40, 0.98),
            stiffness_at: StiffnessAt::MaxLoad,
            epsilon: 0.75,
            beta: 1.0,
            indenter: IndenterElasticity::DIAMOND,
            sample_poisson_ratio: None,
            thermal_drift: ThermalDrift::Off,
            frame_compliance: 0.0,
            min_fit_points: 5,
        }
    }
}

impl OliverPharrParams {
    /// Sets the fit window from a list `[lo, hi]` (as a command line gives it, e.g.
    /// `--fit-window 0.4,0.98`) and checks every field.
    pub fn with_fit_window(self, window: &[f64]) -> Result<Self> {
        let &[lo, hi] = window else {
            // two fractions of P_max, lo,hi
            return Err(InvalidValue {
                name: "fit window (number of values)",
                value: window.len() as f64,
                range: Interval::closed(2.0, 2.0),
            }
            .into());
        };
        let p = Self {
            fit_window: (lo, hi),
            ..self
        };
        p.validate()?;
        Ok(p)
    }

    /// Checks every field against its admissible range.
    pub fn validate(&self) -> Result<()> {
        let (lo, hi) = self.fit_window;
        in_open("fit_window.0", lo, 0.0, 1.0)?;
        InvalidValue::check("fit_window.1", hi, Interval::open_closed(lo, 1.0))?;
        if let StiffnessAt::FractionOfMaxLoad(f) = self.stiffness_at {
            in_open("stiffness_at fraction", f, 0.0, 1.0 + 1e-12)?;
        }
        in_open("epsilon", self.epsilon, 0.0, 2.0)?;
        positive("beta", self.beta)?;
        positive("indenter.youngs_modulus", self.indenter.youngs_modulus)?;
        in_open(
            "indenter.poisson_ratio",
            self.indenter.poisson_ratio,
            -1.0,
            0.5,
        )?;
        if let Some(nu) = self.sample_poisson_ratio {
            in_open("sample_poisson_ratio", nu, -1.0, 0.5)?;
        }
        if let ThermalDrift::Rate(r) = self.thermal_drift {
            finite("drift rate", r)?;
        }
        non_negative("frame_compliance", self.frame_compliance)?;
        at_least("min_fit_points", self.min_fit_points as f64, 4.0)?;
        Ok(())
    }
}

/// Oliver–Pharr results for one curve (SI).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OliverPharrResult {
    /// P_max at the start of unloading (N).
    pub p_max: f64,
    /// h_max at the start of unloading, after corrections (m).
    pub h_max: f64,
    /// The unloading fit.
    pub fit: PowerLawFit,
    /// Unloading stiffness S (N/m).
    pub stiffness: f64,
    /// Contact depth h_c (m).
    pub contact_depth: f64,
    /// Projected contact area A_c (m²).
    pub contact_area: f64,
    /// Reduced modulus E_r (Pa).
    pub reduced_modulus: f64,
    /// Indentation modulus M = [1/E_r − (1 − ν_i²)/E_i]⁻¹ (Pa), paper Eq. 1 (Yang et al. 2026).
    pub indentation_modulus: f64,
    /// Young's modulus E = (1 − ν²) M for the given sample ν (Pa).
    pub youngs_modulus: Option<f64>,
    /// Hardness H = P_max/A_c (Pa; Oliver & Pharr 1992; paper Eq. 2).
    pub hardness: f64,
    /// Thermal drift rate removed (m/s), if any.
    pub drift_rate: Option<f64>,
    /// The fit window actually used: the loads of its lowest and highest point as fractions
    /// of P_max (inside the requested window; the number of points is `fit.points`).
    pub fit_window_used: (f64, f64),
    /// Standard uncertainties from the unloading fit ([`Uncertainty`]).
    pub uncertainty: Uncertainty,
    /// Number of load–unload cycles in the curve ([`IndentationCurve::cycles`]); the analysis
    /// uses the last unloading from the peak.
    pub cycles: usize,
    /// Where the curve's segments came from.
    pub segment_source: SegmentSource,
}

/// Standard uncertainties (one standard deviation) of S, M, H and E from the covariance of the
/// unloading fit, by linear propagation (GUM, JCGM 100:2008 §5.1). With P_max, h_max, ε, β
/// and the area function held exact, every result depends on the fit through S alone:
///
/// - dh_c/dS = ε P_max/S², dA/dS = A'(h_c)·dh_c/dS, dH/dS = −(P_max/A²)·dA/dS;
/// - dE_r/dS = E_r (1/S − (dA/dS)/(2A)), dM/dE_r = (M/E_r)² (from paper Eq. 1);
/// - u(X) = |dX/dS|·u(S), u(E) = (1 − ν²) u(M).
///
/// Not included: the noise of the single samples read as P_max and h_max, the area-function
/// calibration, frame compliance and drift corrections. `None` when the fit has no covariance
/// (fewer than 4 points or a singular Jacobian).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Uncertainty {
    /// u(S) (N/m).
    pub stiffness: Option<f64>,
    /// u(M) (Pa).
    pub indentation_modulus: Option<f64>,
    /// u(H) (Pa).
    pub hardness: Option<f64>,
    /// u(E) (Pa), when a sample Poisson ratio is given.
    pub youngs_modulus: Option<f64>,
}

/// M from E_r: [1/E_r − (1 − ν_i²)/E_i]⁻¹ (Yang et al. 2026, Eq. 1; Oliver & Pharr 1992).
pub fn indentation_modulus(reduced_modulus: f64, indenter: &IndenterElasticity) -> Result<f64> {
    let inv =
        1.0 / reduced_modulus - (1.0 - indenter.poisson_ratio.powi(2)) / indenter.youngs_modulus;
    if inv > 0.0 {
        Ok(1.0 / inv)
    } else {
        Err(IndentationError::ModulusAboveIndenter {
            reduced_modulus,
            indenter_limit: indenter.youngs_modulus / (1.0 - indenter.poisson_ratio.powi(2)),
        })
    }
}

/// E_r from the sample's E and ν: 1/E_r = (1 − ν²)/E + (1 − ν_i²)/E_i (paper Eq. 1 solved
/// for E_r; Oliver & Pharr 1992 Eq. 2), for building test curves of a prescribed E.
pub fn reduced_modulus_for(young: f64, poisson: f64, indenter: &IndenterElasticity) -> f64 {
    1.0 / ((1.0 - poisson * poisson) / young
        + (1.0 - indenter.poisson_ratio.powi(2)) / indenter.youngs_modulus)
}

/// Runs the analysis of the module doc on one curve.
///
/// The unloading analysed is the last one from the peak
/// ([`IndentationCurve::unloading_from_peak`]), so a multi-cycle test gives its final
/// unloading; `cycles` in the result says how many there were.
///
/// Failures name their reason: no unloading segment or too few points in the fit window
/// ([`IndentationError::NoUsableUnloading`], listing the segments and what would fix it), m ∉ (1, 2],
/// h_f ≥ h_max, h_c ≤ 0, E_r above the indenter's modulus, missing drift hold or time channel.
pub fn oliver_pharr<A: AreaFunction + ?Sized>(
    curve: &IndentationCurve,
    area: &A,
    params: &OliverPharrParams,
) -> Result<OliverPharrResult> {
    params.validate()?;
    let (lo, hi) = params.fit_window;
    let unusable =
        |unloading_points: usize, window_points: usize| IndentationError::NoUsableUnloading {
            file: None,
            segments: curve.segments.clone(),
            segment_source: curve.segment_source,
            unloading_points,
            window_points,
            required: params.min_fit_points,
            fit_window: (lo, hi),
        };
    let unload = curve.unloading_from_peak().ok_or_else(|| unusable(0, 0))?;
    let mut depth = curve.depth.clone();
    if params.frame_compliance > 0.0 {
        remove_frame_compliance(&mut depth, &curve.load, params.frame_compliance);
    }
    let drift_rate = match params.thermal_drift {
        ThermalDrift::Off => None,
        ThermalDrift::FromDriftHold => Some(drift_rate_from_hold(&depth, curve)?),
        ThermalDrift::Rate(r) => Some(r),
    };
    if let Some(rate) = drift_rate {
        let t = curve.time.as_ref().ok_or(IndentationError::MissingTime {
            what: "thermal-drift correction",
        })?;
        remove_drift(&mut depth, t, rate);
    }
    let p_max = curve.load[unload.start];
    let h_max = depth[unload.start];
    if !(p_max > 0.0) {
        return Err(IndentationError::NonPositiveLoad { p_max });
    }
    let (mut wh, mut wp) = (Vec::new(), Vec::new());
    let window = depth[unload.start..unload.end]
        .iter()
        .zip(&curve.load[unload.start..unload.end]);
    for (&h, &p) in window {
        let y = p / p_max;
        if y >= lo && y <= hi {
            wh.push(h);
            wp.push(p);
        }
    }
    if wh.len() < params.min_fit_points {
        return Err(unusable(unload.end - unload.start, wh.len()));
    }
    let fit_window_used = wp
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &p| {
            (a.min(p / p_max), b.max(p / p_max))
        });
    let fit = fit_power_law(&wh, &wp, h_max, p_max)?;
    if !(fit.m > 1.0 && fit.m <= 2.0) {
        return Err(IndentationError::ExponentOutOfRange { m: fit.m });
    }
    if !(fit.h_f < h_max) {
        return Err(IndentationError::FinalDepthNotBelowMax {
            h_f: fit.h_f,
            h_max,
        });
    }
    let (stiffness, u_stiffness) = match params.stiffness_at {
        StiffnessAt::MaxLoad => (
            fit.slope_at_depth(h_max),
            fit.slope_uncertainty_at_depth(h_max),
        ),
        StiffnessAt::FractionOfMaxLoad(f) => (
            fit.slope_at_depth(fit.depth_at_load(f * p_max)),
            fit.slope_uncertainty_at_load(f * p_max),
        ),
    };
    let contact_depth = h_max - params.epsilon * p_max / stiffness;
    if !(contact_depth > 0.0) {
        return Err(IndentationError::NonPositiveContactDepth { h_c: contact_depth });
    }
    let contact_area = area.area(contact_depth);
    let reduced_modulus =
        std::f64::consts::PI.sqrt() * stiffness / (2.0 * params.beta * contact_area.sqrt());
    let indentation_modulus = indentation_modulus(reduced_modulus, &params.indenter)?;
    let hardness = p_max / contact_area;
    // Sensitivities to S (see `Uncertainty`).
    let da_ds = area.slope(contact_depth) * params.epsilon * p_max / (stiffness * stiffness);
    let dm_ds = (indentation_modulus / reduced_modulus).powi(2)
        * reduced_modulus
        * (1.0 / stiffness - da_ds / (2.0 * contact_area));
    let dh_ds = -hardness / contact_area * da_ds;
    let u_modulus = u_stiffness.map(|u| dm_ds.abs() * u);
    let uncertainty = Uncertainty {
        stiffness: u_stiffness,
        indentation_modulus: u_modulus,
        hardness: u_stiffness.map(|u| dh_ds.abs() * u),
        youngs_modulus: params
            .sample_poisson_ratio
            .and_then(|nu| u_modulus.map(|u| (1.0 - nu * nu) * u)),
    };
    Ok(OliverPharrResult {
        p_max,
        h_max,
        fit,
        stiffness,
        contact_depth,
        contact_area,
        reduced_modulus,
        indentation_modulus,
        youngs_modulus: params
            .sample_poisson_ratio
            .map(|nu| (1.0 - nu * nu) * indentation_modulus),
        hardness,
        drift_rate,
        fit_window_used,
        uncertainty,
        cycles: curve.cycles(),
        segment_source: curve.segment_source,
    })
}
