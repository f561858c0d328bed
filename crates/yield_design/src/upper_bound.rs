//! Kinematic (upper-bound) approach: continuous quadratic velocities on six-node triangles
//! (Makrodimopoulos & Martin 2007; Yu, Sloan & Kleeman 1994), solved in its conic dual.
//!
//! The kinematic bound is P⁺ = min ∫ π(d(v)) dΩ over velocity fields v with v·n = U·n on the
//! contact (U the unit indenter velocity, bilateral, frictionless), v_r = 0 on the axis and
//! v = 0 on the truncated boundary; π is the support function of the strength domain G. The
//! dissipation integral is replaced by a quadrature Σ_q w_q π(d_q). Its conic dual, solved here,
//! is the "mixed" problem: maximise P over stresses σ_q ∈ G at the quadrature points and normal
//! contact forces p_i at the contact nodes, subject to the discrete virtual-power equations
//! Σ_q w_q B_qᵀσ_q + Σ_i p_i n_i = 0 on every free velocity degree of freedom and
//! P = Σ_i p_i n_{z,i}/A. Strong duality makes both optima equal.
//!
//! Plane strain: the strain rate is linear in a six-node triangle, π is convex, so the vertex
//! rule (weights A/3 at the vertices) over-estimates ∫π: the result is a strict upper bound
//! (Makrodimopoulos & Martin 2007). Axisymmetry: d_θθ = v_r/r is not polynomial; the
//! three-point interior rule (barycentric (2/3, 1/6, 1/6), weights 2πr_q A/3) is used, so
//! the axisymmetric result is an upper bound up to that quadrature (not strict).
//! Bilateral contact bounds the unilateral problem from above as well.

use crate::conic::ConicProgram;
use crate::error::Result;
use crate::mesh::{Boundary, Mesh, signed_area};
use crate::problem::{BoundResult, IndentationProblem, Symmetry};
use std::collections::HashMap;
use std::f64::consts::PI;

/// Quadratic shape functions at barycentric L and their (r, z) gradients.
fn p2(l: [f64; 3], gl: [[f64; 2]; 3]) -> ([f64; 6], [[f64; 2]; 6]) {
    let mut n = [0.0; 6];
    let mut g = [[0.0; 2]; 6];
    for i in 0..3 {
        n[i] = l[i] * (2.0 * l[i] - 1.0);
        for d in 0..2 {
            g[i][d] = (4.0 * l[i] - 1.0) * gl[i][d];
        }
        // mid-edge node between vertex i and i+1
        let j = (i + 1) % 3;
        n[3 + i] = 4.0 * l[i] * l[j];
        for d in 0..2 {
            g[3 + i][d] = 4.0 * (l[i] * gl[j][d] + l[j] * gl[i][d]);
        }
    }
    (n, g)
}

