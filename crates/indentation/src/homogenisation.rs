//! Homogenisation of isotropic phases: Mori–Tanaka and self-consistent estimates, 3-D spheres
//! and 2-D disks, and the Hashin–Shtrikman(–Walpole) bounds
//! (`docs/indentation.md §"Homogenisation"`).
//!
//! 3-D (Hill 1965; Benveniste 1987): with constraint moduli K* = 4G_0/3, G* = ζ(K_0, G_0) =
//! G_0(9K_0 + 8G_0)/(6(K_0 + 2G_0)) of a reference medium (K_0, G_0),
//! K = [Σ f_r/(K_r + K*)]⁻¹ − K*, G = [Σ f_r/(G_r + G*)]⁻¹ − G*.
//! Mori–Tanaka: reference = the matrix (Mori & Tanaka 1973); self-consistent: reference = the
//! effective medium (fixed point; Hill 1965; Budiansky 1965); HS bounds: reference = the
//! stiffest/softest moduli (Hashin & Shtrikman 1963; Walpole 1966).
//! 2-D (circular disks, in-plane κ, μ): κ* = μ_0, μ* = μ_0 κ_0/(κ_0 + 2μ_0).
//! Cost: O(phases) per estimate, O(phases·iterations) for the self-consistent one.

use crate::elastic::{Isotropic, Plane, zeta};
use crate::error::{IndentationError, Result};
use mesodem_core::checks::in_closed;
use mesodem_core::{Interval, InvalidValue};
use serde::{Deserialize, Serialize};

/// One phase: its moduli and volume fraction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Phase<M> {
    /// Elastic constants of the phase.
    pub moduli: M,
    /// Volume fraction in [0, 1].
    pub fraction: f64,
}

fn check_fractions<M>(phases: &[Phase<M>]) -> Result<()> {
    if phases.is_empty() {
        return Err(IndentationError::TooFewPoints {
            what: "homogenisation phases",
            found: 0,
            required: 1,
        });
    }
    for p in phases {
        in_closed("volume fraction", p.fraction, 0.0, 1.0)?;
    }
    let s: f64 = phases.iter().map(|p| p.fraction).sum();
    if (s - 1.0).abs() > 1e-9 {
        // 1 within 1e-9
        return Err(InvalidValue {
            name: "sum of volume fractions",
            value: s,
            range: Interval::closed(1.0 - 1e-9, 1.0 + 1e-9),
        }
        .into());
    }
    Ok(())
}

/// Hill's estimate for constraint moduli (k_star, g_star); 0/0 terms of void phases handled.
fn hill(phases: &[(f64, f64, f64)], k_star: f64, g_star: f64) -> (f64, f64) {
    let sk: f64 = phases.iter().map(|&(f, k, _)| f / (k + k_star)).sum();
    let sg: f64 = phases.iter().map(|&(f, _, g)| f / (g + g_star)).sum();
    (1.0 / sk - k_star, 1.0 / sg - g_star)
}

/// Which reference medium closes the estimate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Scheme {
    /// Mori–Tanaka with the named phase (index) as matrix (Mori & Tanaka 1973; Benveniste 1987).
    MoriTanaka {
        /// Index of the matrix phase.
        matrix: usize,
    },
    /// Self-consistent (effective medium as reference; Hill 1965; Budiansky 1965).
    SelfConsistent,
}

/// Bulk and shear modulus of the Mori–Tanaka matrix phase `matrix` of `phases` phases (`None`
/// when the index is out of range); its shear modulus must be positive.
fn matrix_moduli(m: Option<(f64, f64)>, matrix: usize, phases: usize) -> Result<Moduli> {
    let (bulk, shear) = m.ok_or(InvalidValue {
        name: "matrix index",
        value: matrix as f64,
        range: Interval::closed_open(0.0, phases as f64),
    })?;
    if shear.is_nan() || shear <= 0.0 {
        // (0, ∞]: an infinitely stiff matrix is admissible
        return Err(InvalidValue {
            name: "matrix shear modulus",
            value: shear,
            range: Interval::open_closed(0.0, f64::INFINITY),
        }
        .into());
    }
    Ok(Moduli { bulk, shear })
}

/// Bulk and shear modulus of a matrix phase (Pa).
#[derive(Debug, Clone, Copy)]
struct Moduli {
    bulk: f64,
    shear: f64,
}

/// (fraction, bulk, shear) of each phase, after the fraction checks.
fn phase_table<M>(
    phases: &[Phase<M>],
    moduli: impl Fn(&M) -> (f64, f64),
) -> Result<Vec<(f64, f64, f64)>> {
    check_fractions(phases)?;
    Ok(phases
        .iter()
        .map(|p| {
            let (k, g) = moduli(&p.moduli);
            (p.fraction, k, g)
        })
        .collect())
}

/// Constraint moduli (K*, G*) of a reference medium (K_0, G_0): (4G_0/3, ζ(K_0, G_0)) for 3-D
/// spheres, (μ_0, μ_0 κ_0/(κ_0 + 2μ_0)) for 2-D disks (module doc).
type Constraint = fn(f64, f64) -> (f64, f64);

fn sphere_constraint(bulk: f64, shear: f64) -> (f64, f64) {
    (4.0 * shear / 3.0, zeta(bulk, shear))
}

