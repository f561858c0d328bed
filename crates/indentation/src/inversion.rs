//! Microporomechanics inversion of a grid of (M_n, H_n) (Cariou et al. 2008; Bobko et al.
//! 2011; paper §4.3.1; `docs/indentation.md §"Inversion objective"`).
//!
//! Model: M_n = m_s Π_M(ν_s, η_n), H_n = h_s Π_H(α, η_n), h_s = c_s·(h_s/c_s)(α).
//! Objective (relative residuals; the paper's exact weights are
//! UNCONFIRMED): J = Σ_n (1 − m_s Π_M,n/M_n)² + (1 − h_s Π_H,n/H_n)².
//! Solver (§4.2): scan α on a grid over the scaling's valid range; for each α, block-coordinate
//! descent between the closed-form scales m_s = Σ(Π_M/M)/Σ(Π_M/M)², h_s = Σ(Π_H/H)/Σ(Π_H/H)²
//! and one bounded 1-D search per η_n ∈ (η_0, η_max] (Brent 1973, ch. 5, then Gauss–Newton
//! polish), from two starts (and the previous α's solution). Block-coordinate descent converges
//! only linearly along the valley in which m_s and all η_n move together, so its result is finished
//! by a bounded Levenberg–Marquardt step (Levenberg 1944; Marquardt 1963) on all N + 2 unknowns;
//! the normal matrix is an arrowhead (each η_n couples only to m_s and h_s), solved by a 2×2 Schur
//! complement in O(N). The profile J_min(α) is kept and its best grid point refined by Brent in α.
//! Output: the profile, the admissible family {(α, c_s): J_min(α) ≤ (1 + tol)·J_best + floor} (tol
//! by default the profile-likelihood 95 % level 3.84/(N − 3); Wilks 1938) with Mohr–Coulomb angles
//! in an explicit [`FrictionConvention`], and whether α is identified. Cost: O(grid · sweeps · N ·
//! evaluations per 1-D search).

use crate::brent::brent_minimise;
use crate::elastic_scaling::{PorousScheme, pi_m};
use crate::error::{IndentationError, Result};
use crate::friction::FrictionConvention;
use crate::hardness_scaling::HardnessScaling;
use mesodem_core::checks::{at_least, in_open, positive};
use serde::{Deserialize, Serialize};

/// One indent's measured values (Pa).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct IndentValue {
    /// Indentation modulus M (Pa).
    pub modulus: f64,
    /// Hardness H (Pa).
    pub hardness: f64,
}

/// Settings of [`invert`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct InversionParams {
    /// Solid Poisson ratio ν_s for Π_M (default 0.2, the paper's paste value).
    pub solid_poisson_ratio: f64,
    /// Scheme of Π_M (default self-consistent, η_0 = 1/2).
    pub elastic_scheme: PorousScheme,
    /// Grid step in α (default 0.01).
    pub alpha_step: f64,
    /// Upper bound of η_n (default 1; some Ulm-group papers use 0.74).
    pub max_packing: f64,
    /// Relative tolerance of the admissible set J ≤ (1 + tol)·J_best. `None` (default): the
    /// profile-likelihood 95 % level for one parameter, tol = 3.84/(N − 3) (χ²₁ quantile over
    /// the residual degrees of freedom 2N − (N + 3); Wilks 1938), assuming Gaussian residuals.
    pub tolerance: Option<f64>,
    /// Absolute floor of the admissible set per indent, in squared relative residual
    /// (default 1e-12: J below N·floor counts as an exact fit).
    pub floor_per_indent: f64,
    /// Most block-coordinate sweeps per α before the Levenberg–Marquardt finish (default 30).
    pub max_sweeps: usize,
    /// Sweeps stop when J changes by less than this, relatively (default 1e-12).
    pub sweep_tolerance: f64,
    /// α ↔ φ convention recorded in the output (default compression meridian).
    pub friction_convention: FrictionConvention,
}

impl Default for InversionParams {
    fn default() -> Self {
        Self {
            solid_poisson_ratio: 0.2,
            elastic_scheme: PorousScheme::SelfConsistent,
            alpha_step: 0.01,
            max_packing: 1.0,
            tolerance: None,
            floor_per_indent: 1e-12,
            max_sweeps: 30,
            sweep_tolerance: 1e-12,
            friction_convention: FrictionConvention::CompressionMeridian,
        }
    }
}

