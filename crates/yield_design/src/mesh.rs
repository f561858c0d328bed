//! Structured, graded triangle meshes of the indented half-space (current configuration).
//!
//! Lengths are in units of the contact radius a (a = 1). The domain is
//! 0 ≤ r ≤ R, −D ≤ z ≤ s(r), with the indented surface s(r) = −(1 − r)·cot θ under a cone of
//! half-angle θ (r < 1) and s = 0 elsewhere (no pile-up or sink-in: the contact radius is
//! imposed, as in the yield-design hardness of Ganneau, Constantinides & Ulm 2006). A flat
//! punch has s ≡ 0. The r-knots are graded geometrically toward the contact edge r = 1 from
//! both sides, the depth knots toward the surface; each quadrilateral cell is cut into four
//! triangles through its centre, so the mesh fans around the edge singularity.

use crate::error::Result;
use mesodem_core::checks::{at_least, in_open, positive};
use mesodem_core::{Interval, InvalidValue};

/// Rigid, frictionless indenter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Indenter {
    /// Flat punch (strip in plane strain, circular in axisymmetry).
    FlatPunch,
    /// Cone (wedge in plane strain) of the given half-angle, radians.
    Cone {
        /// Half-angle θ between the axis and the face, radians.
        half_angle: f64,
    },
}

impl Indenter {
    /// The Berkovich-equivalent cone: tan θ = √(24.56/π), θ = 70.32° (the cone of equal area
    /// function, as in Ganneau, Constantinides & Ulm 2006; 24.56 from the NIMS documentation,
    /// `doc/models.rst`).
    pub fn berkovich_equivalent() -> Self {
        Self::Cone {
            half_angle: 70.32_f64.to_radians(),
        }
    }

    /// Surface height s(r) of the indented configuration (a = 1).
    pub fn surface(self, r: f64) -> f64 {
        match self {
            Self::FlatPunch => 0.0,
            Self::Cone { half_angle } => -(1.0 - r).max(0.0) / half_angle.tan(),
        }
    }

    fn validate(self) -> Result<()> {
        if let Self::Cone { half_angle } = self {
            let d = half_angle.to_degrees();
            in_open("cone half-angle (degrees)", d, 0.0, 90.0)?;
        }
        Ok(())
    }
}

/// Mesh size and grading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshParams {
    /// Cells across the contact (0 ≤ r ≤ 1).
    pub n_contact: usize,
    /// Cells outside the contact (1 ≤ r ≤ R).
    pub n_outside: usize,
    /// Cells over the depth.
    pub n_depth: usize,
    /// Domain radius R (contact radii).
    pub extent: f64,
    /// Domain depth D below z = 0 (contact radii).
    pub depth: f64,
    /// Largest over smallest cell size in each graded direction.
    pub grading: f64,
}

impl MeshParams {
    /// A coarse mesh for tests (a few hundred triangles).
    pub fn coarse() -> Self {
        Self {
            n_contact: 6,
            n_outside: 8,
            n_depth: 8,
            extent: 4.0,
            depth: 3.0,
            grading: 8.0,
        }
    }

    fn validate(&self) -> Result<()> {
        for (name, n) in [
            ("n_contact", self.n_contact),
            ("n_outside", self.n_outside),
            ("n_depth", self.n_depth),
        ] {
            InvalidValue::check(name, n as f64, Interval::closed(2.0, 2000.0))?;
        }
        // contact radii: the domain reaches past the contact (extent > 1) and below it
        InvalidValue::check("extent", self.extent, Interval::open(1.0, f64::INFINITY))?;
        positive("depth", self.depth)?;
        at_least("grading", self.grading, 1.0)?;
        Ok(())
    }
}

/// Kind of a boundary edge.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Boundary {
    /// Symmetry axis r = 0.
    Axis,
    /// Contact with the indenter (frictionless).
    Contact,
    /// Traction-free surface.
    Free,
    /// Truncation of the half-space (supported there).
    Far,
}

/// A triangle mesh with labelled boundary edges.
#[derive(Debug, Clone)]
pub struct Mesh {
    /// Node coordinates (r, z).
    pub nodes: Vec<[f64; 2]>,
    /// Triangles, counter-clockwise.
    pub triangles: Vec<[usize; 3]>,
    /// Boundary edges (node, node, kind), with the domain on the left of node → node.
    pub boundary: Vec<(usize, usize, Boundary)>,
    /// Parameters it was built from.
    pub params: MeshParams,
}

/// n + 1 knots on [0, 1], sizes growing geometrically from 0 with size ratio `grading`.
fn graded(n: usize, grading: f64) -> Vec<f64> {
    let q = grading.powf(1.0 / (n as f64 - 1.0).max(1.0));
    let sizes: Vec<f64> = (0..n).map(|k| q.powi(k as i32)).collect();
    let total: f64 = sizes.iter().sum();
    let mut x = vec![0.0];
    let mut acc = 0.0;
    for s in sizes {
        acc += s;
        x.push(acc / total);
    }
    x[n] = 1.0;
    x
}