fn mu_star(kappa: f64, mu: f64) -> f64 {
    let d = kappa + 2.0 * mu;
    if d > 0.0 { mu * kappa / d } else { 0.0 }
}

fn disk_constraint(bulk: f64, shear: f64) -> (f64, f64) {
    (shear, mu_star(bulk, shear))
}

/// Hill's estimate with the constraint moduli of the reference medium (`bulk`, `shear`).
fn hill_from(v: &[(f64, f64, f64)], constraint: Constraint, bulk: f64, shear: f64) -> (f64, f64) {
    let (k_star, g_star) = constraint(bulk, shear);
    hill(v, k_star, g_star)
}

/// Effective (K, G), both ≥ 0, of the phases `v` under `scheme` with `constraint` (module doc).
fn estimate(v: &[(f64, f64, f64)], scheme: Scheme, constraint: Constraint) -> Result<(f64, f64)> {
    match scheme {
        Scheme::MoriTanaka { matrix } => {
            let m = matrix_moduli(v.get(matrix).map(|&(_, k, g)| (k, g)), matrix, v.len())?;
            let (k, g) = hill_from(v, constraint, m.bulk, m.shear);
            Ok((k.max(0.0), g.max(0.0)))
        }
        Scheme::SelfConsistent => {
            // Fixed point from the Voigt average; a void-dominated medium collapses to zero.
            let (mut k, mut g) = v
                .iter()
                .fold((0.0, 0.0), |a, &(f, kk, gg)| (a.0 + f * kk, a.1 + f * gg));
            for _ in 0..20_000 {
                if !(g > 1e-14 * (k + 1.0)) {
                    return Ok((0.0, 0.0));
                }
                let (k1, g1) = hill_from(v, constraint, k, g);
                let done = (k1 - k).abs() <= 1e-15 * k.abs() && (g1 - g).abs() <= 1e-15 * g.abs();
                k = k1.max(0.0);
                g = g1.max(0.0);
                if done {
                    break;
                }
            }
            Ok((k, g))
        }
    }
}

/// Hashin–Shtrikman(–Walpole) bounds ((K, G) lower, both ≥ 0; (K, G) upper) of the phases `v`
/// with `constraint`: the reference media are the softest and the stiffest moduli.
fn bounds(v: &[(f64, f64, f64)], constraint: Constraint) -> ((f64, f64), (f64, f64)) {
    let kmax = v.iter().map(|p| p.1).fold(0.0, f64::max);
    let gmax = v.iter().map(|p| p.2).fold(0.0, f64::max);
    let kmin = v.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    let gmin = v.iter().map(|p| p.2).fold(f64::INFINITY, f64::min);
    let upper = hill_from(v, constraint, kmax, gmax);
    let (kl, gl) = if gmin > 0.0 {
        hill_from(v, constraint, kmin, gmin)
    } else {
        (0.0, 0.0)
    };
    ((kl.max(0.0), gl.max(0.0)), upper)
}

/// 3-D estimate for spherical phases.
pub fn homogenise_3d(phases: &[Phase<Isotropic>], scheme: Scheme) -> Result<Isotropic> {
    let v = phase_table(phases, |m| (m.bulk, m.shear))?;
    let (k, g) = estimate(&v, scheme, sphere_constraint)?;
    Isotropic::new(k, g)
}

/// Hashin–Shtrikman–Walpole bounds (lower, upper) for spherical phases in 3-D (Hashin &
/// Shtrikman 1963; Walpole 1966).
pub fn hashin_shtrikman_3d(phases: &[Phase<Isotropic>]) -> Result<(Isotropic, Isotropic)> {
    let v = phase_table(phases, |m| (m.bulk, m.shear))?;
    let ((kl, gl), (ku, gu)) = bounds(&v, sphere_constraint);
    Ok((Isotropic::new(kl, gl)?, Isotropic::new(ku, gu)?))
}

/// 2-D estimate for circular phases (in-plane constants).
pub fn homogenise_2d(phases: &[Phase<Plane>], scheme: Scheme) -> Result<Plane> {
    let v = phase_table(phases, |m| (m.bulk, m.shear))?;
    let (bulk, shear) = estimate(&v, scheme, disk_constraint)?;
    Ok(Plane { bulk, shear })
}

/// Hashin–Shtrikman bounds (lower, upper) for circular phases in 2-D (Hashin 1965; Walpole
/// 1966).
pub fn hashin_shtrikman_2d(phases: &[Phase<Plane>]) -> Result<(Plane, Plane)> {
    let v = phase_table(phases, |m| (m.bulk, m.shear))?;
    let ((kl, gl), (ku, gu)) = bounds(&v, disk_constraint);
    Ok((
        Plane {
            bulk: kl,
            shear: gl,
        },
        Plane {
            bulk: ku,
            shear: gu,
        },
    ))
}

/// Paste + aggregate → composite (E, ν) in 3-D, the paper's two-phase upscaling step (Yang et
/// al. 2026, §3.2, after Ford et al. 2020).
pub fn paste_aggregate_3d(
    paste: Isotropic,
    aggregate: Isotropic,
    aggregate_fraction: f64,
    scheme: Scheme,
) -> Result<Isotropic> {
    homogenise_3d(
        &[
            Phase {
                moduli: paste,
                fraction: 1.0 - aggregate_fraction,
            },
            Phase {
                moduli: aggregate,
                fraction: aggregate_fraction,
            },
        ],
        scheme,
    )
}
