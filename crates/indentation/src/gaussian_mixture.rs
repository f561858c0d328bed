//! Gaussian-mixture deconvolution of the (M, H) cloud into mechanical phases (statistical
//! nanoindentation: Constantinides, Ravi Chandran, Ulm & Van Vliet 2006; Ulm et al. 2007).
//!
//! Model: the accepted indents x_n = (M_n, H_n) are draws from
//! p(x) = Σ_k w_k N(x; μ_k, Σ_k), Σ_k w_k = 1, with a full 2 × 2 covariance per phase.
//! Fitted by expectation–maximisation (Dempster, Laird & Rubin 1977): E-step
//! r_nk = w_k N(x_n; μ_k, Σ_k)/p(x_n) (log-sum-exp); M-step N_k = Σ_n r_nk, w_k = N_k/N,
//! μ_k = Σ_n r_nk x_n/N_k, Σ_k = Σ_n r_nk (x_n − μ_k)(x_n − μ_k)ᵀ/N_k + f·I (f the covariance
//! floor, so a phase cannot collapse onto one point and send the likelihood to infinity).
//! EM runs on the cloud standardised per axis (M/s_M, H/s_H, s the sample standard
//! deviations), where the floor is a fraction of the cloud's variance; the reported
//! log-likelihood is converted back to SI: ln L = ln L_std − N ln(s_M s_H) (density in Pa⁻²).
//! Start: k-means++ seeds (Arthur & Vassilvitskii 2007) drawn with a seeded ChaCha8 RNG,
//! Lloyd iterations, then one M-step from the hard assignment; several starts, best ln L kept.
//! Stop when ln L changes by less than `tolerance · N`; more than `max_iterations` EM steps is
//! [`IndentationError::NoConvergence`].
//! Number of phases: given, or the k in 1..=k_max of least BIC = −2 ln L + (6k − 1) ln N
//! (Schwarz 1978; 6k − 1 free parameters: k − 1 weights, 2k means, 3k covariance entries).
//! Cost: O(starts · iterations · N · k).

use crate::error::{IndentationError, Result};
use crate::inversion::IndentValue;
use mesodem_core::checks::{at_least, in_open, positive};
use mesodem_core::{Interval, InvalidValue};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// How many phases to fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ComponentCount {
    /// Exactly this many phases (≥ 1).
    Fixed(usize),
    /// Every k in 1..=max, keeping the one of least BIC (Schwarz 1978).
    ByBic {
        /// Largest k tried (≥ 1).
        max: usize,
    },
}

/// Settings of [`fit_gaussian_mixture`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GaussianMixtureParams {
    /// Number of phases, fixed or chosen by BIC (default: by BIC, up to 3).
    pub components: ComponentCount,
    /// EM stops when the log-likelihood per point changes by less than this (default 1e-8;
    /// EM converges linearly, so ln L may still be short of its limit by about
    /// tolerance · N / (1 − rate), far below the BIC differences of interest).
    pub tolerance: f64,
    /// Most EM iterations per start; exceeding it is an error (default 5000).
    pub max_iterations: usize,
    /// Added to each phase's variance along each axis, as a fraction of the cloud's variance
    /// along that axis (default 1e-6: a standard-deviation floor of 0.1 % of the cloud's).
    pub covariance_floor: f64,
    /// Number of k-means++ starts per k; the one of largest likelihood is kept (default 5).
    pub starts: usize,
    /// Seed of the ChaCha8 RNG of the k-means++ starts.
    pub seed: u64,
}

impl Default for GaussianMixtureParams {
    fn default() -> Self {
        Self {
            components: ComponentCount::ByBic { max: 3 },
            tolerance: 1e-8,
            max_iterations: 5000,
            covariance_floor: 1e-6,
            starts: 5,
            seed: 2026,
        }
    }
}

impl GaussianMixtureParams {
    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        let k = match self.components {
            ComponentCount::Fixed(k) | ComponentCount::ByBic { max: k } => k,
        };
        at_least("components", k as f64, 1.0)?;
        positive("tolerance", self.tolerance)?;
        in_open("covariance_floor", self.covariance_floor, 0.0, 1.0)?;
        for (name, v) in [
            ("max_iterations", self.max_iterations),
            ("starts", self.starts),
        ] {
            at_least(name, v as f64, 1.0)?;
        }
        Ok(())
    }
}

