//! Static (lower-bound) approach: linear stress triangles with discontinuities on every
//! interior edge (Lysmer 1970; Sloan 1988; Makrodimopoulos & Martin 2006; Lyamin & Sloan 2002).
//!
//! Each triangle carries its own nodal stresses σ^k = [σ_rr, σ_zz, σ_θθ, σ_rz] at its three
//! vertices, interpolated linearly. The field is statically admissible when
//!
//! - equilibrium holds pointwise: plane strain ∂σ_rr/∂r + ∂σ_rz/∂z = 0,
//!   ∂σ_rz/∂r + ∂σ_zz/∂z = 0 (two rows per triangle, the gradients are constant);
//!   axisymmetry: the linear fields are the weighted stresses T = rσ (T_rr, T_zz, T_rz, and
//!   T_θθ = rσ_θθ with σ_θθ constant per triangle), for which the equilibrium equations
//!   ∂T_rr/∂r + ∂T_rz/∂z − σ_θθ = 0 and ∂T_rz/∂r + ∂T_zz/∂z = 0 are exact with constant
//!   gradients. (A linear σ with exact axisymmetric equilibrium would force σ_rz ∝ r in every
//!   triangle; the weighted field has no such restriction.) T = 0 is imposed at the axis
//!   vertices, so σ = T/r stays bounded in every triangle;
//! - the traction σ·n is continuous across every interior edge (at both end points);
//! - the free surface carries no traction, the plane-strain symmetry line no shear, the contact
//!   face no shear and a compressive normal traction (unilateral, frictionless);
//! - σ lies in the strength domain at every vertex (hence everywhere, by convexity; in
//!   axisymmetry the condition r·(σ ∈ G) is affine in T and r, so the same holds).
//!
//! The truncated boundary carries whatever traction the field needs, so the bound holds for the
//! half-space once the domain contains the collapse mechanism (checked by enlarging it). The
//! limit load P = ∫ p n_z dS over the contact is maximised.

use crate::conic::ConicProgram;
use crate::error::Result;
use crate::mesh::{Boundary, Mesh, signed_area};
use crate::problem::{BoundResult, IndentationProblem, Symmetry};
use std::collections::HashMap;
use std::f64::consts::PI;

/// Column of stress component `c` at local vertex `k` of triangle `e`.
fn col(e: usize, k: usize, c: usize) -> usize {
    (e * 3 + k) * 4 + c
}

/// Traction rows (t_r, t_z) of the stress at (e, k) on normal n.
fn traction(e: usize, k: usize, n: [f64; 2]) -> [Vec<(usize, f64)>; 2] {
    [
        vec![(col(e, k, 0), n[0]), (col(e, k, 3), n[1])],
        vec![(col(e, k, 3), n[0]), (col(e, k, 1), n[1])],
    ]
}

fn tri_node(mesh: &Mesh, e: usize, k: usize) -> usize {
    mesh.triangles[e][k]
}

