//! Tiling a generated specimen (`mesodem_packing::tile`): copies laid by their grain extent,
//! joints installed afresh over the whole assembly by the genesis's rule, seams included,
//! checked against a brute-force search of every pair; and the typed errors of bad tilings.

use std::collections::BTreeSet;

use mesodem_contact::MaterialContact;
use mesodem_core::Particles;
use mesodem_packing::*;

/// The quick genesis prism of M20L30 (4 × 8 mm, paste median doubled, a few hundred disks).
fn quick_prism() -> GeneratedSpecimen {
    let mix = paper_mixture(Paste::M20L30, 2.0 * presets::PASTE_MEDIAN).unwrap();
    generate(
        &GenesisParams::paper(Geometry::QUICK_PRISM, mix, 5, DEFAULT_INSTALLATION_GAP).unwrap(),
    )
    .unwrap()
}

/// The gap |x_j − x_i| − R_i − R_j of the pair (i, j) (m).
fn gap(p: &Particles, i: usize, j: usize) -> f64 {
    (p.position[j] - p.position[i]).length() - p.radius[i] - p.radius[j]
}

/// The (i, j) pairs of `s`'s flat joints.
fn joint_pairs(s: &GeneratedSpecimen) -> BTreeSet<(u32, u32)> {
    s.contacts
        .iter()
        .filter(|c| matches!(c.state, MaterialContact::Joint(_)))
        .map(|c| (c.i, c.j))
        .collect()
}

#[test]
fn two_copies_are_bonded_by_the_installation_rule_across_the_seam() {
    let one = quick_prism();
    let n = one.particles.len();
    let g = one.provenance.outcome.installation_gap;
    let two = tile(
        &one,
        Tiling {
            columns: 2,
            rows: 1,
            quarter_turn: true,
        },
    )
    .unwrap();
    let p = &two.particles;
    assert_eq!(p.len(), 2 * n);
    // turned a quarter: 8 × 4 mm a copy, the outline two grain extents long
    assert!(
        two.width() > 2.0 * 8e-3 && two.width() < 2.0 * 8.5e-3,
        "{}",
        two.width()
    );
    assert!(
        two.height() > 4e-3 && two.height() < 4.5e-3,
        "{}",
        two.height()
    );
    // every pair, by brute force: the joints are exactly the pairs within the gap (up to
    // the rounding of the gap itself, 8 ε of the outline), and no two disks of different
    // copies overlap (the copies are laid by their grain extent)
    let eps = 8.0 * f64::EPSILON * two.width();
    let joints = joint_pairs(&two);
    assert_eq!(
        joints.len(),
        two.contacts.len(),
        "only joints are installed"
    );
    assert_eq!(two.provenance.outcome.joints, joints.len());
    let (mut within, mut seam, mut overlap_in, mut overlap_across) = (0, 0, 0f64, 0f64);
    for i in 0..p.len() {
        for j in i + 1..p.len() {
            let d = gap(p, i, j);
            let across = (i < n) != (j < n);
            if across {
                overlap_across = overlap_across.max(-d);
            } else {
                overlap_in = overlap_in.max(-d);
            }
            let bonded = joints.contains(&(i as u32, j as u32));
            if d <= g - eps {
                assert!(bonded, "pair ({i}, {j}) at gap {d} ≤ {g} has no joint");
            }
            if bonded {
                assert!(d <= g + eps, "joint ({i}, {j}) at gap {d} > {g}");
                within += 1;
                seam += usize::from(across);
            }
        }
    }
    assert_eq!(within, joints.len());
    // the genesis's own largest overlap, in the specimen as generated
    let mut genesis_overlap = 0f64;
    let q = &one.particles;
    for i in 0..n {
        for j in i + 1..n {
            genesis_overlap = genesis_overlap.max(-gap(q, i, j));
        }
    }
    assert!(
        overlap_across <= eps,
        "copies overlap by {overlap_across} m"
    );
    assert!(
        overlap_in <= genesis_overlap + eps,
        "{overlap_in} m > the genesis's {genesis_overlap} m"
    );
    // for comparison, the joints of copy 0 that cross its own midline (x = p_x / 2)
    let mid = 0.25 * two.width();
    let midline = joints
        .iter()
        .filter(|&&(i, j)| {
            (j as usize) < n
                && (p.position[i as usize].x - mid) * (p.position[j as usize].x - mid) < 0.0
        })
        .count();
    eprintln!(
        "{n} disks a copy, {} joints, {seam} across the seam, {midline} across a copy's midline; gap {g:.3e} m",
        joints.len()
    );
    assert!(seam > 0, "no joint across the seam");
    // each copy is bonded alike: the joints inside copy 1 are copy 0's moved by n
    let copy = |k: u32| -> BTreeSet<(u32, u32)> {
        joints
            .iter()
            .filter(|&&(i, j)| i / n as u32 == k && j / n as u32 == k)
            .map(|&(i, j)| (i - k * n as u32, j - k * n as u32))
            .collect()
    };
    assert_eq!(copy(0), copy(1));
    assert_eq!(copy(0).len() + copy(1).len() + seam, joints.len());
}

#[test]
fn one_copy_reinstalls_the_genesis_joints_afresh() {
    let one = quick_prism();
    let same = tile(
        &one,
        Tiling {
            columns: 1,
            rows: 1,
            quarter_turn: false,
        },
    )
    .unwrap();
    let (p, q) = (&same.particles, &one.particles);
    assert_eq!(p.len(), q.len());
    assert_eq!(p.radius, q.radius);
    assert_eq!(p.mass, q.mass);
    assert_eq!(p.phase, q.phase);
    // The genesis bonded the pairs within the gap before its last two balances, so the
    // pairs could differ where a balance moved one across the gap; on this prism none did,
    // and the rule re-installs exactly the genesis's joints. The states are new ones, at the
    // final geometry: force-free, every element bonded, no accumulated shear.
    let (old, new) = (joint_pairs(&one), joint_pairs(&same));
    assert_eq!(old, new);
    assert!(old.len() > q.len(), "{} joints", old.len());
    for c in &same.contacts {
        let MaterialContact::Joint(j) = &c.state else {
            panic!("({}, {}) is not a joint", c.i, c.j);
        };
        assert_eq!(j.bonded, (1u32 << j.elements) - 1);
        assert_eq!(j.shear_displacement.to_bits(), 0);
    }
    assert_eq!(same.provenance.outcome.joints, new.len());
}

#[test]
fn empty_and_oversized_tilings_are_typed_errors() {
    let one = quick_prism();
    for (columns, rows) in [(0, 1), (3, 0), (0, 0)] {
        let e = tile(
            &one,
            Tiling {
                columns,
                rows,
                quarter_turn: false,
            },
        )
        .unwrap_err();
        assert!(
            matches!(e, PackingError::EmptyTiling { columns: c, rows: r } if c == columns && r == rows),
            "{e}"
        );
    }
    for (columns, rows) in [(usize::MAX, 2), (100_000, 100_000)] {
        let e = tile(
            &one,
            Tiling {
                columns,
                rows,
                quarter_turn: true,
            },
        )
        .unwrap_err();
        assert!(matches!(e, PackingError::TilingTooLarge { .. }), "{e}");
    }
}
