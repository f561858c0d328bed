//! Small-strain uniaxial compression of a specimen's bonded network, solved statically: the
//! cheap probe behind the deformability stage ([`crate::deformability_stage`]).
//!
//! At small strain every flat joint of a fresh specimen is intact, so the network is linear
//! elastic and the quasi-static DEM test is the solution of K u = f. Each joint contributes
//! the energy (`docs/theory.md §"Deformability calibration"`; Potyondy 2012, the bonded
//! interface's translational and rotational stiffnesses)
//!
//! U = ½ K_n δ_n² + ½ K_s δ_s² + ½ K_r θ_b², K_n = k_n·2Rt, K_s = k_s·2Rt, K_r = k_n·⅔R³t,
//!
//! with the linearised relative motions of bodies 1 → 2 (n̂ from 1 to 2, t̂ = k̂ × n̂, g_c the
//! centre gap, a_b = R_b + g_c/2 as in `mesodem_contact::shear_displacement`):
//!
//! δ_n = (u₂ − u₁)·n̂, δ_s = (u₂ − u₁)·t̂ − a₁φ₁ − a₂φ₂, θ_b = φ₂ − φ₁.
//!
//! The platens are frictionless: each grain within `engage` of a platen gets a normal spring
//! K_w = 2E*t (the disk–wall stiffness of the linear law, k_n = E*/R on an area 2Rt) to it.
//! The bottom platen is held, the top one moved down by Δ; one grain's horizontal motion is
//! held to remove the rigid translation. E = (F/(W t))/(Δ/H₀) with H₀ the platen separation and
//! W the specimen width, and ν = ε_lat/ε_ax from the side gauges of the compression protocol
//! (grains within 1.5 mean radii of a side in the central half of the height): the same
//! readings as `mesodem_protocols::run_compression`. Sparse Cholesky (faer, AMD ordering of
//! Amestoy, Davis & Duff 1996):
//! O(nnz(L)) memory, about a second for the paper's 25,000-particle prism.

use std::time::Instant;

use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Mat, Side};
use mesodem_contact::{
    ContactKinematics, DiskState, ElasticProps, MaterialContact, PhaseTable, stiffness_per_area,
};

use mesodem_packing::Specimen;
use serde::{Deserialize, Serialize};

use crate::error::{CalibrationError, Result};

/// Settings of the static probe.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ElasticProbeParams {
    /// Grains whose surface lies within this many mean radii of a platen bear on it (-). The
    /// DEM platens engage grains progressively; across the protocol's secant window (10–40 %
    /// of the peak, 6–26 µm of travel per platen at the paper's scale, about 0.1–0.4 mean
    /// radii) a tenth of the mean radius is the engaged layer at its start.
    pub engage: f64,
    /// Height fraction (centred) of the side gauges (compression protocol default 0.5).
    pub side_gauge_height: f64,
    /// Reach of the side gauges from the specimen's side, in mean radii (protocol: 1.5).
    pub side_reach: f64,
}

impl Default for ElasticProbeParams {
    fn default() -> Self {
        Self {
            engage: 0.1,
            side_gauge_height: 0.5,
            side_reach: 1.5,
        }
    }
}

/// The static uniaxial response of a bonded network.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ElasticResponse {
    /// 2-D (plane-stress) Young's modulus from the platen force and separation (Pa).
    pub modulus: f64,
    /// Poisson ratio from the side gauges (-).
    pub poisson: f64,
    /// Joints in the network.
    pub joints: usize,
    /// Unknown degrees of freedom solved for.
    pub dofs: usize,
    /// Grains bearing on the bottom and the top platen.
    pub platen_grains: [usize; 2],
    /// Wall time of assembly, factorisation and solve (s).
    pub seconds: f64,
}

/// Degree-of-freedom numbering: grain k has (u_x, u_y, φ) at 3k..3k+3; the two platens follow.
struct Dofs {
    free: Vec<Option<usize>>,
    prescribed: Vec<f64>,
}

impl Dofs {
    fn stamp(
        &self,
        a: usize,
        b: usize,
        v: f64,
        k: &mut Vec<Triplet<usize, usize, f64>>,
        f: &mut [f64],
    ) {
        match (self.free[a], self.free[b]) {
            (Some(i), Some(j)) => k.push(Triplet::new(i, j, v)),
            (Some(i), None) => f[i] -= v * self.prescribed[b],
            _ => {}
        }
    }
}