/// One phase of the Gaussian mixture (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GaussianMixturePhase {
    /// Weight w_k: the phase's surface (volume) fraction.
    pub weight: f64,
    /// Mean indentation modulus (Pa).
    pub modulus_mean: f64,
    /// Mean hardness (Pa).
    pub hardness_mean: f64,
    /// Standard deviation of M within the phase (Pa), covariance floor included.
    pub modulus_std: f64,
    /// Standard deviation of H within the phase (Pa), covariance floor included.
    pub hardness_std: f64,
    /// Correlation coefficient of M and H within the phase.
    pub correlation: f64,
}

impl GaussianMixturePhase {
    /// ln of the phase's bivariate normal density at `v` (ln Pa⁻²).
    pub fn log_density(&self, v: IndentValue) -> f64 {
        let u = (v.modulus - self.modulus_mean) / self.modulus_std;
        let w = (v.hardness - self.hardness_mean) / self.hardness_std;
        let one_minus_r2 = 1.0 - self.correlation * self.correlation;
        let q = (u * u - 2.0 * self.correlation * u * w + w * w) / one_minus_r2;
        -(std::f64::consts::TAU * self.modulus_std * self.hardness_std * one_minus_r2.sqrt()).ln()
            - 0.5 * q
    }
}

/// Likelihood and BIC of the best fit with k phases.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BicCandidate {
    /// Number of phases k.
    pub components: usize,
    /// ln L (SI: density in Pa⁻²).
    pub log_likelihood: f64,
    /// BIC = −2 ln L + (6k − 1) ln N (Schwarz 1978).
    pub bic: f64,
    /// EM iterations of the kept start.
    pub iterations: usize,
}

/// A fitted Gaussian mixture; phases sorted by increasing mean modulus.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GaussianMixtureFit {
    /// The phases, softest (lowest mean M) first.
    pub phases: Vec<GaussianMixturePhase>,
    /// ln L of the fit (SI: density in Pa⁻²).
    pub log_likelihood: f64,
    /// Bayesian information criterion −2 ln L + p ln N (lower is better).
    pub bic: f64,
    /// EM iterations of the kept start.
    pub iterations: usize,
    /// Number of points N.
    pub points: usize,
    /// Free parameters p = 6k − 1.
    pub free_parameters: usize,
    /// Every k fitted (one entry when k was fixed), in increasing k.
    pub candidates: Vec<BicCandidate>,
}

impl GaussianMixtureFit {
    /// Posterior probabilities of each phase for one indent (sums to 1).
    pub fn posterior(&self, v: IndentValue) -> Vec<f64> {
        let l: Vec<f64> = self
            .phases
            .iter()
            .map(|p| p.weight.ln() + p.log_density(v))
            .collect();
        let top = l.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let e: Vec<f64> = l.iter().map(|x| (x - top).exp()).collect();
        let s: f64 = e.iter().sum();
        e.iter().map(|x| x / s).collect()
    }
}

/// Free parameters of a k-phase 2-D Gaussian mixture with full covariances.
pub fn free_parameters(k: usize) -> usize {
    6 * k - 1
}