impl Mesh {
    /// Builds the mesh of the module doc.
    pub fn indentation(indenter: Indenter, p: MeshParams) -> Result<Self> {
        indenter.validate()?;
        p.validate()?;
        let mut r: Vec<f64> = graded(p.n_contact, p.grading)
            .iter()
            .rev()
            .map(|x| 1.0 - x)
            .collect();
        r.extend(
            graded(p.n_outside, p.grading)
                .iter()
                .skip(1)
                .map(|x| 1.0 + (p.extent - 1.0) * x),
        );
        let t = graded(p.n_depth, p.grading);
        let (nr, nt) = (r.len(), t.len());
        let mut nodes = Vec::with_capacity(nr * nt + (nr - 1) * (nt - 1));
        for &tj in &t {
            for &ri in &r {
                let s = indenter.surface(ri);
                nodes.push([ri, s + tj * (-p.depth - s)]);
            }
        }
        let id = |i: usize, j: usize| j * nr + i;
        let mut triangles = Vec::with_capacity(4 * (nr - 1) * (nt - 1));
        for j in 0..nt - 1 {
            for i in 0..nr - 1 {
                let c = [id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)];
                let mut m = [0.0; 2];
                for &k in &c {
                    m[0] += 0.25 * nodes[k][0];
                    m[1] += 0.25 * nodes[k][1];
                }
                let mid = nodes.len();
                nodes.push(m);
                for k in 0..4 {
                    let (a, b) = (c[k], c[(k + 1) % 4]);
                    let tri = [a, b, mid];
                    triangles.push(if signed_area(&nodes, tri) > 0.0 {
                        tri
                    } else {
                        [b, a, mid]
                    });
                }
            }
        }
        let mut boundary = Vec::new();
        for i in 0..nr - 1 {
            // top surface, traversed with the domain (below) on the left: from r_{i+1} to r_i
            let kind = if r[i + 1] <= 1.0 + 1e-12 {
                Boundary::Contact
            } else {
                Boundary::Free
            };
            boundary.push((id(i + 1, 0), id(i, 0), kind));
            boundary.push((id(i, nt - 1), id(i + 1, nt - 1), Boundary::Far));
        }
        for j in 0..nt - 1 {
            boundary.push((id(0, j), id(0, j + 1), Boundary::Axis));
            boundary.push((id(nr - 1, j + 1), id(nr - 1, j), Boundary::Far));
        }
        Ok(Self {
            nodes,
            triangles,
            boundary,
            params: p,
        })
    }

    /// Outward unit normal of the boundary edge a → b (domain on the left).
    pub fn outward_normal(&self, a: usize, b: usize) -> [f64; 2] {
        let (pa, pb) = (self.nodes[a], self.nodes[b]);
        let (dx, dy) = (pb[0] - pa[0], pb[1] - pa[1]);
        let l = dx.hypot(dy);
        [dy / l, -dx / l]
    }
}

/// Twice the signed area of a triangle.
pub fn signed_area(nodes: &[[f64; 2]], t: [usize; 3]) -> f64 {
    let (a, b, c) = (nodes[t[0]], nodes[t[1]], nodes[t[2]]);
    (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::YieldDesignError;

    /// Triangles tile the domain: their areas sum to the domain area; contact normals point
    /// up and out of the cone face.
    #[test]
    fn mesh_tiles_the_indented_domain() {
        let cone = Indenter::berkovich_equivalent();
        let m = Mesh::indentation(cone, MeshParams::coarse()).unwrap();
        let area: f64 = m
            .triangles
            .iter()
            .map(|&t| 0.5 * signed_area(&m.nodes, t))
            .sum();
        let cot = 1.0 / 70.32_f64.to_radians().tan();
        // R·D minus the conical imprint ∫₀¹ (1 − r) cot θ dr
        assert!((area - (4.0 * 3.0 - 0.5 * cot)).abs() < 1e-12);
        assert!(m.triangles.iter().all(|&t| signed_area(&m.nodes, t) > 0.0));
        for &(a, b, k) in &m.boundary {
            if k == Boundary::Contact {
                let n = m.outward_normal(a, b);
                assert!((n[1] - 70.32_f64.to_radians().sin()).abs() < 1e-12);
                assert!(n[0] < 0.0);
            }
        }
    }

    /// A cell count outside 2..=2000 is refused with the one invalid-value shape, naming the
    /// count and its range.
    #[test]
    fn cell_counts_outside_their_range_are_refused_by_name() {
        let cone = Indenter::berkovich_equivalent();
        for (n_depth, admissible) in [(1, false), (2, true), (2000, true), (2001, false)] {
            let p = MeshParams {
                n_depth,
                ..MeshParams::coarse()
            };
            match p.validate() {
                Ok(()) => assert!(admissible, "n_depth = {n_depth} accepted"),
                Err(YieldDesignError::Invalid(e)) => {
                    assert!(!admissible, "n_depth = {n_depth} refused");
                    assert_eq!((e.name, e.value), ("n_depth", n_depth as f64));
                    assert_eq!(e.range, Interval::closed(2.0, 2000.0));
                }
                Err(other) => panic!("unexpected error {other}"),
            }
        }
        let bad = MeshParams {
            n_contact: 0,
            ..MeshParams::coarse()
        };
        assert!(Mesh::indentation(cone, bad).is_err());
    }
}