/// Solves the kinematic approach (through its dual).
pub fn solve(p: &IndentationProblem<'_>) -> Result<BoundResult> {
    let t0 = std::time::Instant::now();
    let mesh = Mesh::indentation(p.indenter, p.mesh)?;
    let axi = p.symmetry == Symmetry::Axisymmetric;
    let ne = mesh.triangles.len();

    // six-node connectivity: vertices, then one node per edge
    let mut pos = mesh.nodes.clone();
    let mut mid: HashMap<(usize, usize), usize> = HashMap::new();
    let mut conn = Vec::with_capacity(ne);
    for &t in &mesh.triangles {
        let mut c = [t[0], t[1], t[2], 0, 0, 0];
        for i in 0..3 {
            let (a, b) = (t[i], t[(i + 1) % 3]);
            let key = (a.min(b), a.max(b));
            c[3 + i] = *mid.entry(key).or_insert_with(|| {
                let (pa, pb) = (pos[a], pos[b]);
                pos.push([0.5 * (pa[0] + pb[0]), 0.5 * (pa[1] + pb[1])]);
                pos.len() - 1
            });
        }
        conn.push(c);
    }
    let nn = pos.len();

    // boundary nodes: fixed components and contact normals
    let mut fixed = vec![[false; 2]; nn];
    let mut normal: Vec<Option<[f64; 2]>> = vec![None; nn];
    for &(a, b, kind) in &mesh.boundary {
        let m = mid[&(a.min(b), a.max(b))];
        for v in [a, b, m] {
            match kind {
                Boundary::Far => fixed[v] = [true, true],
                Boundary::Axis => fixed[v][0] = true,
                Boundary::Contact => normal[v] = Some(mesh.outward_normal(a, b)),
                Boundary::Free => {}
            }
        }
    }
    // equation index of each free dof
    let mut eq = vec![[usize::MAX; 2]; nn];
    let mut neq = 0;
    for v in 0..nn {
        for d in 0..2 {
            if !fixed[v][d] {
                eq[v][d] = neq;
                neq += 1;
            }
        }
    }
    let contact: Vec<usize> = (0..nn).filter(|&v| normal[v].is_some()).collect();
    let nq = 3;
    let nsig = ne * nq * 4;
    let pcol = |i: usize| nsig + i;
    let load = nsig + contact.len();
    let mut prog = ConicProgram::new(load + 1);
    prog.cost(load, -1.0);
    let mut rows: Vec<Vec<(usize, f64)>> = vec![Vec::new(); neq];

    let rule: [[f64; 3]; 3] = if axi {
        let (a, b) = (2.0 / 3.0, 1.0 / 6.0);
        [[a, b, b], [b, a, b], [b, b, a]]
    } else {
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    };
    for (e, c) in conn.iter().enumerate() {
        let t = mesh.triangles[e];
        let x = t.map(|v| mesh.nodes[v]);
        let a2 = signed_area(&mesh.nodes, t);
        let gl = [
            [(x[1][1] - x[2][1]) / a2, (x[2][0] - x[1][0]) / a2],
            [(x[2][1] - x[0][1]) / a2, (x[0][0] - x[2][0]) / a2],
            [(x[0][1] - x[1][1]) / a2, (x[1][0] - x[0][0]) / a2],
        ];
        for (q, l) in rule.iter().enumerate() {
            let (n, g) = p2(*l, gl);
            let r = l[0] * x[0][0] + l[1] * x[1][0] + l[2] * x[2][0];
            let w = 0.5 * a2 / 3.0 * if axi { 2.0 * PI * r } else { 1.0 };
            let s = |comp: usize| (e * nq + q) * 4 + comp;
            for k in 0..6 {
                let v = c[k];
                // σ:d = σ_rr ∂v_r/∂r + σ_zz ∂v_z/∂z + σ_θθ v_r/r + σ_rz (∂v_r/∂z + ∂v_z/∂r)
                if eq[v][0] != usize::MAX {
                    let row = &mut rows[eq[v][0]];
                    row.push((s(0), w * g[k][0]));
                    row.push((s(3), w * g[k][1]));
                    if axi {
                        row.push((s(2), w * n[k] / r));
                    }
                }
                if eq[v][1] != usize::MAX {
                    let row = &mut rows[eq[v][1]];
                    row.push((s(1), w * g[k][1]));
                    row.push((s(3), w * g[k][0]));
                }
            }
        }
    }
    let area = if axi { PI } else { 1.0 };
    let mut load_row = vec![(load, 1.0)];
    for (i, &v) in contact.iter().enumerate() {
        let n = normal[v].expect("contact node");
        for d in 0..2 {
            if eq[v][d] != usize::MAX {
                rows[eq[v][d]].push((pcol(i), n[d]));
            }
        }
        load_row.push((pcol(i), -n[1] / area));
    }
    for row in rows {
        prog.equal(row, 0.0);
    }
    prog.equal(load_row, 0.0);

    let cones = p.criterion.cones();
    for e in 0..ne {
        for q in 0..nq {
            for cone in &cones {
                prog.cone(
                    cone.rows
                        .iter()
                        .map(|(g, h)| ((0..4).map(|c| ((e * nq + q) * 4 + c, g[c])).collect(), *h))
                        .collect(),
                );
            }
        }
    }
    let sol = prog.solve("upper")?;
    // the dual objective is the kinematic (primal) value: an upper bound even when the
    // solver stopped short of the optimum
    Ok(BoundResult::from_solution(
        -sol.dual_objective,
        &sol,
        ne,
        &prog,
        t0,
    ))
}