/// Fits a Gaussian mixture to the (M, H) cloud (module doc).
///
/// Errors: `Invalid` for bad settings; `InvalidIndentValue` for a value that is not
/// positive and finite; `TooFewPoints` when N ≤ 6k − 1 (the free parameters) or fewer
/// distinct points than phases; `DegenerateCloud` when M or H does not vary;
/// `NoConvergence` past the iteration cap (in any start, for any k tried);
/// `EmptyGaussianComponent` when a phase loses all its points.
pub fn fit_gaussian_mixture(
    values: &[IndentValue],
    params: &GaussianMixtureParams,
) -> Result<GaussianMixtureFit> {
    params.validate()?;
    for (index, v) in values.iter().enumerate() {
        for (quantity, value) in [("M", v.modulus), ("H", v.hardness)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(IndentationError::InvalidIndentValue {
                    index,
                    quantity,
                    value,
                });
            }
        }
    }
    let (k_lo, k_hi) = match params.components {
        ComponentCount::Fixed(k) => (k, k),
        ComponentCount::ByBic { max } => (1, max),
    };
    let n = values.len();
    if n < free_parameters(k_hi) + 1 {
        return Err(IndentationError::TooFewPoints {
            what: "Gaussian mixture (more points than free parameters 6k - 1)",
            found: n,
            required: free_parameters(k_hi) + 1,
        });
    }
    let cloud = Standardised::new(values)?;
    let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
    let mut best: Option<(GaussianMixture, f64, usize, f64)> = None;
    let mut candidates = Vec::new();
    for k in k_lo..=k_hi {
        let mut best_k: Option<(GaussianMixture, f64, usize)> = None;
        for _ in 0..params.starts {
            let init =
                initial_gaussian_mixture(&cloud.points, k, params.covariance_floor, &mut rng)?;
            let fit = expectation_maximisation(&cloud.points, init, params)?;
            if best_k.as_ref().is_none_or(|b| fit.1 > b.1) {
                best_k = Some(fit);
            }
        }
        let Some((mix, ll_std, iterations)) = best_k else {
            continue;
        };
        let log_likelihood = ll_std - n as f64 * cloud.log_jacobian;
        let bic = -2.0 * log_likelihood + free_parameters(k) as f64 * (n as f64).ln();
        candidates.push(BicCandidate {
            components: k,
            log_likelihood,
            bic,
            iterations,
        });
        if best.as_ref().is_none_or(|b| bic < b.3) {
            best = Some((mix, log_likelihood, iterations, bic));
        }
    }
    let Some((mix, log_likelihood, iterations, bic)) = best else {
        return Err(InvalidValue {
            name: "components",
            value: k_hi as f64,
            range: Interval::closed_open(1.0, f64::INFINITY),
        }
        .into());
    };
    let k = mix.weights.len();
    let mut phases: Vec<GaussianMixturePhase> = (0..k).map(|j| cloud.phase(&mix, j)).collect();
    phases.sort_by(|a, b| a.modulus_mean.total_cmp(&b.modulus_mean));
    Ok(GaussianMixtureFit {
        phases,
        log_likelihood,
        bic,
        iterations,
        points: n,
        free_parameters: free_parameters(k),
        candidates,
    })
}

/// The cloud in standardised coordinates and the scales to go back to SI.
struct Standardised {
    points: Vec<[f64; 2]>,
    mean: [f64; 2],
    scale: [f64; 2],
    /// ln(s_M s_H).
    log_jacobian: f64,
}

impl Standardised {
    fn new(values: &[IndentValue]) -> Result<Self> {
        let n = values.len() as f64;
        let raw: Vec<[f64; 2]> = values.iter().map(|v| [v.modulus, v.hardness]).collect();
        let mut mean = [0.0; 2];
        let mut scale = [0.0; 2];
        for (a, quantity) in [(0, "M"), (1, "H")] {
            mean[a] = raw.iter().map(|p| p[a]).sum::<f64>() / n;
            let var = raw.iter().map(|p| (p[a] - mean[a]).powi(2)).sum::<f64>() / n;
            // Spread below round-off of the mean (n ε |mean|) is no spread at all.
            let resolution = n * f64::EPSILON * mean[a].abs();
            if !(var.sqrt() > resolution) {
                return Err(IndentationError::DegenerateCloud {
                    quantity,
                    std: var.sqrt(),
                    resolution,
                });
            }
            scale[a] = var.sqrt();
        }
        let points = raw
            .iter()
            .map(|p| [(p[0] - mean[0]) / scale[0], (p[1] - mean[1]) / scale[1]])
            .collect();
        Ok(Self {
            points,
            mean,
            scale,
            log_jacobian: (scale[0] * scale[1]).ln(),
        })
    }

    /// Phase j of a standardised Gaussian mixture, in SI.
    fn phase(&self, mix: &GaussianMixture, j: usize) -> GaussianMixturePhase {
        let c = mix.covariances[j];
        GaussianMixturePhase {
            weight: mix.weights[j],
            modulus_mean: self.mean[0] + self.scale[0] * mix.means[j][0],
            hardness_mean: self.mean[1] + self.scale[1] * mix.means[j][1],
            modulus_std: self.scale[0] * c[0].sqrt(),
            hardness_std: self.scale[1] * c[2].sqrt(),
            correlation: c[1] / (c[0] * c[2]).sqrt(),
        }
    }
}

