//! The two exact punch solutions on coarse meshes (a few hundred triangles, under a second
//! each in the test profile). The fine-mesh brackets are in docs/indentation.md §8.3.

use mesodem_yield_design::{
    Bracket, DruckerPrager, Geometry, IndentationProblem, Indenter, MeshParams, Morphology,
    PorousDruckerPrager, StrengthCriterion, Tresca,
};

fn bracket(g: Geometry, i: Indenter, c: &dyn StrengthCriterion, m: MeshParams) -> Bracket {
    IndentationProblem {
        geometry: g,
        indenter: i,
        criterion: c,
        mesh: m,
    }
    .bracket()
    .unwrap()
}

/// Prandtl (1920): p = (2 + π)c under a smooth strip punch on a Tresca half-space. Coarse mesh
/// (448 triangles): measured 5.057 ≤ p/c ≤ 5.279 (gap 4.3 %); the test asks for the exact value
/// inside the bracket and a gap below 5 %.
#[test]
fn prandtl_strip_punch_is_bracketed() {
    let t = Tresca::new(1.0).unwrap();
    let b = bracket(
        Geometry::PlaneStrain,
        Indenter::FlatPunch,
        &t,
        MeshParams::coarse(),
    );
    let exact = 2.0 + std::f64::consts::PI;
    assert!(
        b.lower.hardness <= exact && exact <= b.upper.hardness,
        "{b:?}"
    );
    assert!(b.gap() < 0.05, "gap {}", b.gap());
    // von Mises (Drucker–Prager, α = 0) is the same solid in plane strain: same static bound
    let vm = DruckerPrager::new(1.0, 0.0).unwrap();
    let b2 = bracket(
        Geometry::PlaneStrain,
        Indenter::FlatPunch,
        &vm,
        MeshParams::coarse(),
    );
    assert!(
        (b2.lower.hardness / b.lower.hardness - 1.0).abs() < 1e-5,
        "{b2:?}"
    );
}

/// Shield (1955): p ≈ 5.69c under a smooth circular punch on a Tresca half-space. Coarse mesh
/// (448 triangles): measured 5.436 ≤ p/c ≤ 5.963 (gap 9.2 %); the test asks for 5.69 inside
/// the bracket and a gap below 10 %.
#[test]
fn shield_circular_punch_is_bracketed() {
    let t = Tresca::new(1.0).unwrap();
    let b = bracket(
        Geometry::Axisymmetric,
        Indenter::FlatPunch,
        &t,
        MeshParams::coarse(),
    );
    assert!(
        b.lower.hardness <= 5.69 && 5.69 <= b.upper.hardness,
        "{b:?}"
    );
    assert!(b.gap() < 0.10, "gap {}", b.gap());
}

/// The porous criterion at η = 1 is Drucker–Prager: the same program, the same bounds; and
/// the static bound never exceeds the kinematic one for a frictional porous solid under the
/// Berkovich-equivalent cone.
#[test]
fn dense_limit_and_bound_order_under_the_cone() {
    let cone = Indenter::berkovich_equivalent();
    let m = MeshParams::coarse();
    let dp = DruckerPrager::new(1.0, 0.3).unwrap();
    let dense = PorousDruckerPrager::new(1.0, 0.3, 1.0, Morphology::SelfConsistent).unwrap();
    let b1 = bracket(Geometry::Axisymmetric, cone, &dp, m);
    let b2 = bracket(Geometry::Axisymmetric, cone, &dense, m);
    for (x, y) in [
        (b1.lower.hardness, b2.lower.hardness),
        (b1.upper.hardness, b2.upper.hardness),
    ] {
        assert!((x / y - 1.0).abs() < 1e-6, "{b1:?} {b2:?}");
    }
    let porous = PorousDruckerPrager::new(1.0, 0.3, 0.7, Morphology::SelfConsistent).unwrap();
    let b3 = bracket(Geometry::Axisymmetric, cone, &porous, m);
    assert!(b3.lower.hardness <= b3.upper.hardness, "{b3:?}");
    assert!(
        b3.upper.hardness < b1.lower.hardness,
        "pores must weaken: {b3:?} {b1:?}"
    );
}