impl InversionParams {
    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        in_open("solid_poisson_ratio", self.solid_poisson_ratio, -1.0, 0.5)?;
        in_open("alpha_step", self.alpha_step, 0.0, 1.0)?;
        let eta0 = self.elastic_scheme.percolation_threshold();
        in_open("max_packing", self.max_packing, eta0, 1.0 + 1e-12)?;
        if let Some(t) = self.tolerance {
            positive("tolerance", t)?;
        }
        positive("floor_per_indent", self.floor_per_indent)?;
        positive("sweep_tolerance", self.sweep_tolerance)?;
        at_least("max_sweeps", self.max_sweeps as f64, 1.0)?;
        Ok(())
    }
}

/// The best fit at one α.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ProfilePoint {
    /// Drucker–Prager friction coefficient α.
    pub alpha: f64,
    /// J_min(α).
    pub objective: f64,
    /// Solid indentation modulus m_s (Pa).
    pub solid_modulus: f64,
    /// Solid hardness h_s (Pa).
    pub solid_hardness: f64,
    /// Drucker–Prager cohesion c_s = h_s/(h_s/c_s)(α) (Pa).
    pub cohesion: f64,
    /// Mohr–Coulomb angle (degrees) in the chosen convention, when α has one.
    pub friction_angle_deg: Option<f64>,
    /// Mohr–Coulomb cohesion (Pa) in the chosen convention, when α has an angle.
    pub mohr_coulomb_cohesion: Option<f64>,
}

/// Whether the data identify α (and so separate c_s from α).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum AlphaIdentifiability {
    /// The admissible set is a strict part of the scanned range.
    Identified,
    /// The admissible set covers the whole scanned range: J_min(α) is flat, only h_s is
    /// determined, and (c_s, α) cannot be separated (e.g. Π_2 ≡ 0).
    NotIdentifiable,
}

/// Result of [`invert`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InversionResult {
    /// Provenance of the hardness-scaling coefficients given to [`invert`] (the pipeline's
    /// default is the reconstruction, labelled UNCONFIRMED; `HardnessCoefficients::limit_analysis`
    /// is the computed table, `docs/indentation.md §"Hardness by limit analysis"`).
    pub coefficients_source: String,
    /// α ↔ φ convention used for the angles.
    pub friction_convention: FrictionConvention,
    /// Π_M scheme.
    pub elastic_scheme: PorousScheme,
    /// Solid Poisson ratio used in Π_M.
    pub solid_poisson_ratio: f64,
    /// J_min(α) on the grid.
    pub profile: Vec<ProfilePoint>,
    /// The refined best point.
    pub best: ProfilePoint,
    /// η_n at the best point.
    pub packing_densities: Vec<f64>,
    /// The admissible (c_s, α) family, in α order.
    pub admissible: Vec<ProfilePoint>,
    /// Identifiability of α.
    pub identifiability: AlphaIdentifiability,
    /// Relative tolerance of the admissible set.
    pub tolerance: f64,
}

struct Problem<'a, S: HardnessScaling + ?Sized> {
    m: Vec<f64>,
    h: Vec<f64>,
    scaling: &'a S,
    p: InversionParams,
    eta_lo: f64,
}

struct Fit {
    objective: f64,
    m_s: f64,
    h_s: f64,
    eta: Vec<f64>,
}