/// Solves the static approach.
pub fn solve(p: &IndentationProblem<'_>) -> Result<BoundResult> {
    let t0 = std::time::Instant::now();
    let mesh = Mesh::indentation(p.indenter, p.mesh)?;
    let ne = mesh.triangles.len();
    let load = 12 * ne;
    let mut prog = ConicProgram::new(load + 1);
    prog.cost(load, -1.0);
    let axi = p.symmetry == Symmetry::Axisymmetric;

    // equilibrium inside each triangle
    for (e, &tri) in mesh.triangles.iter().enumerate() {
        let x = tri.map(|v| mesh.nodes[v]);
        let a2 = signed_area(&mesh.nodes, tri);
        // ∇L_k = (b_k, c_k)/(2A)
        let b = [x[1][1] - x[2][1], x[2][1] - x[0][1], x[0][1] - x[1][1]];
        let c = [x[2][0] - x[1][0], x[0][0] - x[2][0], x[1][0] - x[0][0]];
        let div = |cr: usize, cz: usize, w: f64| -> Vec<(usize, f64)> {
            (0..3)
                .flat_map(|k| {
                    [
                        (col(e, k, cr), w * b[k] / a2),
                        (col(e, k, cz), w * c[k] / a2),
                    ]
                })
                .collect()
        };
        if axi {
            // variables T = rσ: r(∂σ_rr/∂r + ∂σ_rz/∂z) + σ_rr − σ_θθ = 0 is
            // ∂T_rr/∂r + ∂T_rz/∂z = σ_θθ (constant per triangle, T_θθ = rσ_θθ at the vertices);
            // r(∂σ_rz/∂r + ∂σ_zz/∂z) + σ_rz = 0 is ∂T_rz/∂r + ∂T_zz/∂z = 0
            for (m, xm) in x.iter().enumerate() {
                let mut row = div(0, 3, -xm[0]);
                row.push((col(e, m, 2), 1.0));
                prog.equal(row, 0.0);
            }
            prog.equal(div(3, 1, 1.0), 0.0);
        } else {
            prog.equal(div(0, 3, 1.0), 0.0);
            prog.equal(div(3, 1, 1.0), 0.0);
        }
    }

    // interior edges: traction continuity
    let mut edges: HashMap<(usize, usize), (usize, usize)> = HashMap::new();
    for (e, &tri) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            if let Some(&(e2, k2)) = edges.get(&(b, a)) {
                // this edge a→b in e, b→a in e2 (local start k2 is node b)
                let n = mesh.outward_normal(a, b);
                let pairs = [(k, (k2 + 1) % 3), ((k + 1) % 3, k2)];
                for (ke, ke2) in pairs {
                    if axi && mesh.nodes[mesh.triangles[e][ke]][0].abs() < 1e-12 {
                        continue; // T = 0 on both sides of an axis node
                    }
                    let t1 = traction(e, ke, n);
                    let t2 = traction(e2, ke2, n);
                    for (r1, r2) in t1.into_iter().zip(t2) {
                        let mut row = r1;
                        row.extend(r2.into_iter().map(|(j, v)| (j, -v)));
                        prog.equal(row, 0.0);
                    }
                }
                edges.remove(&(b, a));
            } else {
                edges.insert((a, b), (e, k));
            }
        }
    }

    // boundary edges: what remains in `edges`
    let mut load_row = vec![(load, 1.0)];
    let area = if axi { PI } else { 1.0 };
    for &(a, b, kind) in &mesh.boundary {
        let &(e, k) = edges.get(&(a, b)).expect("boundary edge of a triangle");
        let n = mesh.outward_normal(a, b);
        let ends = [k, (k + 1) % 3];
        match kind {
            Boundary::Far => {}
            Boundary::Free => {
                for &kk in &ends {
                    for row in traction(e, kk, n) {
                        prog.equal(row, 0.0);
                    }
                }
            }
            Boundary::Axis => {
                if !axi {
                    for &kk in &ends {
                        prog.equal(vec![(col(e, kk, 3), 1.0)], 0.0);
                    }
                }
            }
            Boundary::Contact => {
                let (pa, pb) = (mesh.nodes[a], mesh.nodes[b]);
                let len = (pb[0] - pa[0]).hypot(pb[1] - pa[1]);
                // normal stress σ_nn = n·σ·n; shear t·τ with τ = (−n_z, n_r)
                let tau = [-n[1], n[0]];
                for &kk in &ends {
                    let [tr, tz] = traction(e, kk, n);
                    let dot = |v: [f64; 2]| -> Vec<(usize, f64)> {
                        tr.iter()
                            .map(|&(j, c)| (j, c * v[0]))
                            .chain(tz.iter().map(|&(j, c)| (j, c * v[1])))
                            .collect()
                    };
                    // on the axis under a flat punch the shear row repeats σ_rz = 0 (axis row
                    // or axisymmetric equilibrium): a repeated row makes the KKT system singular
                    let on_axis = mesh.nodes[tri_node(&mesh, e, kk)][0].abs() < 1e-12;
                    if axi && on_axis {
                        continue; // T = 0 there: the rows would repeat the axis rows
                    }
                    if !(on_axis && n[0].abs() < 1e-12) {
                        prog.equal(dot(tau), 0.0);
                    }
                    let snn = dot(n);
                    prog.at_most(snn.clone(), 0.0);
                    // P = ∫ p n_z dS / area, p = −σ_nn linear along the edge
                    // axisymmetry: 2π∫ p r dS with p r = −T_nn linear along the edge
                    let w = if axi { PI * len } else { 0.5 * len };
                    load_row.extend(snn.into_iter().map(|(j, c)| (j, c * w * n[1] / area)));
                }
            }
        }
    }
    prog.equal(load_row, 0.0);

    // strength at every vertex; in axisymmetry r·(g·σ + h) = g·T + h r, which is linear
    // in (r, z) over a triangle, so the vertices suffice there too
    let cones = p.criterion.cones();
    for (e, &tri) in mesh.triangles.iter().enumerate() {
        for (k, &v) in tri.iter().enumerate() {
            let scale = if axi { mesh.nodes[v][0] } else { 1.0 };
            if axi && scale.abs() < 1e-12 {
                // r = 0: the cone r·(σ ∈ G) has no interior; impose T = 0 instead
                for c in [0, 1, 3] {
                    prog.equal(vec![(col(e, k, c), 1.0)], 0.0);
                }
                continue;
            }
            for cone in &cones {
                prog.cone(
                    cone.rows
                        .iter()
                        .map(|(g, h)| ((0..4).map(|c| (col(e, k, c), g[c])).collect(), h * scale))
                        .collect(),
                );
            }
        }
    }
    let sol = prog.solve("lower")?;
    Ok(BoundResult::from_solution(sol.x[load], &sol, ne, &prog, t0))
}
