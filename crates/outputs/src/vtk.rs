//! Legacy ASCII VTK (`.vtk`, POLYDATA, file version 3.0) for ParaView: particles as points
//! with id, radius, phase, damage, displacement and velocity (render with the Glyph filter,
//! scale by `radius`), the contact-force network as lines with normal and shear force, the
//! cracks as points with their mode.
//!
//! Every file opens in VTK's legacy reader without error: the title is one line of at most
//! 255 printable characters ([`vtk_title`]), and an empty set (no cracks, no contacts) is
//! written as an empty `UNSTRUCTURED_GRID` (`POINTS 0`, `CELLS 0 0`, `CELL_TYPES 0`, no data
//! sections): VTK reports "Error reading vertices" for a POLYDATA with `VERTICES 0 0` and
//! warns "No points read!" for any POLYDATA without points. The XML files and time series
//! are in [`crate::vtu`].

use std::fmt::Write as _;

use mesodem_contact::BreakMode;
use mesodem_core::{Particles, Phase};
use mesodem_protocols::ForceSegment;
use mesodem_scene::Crack;

/// The longest title VTK's legacy reader takes (its header line is 256 bytes).
pub const TITLE_MAX: usize = 255;

/// `title` as a legacy VTK header line: control characters (newlines included) become
/// spaces, runs of spaces one space, and the result is cut to [`TITLE_MAX`] bytes on a
/// character boundary; an empty title becomes `mesodem`.
#[must_use]
pub fn vtk_title(title: &str) -> String {
    let mut out = String::with_capacity(title.len().min(TITLE_MAX));
    for c in title.chars() {
        let c = if c.is_control() { ' ' } else { c };
        if c == ' ' && (out.is_empty() || out.ends_with(' ')) {
            continue;
        }
        if out.len() + c.len_utf8() > TITLE_MAX {
            break;
        }
        out.push(c);
    }
    let t = out.trim_end();
    if t.is_empty() {
        "mesodem".to_string()
    } else {
        t.to_string()
    }
}

/// One vertex cell per point (`VERTICES`), then the point data header and the first scalar
/// (`"<name> <type>"`) header; its `n` values follow.
fn vertices_with_point_data(s: &mut String, n: usize, first_scalar: &str) {
    let _ = writeln!(s, "VERTICES {n} {}", 2 * n);
    for k in 0..n {
        let _ = writeln!(s, "1 {k}");
    }
    let _ = writeln!(
        s,
        "POINT_DATA {n}\nSCALARS {first_scalar} 1\nLOOKUP_TABLE default"
    );
}

/// Header and points of a POLYDATA file; for no points, the whole file of an empty set.
fn polydata(title: &str, points: impl ExactSizeIterator<Item = [f64; 2]>) -> String {
    let n = points.len();
    if n == 0 {
        return format!(
            "# vtk DataFile Version 3.0\n{}\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 0 double\nCELLS 0 0\nCELL_TYPES 0\n",
            vtk_title(title)
        );
    }
    let mut s = format!(
        "# vtk DataFile Version 3.0\n{}\nASCII\nDATASET POLYDATA\nPOINTS {n} double\n",
        vtk_title(title)
    );
    for x in points {
        let _ = writeln!(s, "{:.9e} {:.9e} 0", x[0], x[1]);
    }
    s
}

/// Particles as points. `damage[k]` ∈ [0, 1] per particle (e.g. the share of its bonds
/// broken); `reference`, when given, holds each particle's position at the start (the
/// `displacement` vectors are position − reference; zero without it). Point data: `id`
/// (index in the store), `radius` (m), `phase` (0 paste, 1 aggregate), `damage`,
/// `displacement` (m), `velocity` (m/s).
#[must_use]
pub fn particles_vtk(title: &str, p: &Particles, damage: &[f64]) -> String {
    particles_vtk_with(title, p, damage, None)
}

/// [`particles_vtk`] with reference positions for the `displacement` vectors.
#[must_use]
pub fn particles_vtk_with(
    title: &str,
    p: &Particles,
    damage: &[f64],
    reference: Option<&[mesodem_core::Vec2]>,
) -> String {
    let n = p.len();
    let mut s = polydata(title, p.position.iter().map(|x| [x.x, x.y]));
    if n == 0 {
        return s;
    }
    vertices_with_point_data(&mut s, n, "radius double");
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
    s.push_str("SCALARS id int 1\nLOOKUP_TABLE default\n");
    for k in 0..n {
        let _ = writeln!(s, "{k}");
    }
    s.push_str("VECTORS displacement double\n");
    for (k, x) in p.position.iter().enumerate() {
        let u = reference
            .and_then(|r| r.get(k))
            .map_or(mesodem_core::Vec2::ZERO, |r| *x - *r);
        let _ = writeln!(s, "{:.9e} {:.9e} 0", u.x, u.y);
    }
    s.push_str("VECTORS velocity double\n");
    for v in &p.velocity {
        let _ = writeln!(s, "{:.9e} {:.9e} 0", v.x, v.y);
    }
    s
}

/// The force network as lines between particle centres, with cell scalars `normal_force`
/// (N, tension positive) and `shear_force` (N).
#[must_use]
pub fn network_vtk(title: &str, net: &[ForceSegment]) -> String {
    let m = net.len();
    let ends = net.iter().flat_map(|f| [[f.a.x, f.a.y], [f.b.x, f.b.y]]);
    let mut s = polydata(title, ends.collect::<Vec<_>>().into_iter());
    if m == 0 {
        return s;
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
    let mut s = polydata(title, cracks.iter().map(|c| [c.point.x, c.point.y]));
    if m == 0 {
        return s;
    }
    vertices_with_point_data(&mut s, m, "mode int");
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

    #[test]
    fn empty_sets_have_no_cell_sections() {
        for s in [
            cracks_vtk("no cracks", &[]),
            network_vtk("no contacts", &[]),
            particles_vtk("no particles", &Particles::new(1.0), &[]),
        ] {
            assert!(
                s.ends_with("UNSTRUCTURED_GRID\nPOINTS 0 double\nCELLS 0 0\nCELL_TYPES 0\n"),
                "{s}"
            );
            assert!(!s.contains("VERTICES") && !s.contains("LINES") && !s.contains("_DATA"));
        }
    }

    #[test]
    fn titles_are_one_printable_line() {
        let s = cracks_vtk("line one\nline two\r\n\tend", &[]);
        assert_eq!(s.lines().nth(1), Some("line one line two end"));
        assert_eq!(s.lines().count(), 7);
        let long = "é".repeat(400);
        let t = vtk_title(&long);
        assert!(t.len() <= TITLE_MAX && t.chars().all(|c| c == 'é'));
        assert_eq!(vtk_title("\n\n"), "mesodem");
    }
}