/// Solves the small-strain uniaxial compression of `specimen`'s joints with contact moduli
/// `materials` (k_n, k_s of every joint from [`stiffness_per_area`], the interface radii as
/// installed). Linear in the moduli: scaling every E* by a scales E by a and leaves ν alone.
pub fn uniaxial_response<P>(
    specimen: &Specimen<MaterialContact, P>,
    materials: &PhaseTable<ElasticProps>,
    params: &ElasticProbeParams,
) -> Result<ElasticResponse> {
    let start = Instant::now();
    materials.validate()?;
    let p = &specimen.particles;
    let n = p.len();
    let t = p.thickness;
    if n < 2 {
        return Err(CalibrationError::MissingInput {
            stage: "elastic probe",
            what: "a specimen of at least two grains",
        });
    }
    let mean_r = p.radius.iter().sum::<f64>() / n as f64;
    let (mut bottom, mut top, mut left, mut right) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for k in 0..n {
        let (x, r) = (p.position[k], p.radius[k]);
        bottom = bottom.min(x.y - r);
        top = top.max(x.y + r);
        left = left.min(x.x - r);
        right = right.max(x.x + r);
    }
    let h0 = top - bottom;
    let width = specimen.max.x - specimen.min.x;
    let reach = params.engage * mean_r;
    let on_bottom: Vec<usize> = (0..n)
        .filter(|&k| p.position[k].y - p.radius[k] <= bottom + reach)
        .collect();
    let on_top: Vec<usize> = (0..n)
        .filter(|&k| p.position[k].y + p.radius[k] >= top - reach)
        .collect();

    // prescribed: the two platens (bottom held, top moved by −Δ) and grain 0's u_x
    let delta = 1e-6 * h0;
    let (pb, pt) = (3 * n, 3 * n + 1);
    let mut free = vec![None; 3 * n + 2];
    let mut prescribed = vec![0.0; 3 * n + 2];
    prescribed[pt] = -delta;
    let mut m = 0;
    for (d, slot) in free.iter_mut().enumerate().take(3 * n) {
        if d != 0 {
            *slot = Some(m);
            m += 1;
        }
    }
    let dofs = Dofs { free, prescribed };
    let mut triplets = Vec::new();
    let mut rhs = vec![0.0; m];

    let mut joints = 0;
    for c in &specimen.contacts {
        let MaterialContact::Joint(st) = c.state else {
            continue;
        };
        joints += 1;
        let (i, j) = (c.i as usize, c.j as usize);
        let kin = ContactKinematics::disk_disk(
            &DiskState::of_particle(p, i),
            &DiskState::of_particle(p, j),
            t,
            1.0,
        );
        let (kn, ks) = stiffness_per_area(&kin, materials);
        let area = 2.0 * st.radius * t;
        let stiff = [kn * area, ks * area, kn * 2.0 / 3.0 * st.radius.powi(3) * t];
        let (nv, tv) = (kin.normal, kin.tangent());
        let a1 = kin.radius1 + 0.5 * kin.gap;
        let a2 = kin.radius2 + 0.5 * kin.gap;
        let idx = [3 * i, 3 * i + 1, 3 * i + 2, 3 * j, 3 * j + 1, 3 * j + 2];
        // rotations are solved for as lengths ψ = R̄φ, which keeps the matrix's entries within
        // a few orders of magnitude of one another (k_n·⅔R³t against k_n·2Rt)
        let s = 1.0 / mean_r;
        let rows = [
            [-nv.x, -nv.y, 0.0, nv.x, nv.y, 0.0],
            [-tv.x, -tv.y, -a1 * s, tv.x, tv.y, -a2 * s],
            [0.0, 0.0, -s, 0.0, 0.0, s],
        ];
        for (b, kb) in rows.iter().zip(stiff) {
            for (r, &dr) in idx.iter().enumerate() {
                for (s, &ds) in idx.iter().enumerate() {
                    let v = kb * b[r] * b[s];
                    if v != 0.0 {
                        dofs.stamp(dr, ds, v, &mut triplets, &mut rhs);
                    }
                }
            }
        }
    }
    let wall = |k: usize| 2.0 * materials.get(p.phase[k]).modulus * t;
    for (set, platen) in [(&on_bottom, pb), (&on_top, pt)] {
        for &k in set.iter() {
            let (u, w) = (3 * k + 1, wall(k));
            dofs.stamp(u, u, w, &mut triplets, &mut rhs);
            dofs.stamp(u, platen, -w, &mut triplets, &mut rhs);
        }
    }

    let singular = |message: String| CalibrationError::ElasticSolve { dofs: m, message };
    let k = SparseColMat::<usize, f64>::try_new_from_triplets(m, m, &triplets)
        .map_err(|e| singular(format!("{e:?}")))?;
    let llt = k.sp_cholesky(Side::Lower).map_err(|e| {
        singular(format!(
            "the network is not positive definite ({e:?}): a grain or cluster without joints"
        ))
    })?;
    let mut b = Mat::<f64>::from_fn(m, 1, |r, _| rhs[r]);
    llt.solve_in_place(b.as_mut());
    let u = |d: usize| dofs.free[d].map_or(dofs.prescribed[d], |r| b[(r, 0)]);

    let force: f64 = on_top
        .iter()
        .map(|&k| wall(k) * (u(3 * k + 1) - dofs.prescribed[pt]))
        .sum();
    let axial = delta / h0;
    let modulus = force / (width * t) / axial;
    let centre = 0.5 * (bottom + top);
    let band = 0.5 * params.side_gauge_height * h0;
    let side_reach = params.side_reach * mean_r;
    let gauge = |pick: &dyn Fn(usize) -> bool| -> Result<(f64, f64)> {
        let members: Vec<usize> = (0..n)
            .filter(|&k| (p.position[k].y - centre).abs() <= band && pick(k))
            .collect();
        if members.is_empty() {
            return Err(CalibrationError::MissingInput {
                stage: "elastic probe",
                what: "grains in both side gauges",
            });
        }
        let c = members.len() as f64;
        Ok((
            members.iter().map(|&k| p.position[k].x).sum::<f64>() / c,
            members.iter().map(|&k| u(3 * k)).sum::<f64>() / c,
        ))
    };
    let (xl, ul) = gauge(&|k| p.position[k].x - p.radius[k] <= left + side_reach)?;
    let (xr, ur) = gauge(&|k| p.position[k].x + p.radius[k] >= right - side_reach)?;
    let lateral = (ur - ul) / (xr - xl);
    let poisson = lateral / axial;
    if !(modulus.is_finite() && poisson.is_finite() && modulus > 0.0) {
        return Err(singular(format!(
            "non-physical response E = {modulus} Pa, ν = {poisson}"
        )));
    }
    Ok(ElasticResponse {
        modulus,
        poisson,
        joints,
        dofs: m,
        platen_grains: [on_bottom.len(), on_top.len()],
        seconds: start.elapsed().as_secs_f64(),
    })
}