/// Weights, means and covariances [σ_xx, σ_xy, σ_yy] in standardised coordinates.
#[derive(Debug, Clone)]
struct GaussianMixture {
    weights: Vec<f64>,
    means: Vec<[f64; 2]>,
    covariances: Vec<[f64; 3]>,
    floor: f64,
}

fn dist2(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)
}

/// k-means++ seeds (Arthur & Vassilvitskii 2007), Lloyd iterations (Lloyd 1982), and the
/// Gaussian mixture of the hard assignment.
fn initial_gaussian_mixture(
    points: &[[f64; 2]],
    k: usize,
    floor: f64,
    rng: &mut ChaCha8Rng,
) -> Result<GaussianMixture> {
    let n = points.len();
    let mut centres = vec![points[rng.gen_range(0..n)]];
    let mut d2: Vec<f64> = points.iter().map(|p| dist2(*p, centres[0])).collect();
    while centres.len() < k {
        let total: f64 = d2.iter().sum();
        if !(total > 0.0) {
            return Err(IndentationError::TooFewPoints {
                what: "distinct (M, H) points for the Gaussian-mixture phases",
                found: centres.len(),
                required: k,
            });
        }
        let mut target = rng.gen_range(0.0..total);
        let mut pick = None;
        let mut last_positive = 0;
        for (i, d) in d2.iter().enumerate() {
            if *d > 0.0 {
                last_positive = i;
                if target < *d {
                    pick = Some(i);
                    break;
                }
                target -= d;
            }
        }
        // Round-off at the end of the scan falls back on the last candidate.
        let pick = pick.unwrap_or(last_positive);
        centres.push(points[pick]);
        for (d, p) in d2.iter_mut().zip(points) {
            *d = d.min(dist2(*p, points[pick]));
        }
    }
    let mut label = vec![usize::MAX; n];
    for _ in 0..100 {
        let previous = label.clone();
        for (l, p) in label.iter_mut().zip(points) {
            *l = (0..k)
                .min_by(|&a, &b| dist2(*p, centres[a]).total_cmp(&dist2(*p, centres[b])))
                .unwrap_or(0);
        }
        // Each seed is a distinct point, so no cluster starts empty; a Lloyd step that would
        // empty one is undone.
        if (0..k).any(|j| !label.contains(&j)) && previous[0] != usize::MAX {
            label = previous;
            break;
        }
        if label == previous {
            break;
        }
        for (j, c) in centres.iter_mut().enumerate() {
            let (mut s, mut m) = (0.0, [0.0; 2]);
            for (l, p) in label.iter().zip(points) {
                if *l == j {
                    s += 1.0;
                    m = [m[0] + p[0], m[1] + p[1]];
                }
            }
            if s > 0.0 {
                *c = [m[0] / s, m[1] / s];
            }
        }
    }
    let mut resp = vec![0.0; n * k];
    for (i, l) in label.iter().enumerate() {
        resp[i * k + l] = 1.0;
    }
    let mut mix = GaussianMixture {
        weights: vec![0.0; k],
        means: vec![[0.0; 2]; k],
        covariances: vec![[0.0; 3]; k],
        floor,
    };
    maximisation(points, &resp, &mut mix, 0)?;
    // A cluster of fewer than three points has no 2-D spread: give it the pooled covariance.
    let counts: Vec<usize> = (0..k)
        .map(|j| label.iter().filter(|l| **l == j).count())
        .collect();
    let pooled = (0..k).fold([0.0; 3], |acc, j| {
        let c = mix.covariances[j];
        let w = mix.weights[j];
        [acc[0] + w * c[0], acc[1] + w * c[1], acc[2] + w * c[2]]
    });
    for (j, c) in counts.iter().enumerate() {
        if *c < 3 {
            mix.covariances[j] = pooled;
        }
    }
    Ok(mix)
}