impl<S: HardnessScaling + ?Sized> Problem<'_, S> {
    fn pm(&self, eta: f64) -> f64 {
        pi_m(self.p.elastic_scheme, self.p.solid_poisson_ratio, eta)
    }

    fn indent_cost(&self, n: usize, alpha: f64, m_s: f64, h_s: f64, eta: f64) -> f64 {
        let a = 1.0 - m_s * self.pm(eta) / self.m[n];
        let b = 1.0 - h_s * self.scaling.pi_h(alpha, eta) / self.h[n];
        a * a + b * b
    }

    fn scales(&self, alpha: f64, eta: &[f64]) -> (f64, f64) {
        let (mut a1, mut a2, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0);
        for (n, &e) in eta.iter().enumerate() {
            let x = self.pm(e) / self.m[n];
            let y = self.scaling.pi_h(alpha, e) / self.h[n];
            a1 += x;
            a2 += x * x;
            b1 += y;
            b2 += y * y;
        }
        (
            if a2 > 0.0 { a1 / a2 } else { 0.0 },
            if b2 > 0.0 { b1 / b2 } else { 0.0 },
        )
    }

    /// Best η_n for given scales: Brent on the whole interval (cold) or Gauss–Newton from
    /// `start` with Brent as fallback, then a Gauss–Newton polish.
    fn best_eta(&self, n: usize, alpha: f64, m_s: f64, h_s: f64, start: Option<f64>) -> f64 {
        let (lo, hi) = (self.eta_lo, self.p.max_packing);
        let f = |e: f64| self.indent_cost(n, alpha, m_s, h_s, e);
        let mut e = match start {
            Some(s) => s,
            None => brent_minimise(f, lo, hi, 1e-10).0,
        };
        let mut fe = f(e);
        for _ in 0..8 {
            let d = 1e-7;
            let (e1, e2) = ((e - d).max(lo), (e + d).min(hi));
            let r = |x: f64| {
                [
                    1.0 - m_s * self.pm(x) / self.m[n],
                    1.0 - h_s * self.scaling.pi_h(alpha, x) / self.h[n],
                ]
            };
            let (r0, r1, r2) = (r(e), r(e1), r(e2));
            let j = [(r2[0] - r1[0]) / (e2 - e1), (r2[1] - r1[1]) / (e2 - e1)];
            let jj = j[0] * j[0] + j[1] * j[1];
            if !(jj > 0.0) {
                break;
            }
            let cand = (e - (r0[0] * j[0] + r0[1] * j[1]) / jj).clamp(lo, hi);
            let fc = f(cand);
            if fc < fe {
                let done = (cand - e).abs() < 1e-15;
                e = cand;
                fe = fc;
                if done {
                    break;
                }
            } else {
                break;
            }
        }
        if start.is_some() {
            let (eb, fb) = brent_minimise(f, lo, hi, 1e-10);
            if fb < fe - 1e-3 * fe.max(1e-30) {
                return self.best_eta(n, alpha, m_s, h_s, Some(eb));
            }
        }
        e
    }

    fn objective(&self, alpha: f64, m_s: f64, h_s: f64, eta: &[f64]) -> f64 {
        (0..eta.len())
            .map(|n| self.indent_cost(n, alpha, m_s, h_s, eta[n]))
            .sum()
    }

    /// d/dη of Π_M and Π_H by central differences, one-sided at the bounds.
    fn slopes(&self, alpha: f64, e: f64) -> (f64, f64) {
        let d = 1e-7;
        let (a, b) = ((e - d).max(self.eta_lo), (e + d).min(self.p.max_packing));
        let w = b - a;
        (
            (self.pm(b) - self.pm(a)) / w,
            (self.scaling.pi_h(alpha, b) - self.scaling.pi_h(alpha, a)) / w,
        )
    }

    /// Bounded Levenberg–Marquardt on (m_s, h_s, η_1..η_N), arrowhead normal equations.
    fn polish(&self, alpha: f64, fit: &mut Fit) {
        let n = fit.eta.len();
        let mut lambda = 1e-3;
        let mut cost = fit.objective;
        for _ in 0..300 {
            if cost < 1e-30 {
                break;
            }
            let (mut amm, mut ahh, mut gm, mut gh) = (0.0, 0.0, 0.0, 0.0);
            let mut rows = Vec::with_capacity(n);
            for k in 0..n {
                let e = fit.eta[k];
                let (pm, ph) = (self.pm(e), self.scaling.pi_h(alpha, e));
                let (dpm, dph) = self.slopes(alpha, e);
                let (r1, r2) = (
                    1.0 - fit.m_s * pm / self.m[k],
                    1.0 - fit.h_s * ph / self.h[k],
                );
                let (jm, jh) = (-pm / self.m[k], -ph / self.h[k]);
                let (je1, je2) = (-fit.m_s * dpm / self.m[k], -fit.h_s * dph / self.h[k]);
                amm += jm * jm;
                ahh += jh * jh;
                gm += jm * r1;
                gh += jh * r2;
                rows.push((
                    jm * je1,
                    jh * je2,
                    je1 * je1 + je2 * je2,
                    je1 * r1 + je2 * r2,
                ));
            }
            let mut accepted = false;
            while lambda < 1e12 {
                let (mut s11, mut s22, mut s12) = (amm * (1.0 + lambda), ahh * (1.0 + lambda), 0.0);
                let (mut b1, mut b2) = (-gm, -gh);
                for &(am, ah, aee, ge) in &rows {
                    let d = aee * (1.0 + lambda) + 1e-300;
                    s11 -= am * am / d;
                    s22 -= ah * ah / d;
                    s12 -= am * ah / d;
                    b1 += am * ge / d;
                    b2 += ah * ge / d;
                }
                let det = s11 * s22 - s12 * s12;
                if !(det.abs() > 0.0) || !det.is_finite() {
                    lambda *= 4.0;
                    continue;
                }
                let dm = (b1 * s22 - b2 * s12) / det;
                let dh = (s11 * b2 - s12 * b1) / det;
                let eta: Vec<f64> = rows
                    .iter()
                    .zip(&fit.eta)
                    .map(|(&(am, ah, aee, ge), &e)| {
                        let de = (-ge - am * dm - ah * dh) / (aee * (1.0 + lambda) + 1e-300);
                        (e + de).clamp(self.eta_lo, self.p.max_packing)
                    })
                    .collect();
                let (m_s, h_s) = (fit.m_s + dm, fit.h_s + dh);
                let c = self.objective(alpha, m_s, h_s, &eta);
                if c.is_finite() && c < cost && m_s > 0.0 && h_s > 0.0 {
                    let gain = cost - c;
                    *fit = Fit {
                        objective: c,
                        m_s,
                        h_s,
                        eta,
                    };
                    cost = c;
                    lambda = (lambda / 3.0).max(1e-15);
                    accepted = gain > 1e-15 * cost;
                    break;
                }
                lambda *= 4.0;
            }
            if !accepted {
                break;
            }
        }
    }

    fn solve_at(&self, alpha: f64, starts: &[Vec<f64>]) -> Fit {
        let mut best: Option<Fit> = None;
        for start in starts {
            let mut eta = start.clone();
            let (mut m_s, mut h_s) = self.scales(alpha, &eta);
            let mut j_old = f64::INFINITY;
            let mut objective = f64::INFINITY;
            for sweep in 0..self.p.max_sweeps {
                for (n, e) in eta.iter_mut().enumerate() {
                    let s = if sweep == 0 { None } else { Some(*e) };
                    *e = self.best_eta(n, alpha, m_s, h_s, s);
                }
                (m_s, h_s) = self.scales(alpha, &eta);
                objective = self.objective(alpha, m_s, h_s, &eta);
                if (j_old - objective).abs() <= self.p.sweep_tolerance * objective
                    || objective < 1e-28
                {
                    break;
                }
                j_old = objective;
            }
            let mut fit = Fit {
                objective,
                m_s,
                h_s,
                eta,
            };
            self.polish(alpha, &mut fit);
            if best.as_ref().is_none_or(|b| fit.objective < b.objective) {
                best = Some(fit);
            }
        }
        best.unwrap_or(Fit {
            objective: f64::INFINITY,
            m_s: 0.0,
            h_s: 0.0,
            eta: Vec::new(),
        })
    }

    fn point(&self, alpha: f64, fit: &Fit) -> ProfilePoint {
        let conv = self.p.friction_convention;
        let cohesion = fit.h_s / self.scaling.h_s_over_c_s(alpha);
        let phi = conv.angle_from_alpha(alpha).ok();
        ProfilePoint {
            alpha,
            objective: fit.objective,
            solid_modulus: fit.m_s,
            solid_hardness: fit.h_s,
            cohesion,
            friction_angle_deg: phi.map(f64::to_degrees),
            mohr_coulomb_cohesion: phi.map(|p| conv.mc_cohesion(cohesion, p)),
        }
    }
}

