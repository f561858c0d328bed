//! Legacy ASCII VTK (`.vtk`, POLYDATA) for ParaView: particles as points with radius, phase
//! and damage scalars (render with the Glyph filter, scale by `radius`), the contact-force
//! network as lines with normal and shear force, the cracks as points with their mode.

use std::fmt::Write as _;

use mesodem_contact::BreakMode;
use mesodem_core::{Particles, Phase};
use mesodem_protocols::ForceSegment;
use mesodem_scene::Crack;

/// Particles as points. `damage[k]` ∈ [0, 1] per particle (e.g. the share of its bonds broken).
#[must_use]
pub fn particles_vtk(title: &str, p: &Particles, damage: &[f64]) -> String {
    let n = p.len();
    let mut s = format!(
        "# vtk DataFile Version 3.0\n{title}\nASCII\nDATASET POLYDATA\nPOINTS {n} double\n"
    );
    for x in &p.position {
        let _ = writeln!(s, "{:.9e} {:.9e} 0", x.x, x.y);
    }
    let _ = writeln!(s, "VERTICES {n} {}", 2 * n);
    for k in 0..n {
        let _ = writeln!(s, "1 {k}");
    }
    let _ = writeln!(
        s,
        "POINT_DATA {n}\nSCALARS radius double 1\nLOOKUP_TABLE default"
    );
    for r in &p.radius {
        let _ = writeln!(s, "{r:.9e}");
    }
    s.push_str("SCALARS phase int 1\nLOOKUP_TABLE default\n");
    for ph in &p.phase {
        s.push_str(if *ph == Phase::Aggregate {
            "1\n"
        } else {
            "0\n"
        });
    }
    s.push_str("SCALARS damage double 1\nLOOKUP_TABLE default\n");
    for k in 0..n {
        let _ = writeln!(s, "{:.6}", damage.get(k).copied().unwrap_or(0.0));
    }
    s
}

/// The force network as lines between particle centres, with cell scalars `normal_force`
/// (N, tension positive) and `shear_force` (N).
#[must_use]
pub fn network_vtk(title: &str, net: &[ForceSegment]) -> String {
    let m = net.len();
    let mut s = format!(
        "# vtk DataFile Version 3.0\n{title}\nASCII\nDATASET POLYDATA\nPOINTS {} double\n",
        2 * m
    );
    for f in net {
        let _ = writeln!(
            s,
            "{:.9e} {:.9e} 0\n{:.9e} {:.9e} 0",
            f.a.x, f.a.y, f.b.x, f.b.y
        );
    }
    let _ = writeln!(s, "LINES {m} {}", 3 * m);
    for k in 0..m {
        let _ = writeln!(s, "2 {} {}", 2 * k, 2 * k + 1);
    }
    let _ = writeln!(
        s,
        "CELL_DATA {m}\nSCALARS normal_force double 1\nLOOKUP_TABLE default"
    );
    for f in net {
        let _ = writeln!(s, "{:.6e}", f.normal_force);
    }
    s.push_str("SCALARS shear_force double 1\nLOOKUP_TABLE default\n");
    for f in net {
        let _ = writeln!(s, "{:.6e}", f.shear_force);
    }
    s
}

/// The cracks (broken elements) as points with `mode` (0 tension, 1 shear) and `step`.
#[must_use]
pub fn cracks_vtk(title: &str, cracks: &[Crack]) -> String {
    let m = cracks.len();
    let mut s = format!(
        "# vtk DataFile Version 3.0\n{title}\nASCII\nDATASET POLYDATA\nPOINTS {m} double\n"
    );
    for c in cracks {
        let _ = writeln!(s, "{:.9e} {:.9e} 0", c.point.x, c.point.y);
    }
    let _ = writeln!(s, "VERTICES {m} {}", 2 * m);
    for k in 0..m {
        let _ = writeln!(s, "1 {k}");
    }
    let _ = writeln!(
        s,
        "POINT_DATA {m}\nSCALARS mode int 1\nLOOKUP_TABLE default"
    );
    for c in cracks {
        s.push_str(if c.mode == BreakMode::Shear {
            "1\n"
        } else {
            "0\n"
        });
    }
    s.push_str("SCALARS step double 1\nLOOKUP_TABLE default\n");
    for c in cracks {
        let _ = writeln!(s, "{}", c.step);
    }
    s
}

/// Per-particle damage: broken elements touching the particle over the most touching any
/// particle (0 when nothing broke).
#[must_use]
pub fn crack_damage(n: usize, cracks: &[Crack]) -> Vec<f64> {
    let mut count = vec![0u32; n];
    for c in cracks {
        for id in [c.particles.0, c.particles.1] {
            if let Some(k) = count.get_mut(id.index()) {
                *k += 1;
            }
        }
    }
    let max = count.iter().copied().max().unwrap_or(0).max(1);
    count
        .iter()
        .map(|&k| f64::from(k) / f64::from(max))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesodem_core::Vec2;

    #[test]
    fn files_are_well_formed() {
        let mut p = Particles::new(1.0);
        p.push_disk(Vec2::ZERO, 1e-3, 2100.0, Phase::Paste).unwrap();
        p.push_disk(Vec2::new(2e-3, 0.0), 1e-3, 2700.0, Phase::Aggregate)
            .unwrap();
        let s = particles_vtk("t", &p, &[0.0, 1.0]);
        assert!(s.starts_with("# vtk DataFile Version 3.0\n"));
        assert!(
            s.contains("POINTS 2 double")
                && s.contains("VERTICES 2 4")
                && s.contains("POINT_DATA 2")
        );
        let net = [ForceSegment {
            a: Vec2::ZERO,
            b: Vec2::X,
            normal_force: 1.0,
            shear_force: -2.0,
        }];
        let s = network_vtk("n", &net);
        assert!(
            s.contains("POINTS 2 double")
                && s.contains("LINES 1 3\n2 0 1")
                && s.contains("CELL_DATA 1")
        );
        assert_eq!(crack_damage(3, &[]), vec![0.0; 3]);
    }
}