/// E-step: responsibilities into `resp` (row-major n × k); returns ln L.
/// Per phase once: ln w − ln 2π − ½ ln det Σ and Σ⁻¹; per point: one exp per phase, one ln.
fn expectation(points: &[[f64; 2]], mix: &GaussianMixture, resp: &mut [f64]) -> f64 {
    let k = mix.weights.len();
    let pre: Vec<(f64, [f64; 3])> = (0..k)
        .map(|j| {
            let c = mix.covariances[j];
            let det = c[0] * c[2] - c[1] * c[1];
            let constant = mix.weights[j].ln() - std::f64::consts::TAU.ln() - 0.5 * det.ln();
            (constant, [c[2] / det, -c[1] / det, c[0] / det])
        })
        .collect();
    let mut ll = 0.0;
    for (p, r) in points.iter().zip(resp.chunks_mut(k)) {
        for (j, rj) in r.iter_mut().enumerate() {
            let (constant, inv) = pre[j];
            let (dx, dy) = (p[0] - mix.means[j][0], p[1] - mix.means[j][1]);
            let q = inv[0] * dx * dx + 2.0 * inv[1] * dx * dy + inv[2] * dy * dy;
            *rj = constant - 0.5 * q;
        }
        let top = r.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let mut s = 0.0;
        for rj in r.iter_mut() {
            *rj = (*rj - top).exp();
            s += *rj;
        }
        for rj in r.iter_mut() {
            *rj /= s;
        }
        ll += top + s.ln();
    }
    ll
}

/// M-step from responsibilities; a phase with (numerically) no weight is an error.
fn maximisation(
    points: &[[f64; 2]],
    resp: &[f64],
    mix: &mut GaussianMixture,
    iteration: usize,
) -> Result<()> {
    let k = mix.weights.len();
    let n = points.len() as f64;
    // Two passes (means, then centred second moments), all phases at once.
    let mut nk = vec![0.0; k];
    let mut m = vec![[0.0; 2]; k];
    for (p, r) in points.iter().zip(resp.chunks(k)) {
        for j in 0..k {
            nk[j] += r[j];
            m[j] = [m[j][0] + r[j] * p[0], m[j][1] + r[j] * p[1]];
        }
    }
    for j in 0..k {
        if !(nk[j] > n * f64::EPSILON) {
            return Err(IndentationError::EmptyGaussianComponent {
                component: j,
                iteration,
            });
        }
        m[j] = [m[j][0] / nk[j], m[j][1] / nk[j]];
    }
    let mut c = vec![[0.0; 3]; k];
    for (p, r) in points.iter().zip(resp.chunks(k)) {
        for j in 0..k {
            let (dx, dy) = (p[0] - m[j][0], p[1] - m[j][1]);
            let a = &mut c[j];
            *a = [
                a[0] + r[j] * dx * dx,
                a[1] + r[j] * dx * dy,
                a[2] + r[j] * dy * dy,
            ];
        }
    }
    for j in 0..k {
        mix.weights[j] = nk[j] / n;
        mix.means[j] = m[j];
        let cj = c[j];
        mix.covariances[j] = [
            cj[0] / nk[j] + mix.floor,
            cj[1] / nk[j],
            cj[2] / nk[j] + mix.floor,
        ];
    }
    Ok(())
}

/// EM from `mix` until ln L changes by less than tolerance · N; returns (Gaussian mixture, ln L, steps).
fn expectation_maximisation(
    points: &[[f64; 2]],
    mut mix: GaussianMixture,
    params: &GaussianMixtureParams,
) -> Result<(GaussianMixture, f64, usize)> {
    let n = points.len();
    let mut resp = vec![0.0; n * mix.weights.len()];
    let mut ll = expectation(points, &mix, &mut resp);
    for it in 1..=params.max_iterations {
        maximisation(points, &resp, &mut mix, it)?;
        let next = expectation(points, &mix, &mut resp);
        if !next.is_finite() {
            return Err(IndentationError::NoConvergence {
                what: "Gaussian-mixture EM (non-finite likelihood)",
                iterations: it,
            });
        }
        if (next - ll).abs() <= params.tolerance * n as f64 {
            return Ok((mix, next, it));
        }
        ll = next;
    }
    Err(IndentationError::NoConvergence {
        what: "Gaussian-mixture EM",
        iterations: params.max_iterations,
    })
}