/// Inverts a grid of (M, H) for (m_s, c_s, α, η_n) (module doc).
pub fn invert<S: HardnessScaling + ?Sized>(
    data: &[IndentValue],
    scaling: &S,
    params: &InversionParams,
) -> Result<InversionResult> {
    params.validate()?;
    if data.len() < 4 {
        return Err(IndentationError::TooFewPoints {
            what: "inversion indents",
            found: data.len(),
            required: 4,
        });
    }
    for (index, d) in data.iter().enumerate() {
        if !(d.modulus.is_finite() && d.modulus > 0.0) {
            return Err(IndentationError::InvalidIndentValue {
                index,
                quantity: "M",
                value: d.modulus,
            });
        }
        if !(d.hardness.is_finite() && d.hardness > 0.0) {
            return Err(IndentationError::InvalidIndentValue {
                index,
                quantity: "H",
                value: d.hardness,
            });
        }
    }
    let eta0 = params
        .elastic_scheme
        .percolation_threshold()
        .max(scaling.percolation_threshold());
    let prob = Problem {
        m: data.iter().map(|d| d.modulus).collect(),
        h: data.iter().map(|d| d.hardness).collect(),
        scaling,
        p: *params,
        eta_lo: eta0 + 1e-9,
    };
    let m_max = prob.m.iter().copied().fold(0.0, f64::max);
    let start_a: Vec<f64> = prob
        .m
        .iter()
        .map(|m| (eta0 + (1.0 - eta0) * m / m_max).clamp(prob.eta_lo, params.max_packing))
        .collect();
    let start_b = vec![(0.9_f64).clamp(prob.eta_lo, params.max_packing); data.len()];
    let starts = [start_a, start_b];
    let range = scaling.valid_alpha();
    let (a_lo, a_hi) = (*range.start(), *range.end());
    let steps = ((a_hi - a_lo) / params.alpha_step).round().max(1.0) as usize;
    let mut profile = Vec::with_capacity(steps + 1);
    let mut fits: Vec<Fit> = Vec::with_capacity(steps + 1);
    for k in 0..=steps {
        let alpha = (a_lo + (a_hi - a_lo) * k as f64 / steps as f64).min(a_hi);
        let fit = match fits.last() {
            Some(prev) => prob.solve_at(alpha, &[starts[0].clone(), prev.eta.clone()]),
            None => prob.solve_at(alpha, &starts),
        };
        profile.push(prob.point(alpha, &fit));
        fits.push(fit);
    }
    let k_best = (0..profile.len())
        .min_by(|&a, &b| profile[a].objective.total_cmp(&profile[b].objective))
        .unwrap_or(0);
    let (lo, hi) = (
        profile[k_best.saturating_sub(1)].alpha,
        profile[(k_best + 1).min(steps)].alpha,
    );
    let warm = [fits[k_best].eta.clone()];
    let (a_ref, _) = brent_minimise(|a| prob.solve_at(a, &warm).objective, lo, hi, 1e-9);
    let fit_ref = prob.solve_at(a_ref, &warm);
    let (best, packing) = if fit_ref.objective <= fits[k_best].objective {
        (prob.point(a_ref, &fit_ref), fit_ref.eta)
    } else {
        (profile[k_best], fits[k_best].eta.clone())
    };
    let tolerance = params.tolerance.unwrap_or(3.84 / (data.len() as f64 - 3.0));
    let threshold =
        best.objective * (1.0 + tolerance) + params.floor_per_indent * data.len() as f64;
    let mut admissible: Vec<ProfilePoint> = profile
        .iter()
        .copied()
        .filter(|p| p.objective <= threshold)
        .collect();
    if !admissible
        .iter()
        .any(|p| (p.alpha - best.alpha).abs() < 1e-12)
    {
        let at = admissible.partition_point(|p| p.alpha < best.alpha);
        admissible.insert(at, best);
    }
    let identifiability = if profile.iter().all(|p| p.objective <= threshold) {
        AlphaIdentifiability::NotIdentifiable
    } else {
        AlphaIdentifiability::Identified
    };
    Ok(InversionResult {
        coefficients_source: scaling.coefficients_source(),
        friction_convention: params.friction_convention,
        elastic_scheme: params.elastic_scheme,
        solid_poisson_ratio: params.solid_poisson_ratio,
        profile,
        best,
        packing_densities: packing,
        admissible,
        identifiability,
        tolerance,
    })
}
