//! The two exact punch solutions on coarse meshes (a few hundred triangles, under a second
//! each in the test profile). The fine-mesh brackets are in
//! `docs/indentation.md §"Validation against exact solutions"`.

use mesodem_yield_design::{
    Bracket, DruckerPrager, IndentationProblem, Indenter, MeshParams, Morphology,
    PorousDruckerPrager, StrengthCriterion, Symmetry, Tresca,
};

fn bracket(g: Symmetry, i: Indenter, c: &dyn StrengthCriterion, m: MeshParams) -> Bracket {
    IndentationProblem {
        symmetry: g,
        indenter: i,
        criterion: c,
        mesh: m,
    }
    .bracket()
    .unwrap()
}

/// The coarse-mesh bracket of a smooth flat punch on a half-space of `c`.
fn flat_punch(g: Symmetry, c: &dyn StrengthCriterion) -> Bracket {
    bracket(g, Indenter::FlatPunch, c, MeshParams::coarse())
}

/// `exact` lies inside the bracket `b`, whose relative gap is below `gap`.
fn assert_brackets(b: &Bracket, exact: f64, gap: f64) {
    assert!(
        b.lower.hardness <= exact && exact <= b.upper.hardness,
        "{b:?}"
    );
    assert!(b.gap() < gap, "gap {}", b.gap());
}

/// Prandtl (1920): p = (2 + π)c under a smooth strip punch on a Tresca half-space. Coarse mesh
/// (448 triangles): measured 5.057 ≤ p/c ≤ 5.279 (gap 4.3 %); the test asks for the exact value
/// inside the bracket and a gap below 5 %.
#[test]
fn prandtl_strip_punch_is_bracketed() {
    let t = Tresca::new(1.0).unwrap();
    let b = flat_punch(Symmetry::PlaneStrain, &t);
    let exact = 2.0 + std::f64::consts::PI;
    assert_brackets(&b, exact, 0.05);
    // von Mises (Drucker–Prager, α = 0) is the same solid in plane strain: same static bound
    let vm = DruckerPrager::new(1.0, 0.0).unwrap();
    let b2 = flat_punch(Symmetry::PlaneStrain, &vm);
    assert!(
        (b2.lower.hardness / b.lower.hardness - 1.0).abs() < 1e-5,
        "{b2:?}"
    );
}

/// Prandtl (1921) with friction: a smooth strip punch on a weightless Mohr–Coulomb half-space
/// of cohesion c and angle φ carries p = N_c c, N_c = (e^{π tan φ} tan²(π/4 + φ/2) − 1) cot φ.
/// In plane strain an associated Drucker–Prager solid with α = √3 sin φ/√(3 + sin²φ),
/// c_s = √3 c cos φ/√(3 + sin²φ) is that Mohr–Coulomb solid exactly (Drucker & Prager 1952),
/// so p/c_s = N_c c/c_s checks the frictional cone of both programs. φ = 20°: N_c = 14.835,
/// p/c_s = 16.092. Coarse mesh (448 triangles): measured 15.625 ≤ p/c_s ≤ 16.905 (gap 7.9 %);
/// the test asks for the exact value inside the bracket and a gap below 10 %.
#[test]
fn prandtl_strip_punch_with_friction_is_bracketed() {
    let phi = 20_f64.to_radians();
    let (s, c) = phi.sin_cos();
    let root = (3.0 + s * s).sqrt();
    let alpha = 3_f64.sqrt() * s / root;
    let cs_over_c = 3_f64.sqrt() * c / root;
    let nq = (std::f64::consts::PI * phi.tan()).exp()
        * (std::f64::consts::FRAC_PI_4 + 0.5 * phi).tan().powi(2);
    let exact = (nq - 1.0) / phi.tan() / cs_over_c;
    assert!((exact - 16.0916).abs() < 1e-3, "{exact}");
    let dp = DruckerPrager::new(1.0, alpha).unwrap();
    let b = flat_punch(Symmetry::PlaneStrain, &dp);
    assert_brackets(&b, exact, 0.10);
}

/// Shield (1955): p ≈ 5.69c under a smooth circular punch on a Tresca half-space. Coarse mesh
/// (448 triangles): measured 5.436 ≤ p/c ≤ 5.963 (gap 9.2 %); the test asks for 5.69 inside
/// the bracket and a gap below 10 %.
#[test]
fn shield_circular_punch_is_bracketed() {
    let t = Tresca::new(1.0).unwrap();
    let b = flat_punch(Symmetry::Axisymmetric, &t);
    assert_brackets(&b, 5.69, 0.10);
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
    let b1 = bracket(Symmetry::Axisymmetric, cone, &dp, m);
    let b2 = bracket(Symmetry::Axisymmetric, cone, &dense, m);
    for (x, y) in [
        (b1.lower.hardness, b2.lower.hardness),
        (b1.upper.hardness, b2.upper.hardness),
    ] {
        assert!((x / y - 1.0).abs() < 1e-6, "{b1:?} {b2:?}");
    }
    let porous = PorousDruckerPrager::new(1.0, 0.3, 0.7, Morphology::SelfConsistent).unwrap();
    let b3 = bracket(Symmetry::Axisymmetric, cone, &porous, m);
    assert!(b3.lower.hardness <= b3.upper.hardness, "{b3:?}");
    assert!(
        b3.upper.hardness < b1.lower.hardness,
        "pores must weaken: {b3:?} {b1:?}"
    );
}

/// Beyond α = √3/2 a Drucker–Prager half-space has no finite hardness. The field σ = −p·1
/// (hydrostatic) in the column r < a under the contact and σ_rr = σ_θθ = −p, σ_zz = σ_rz = 0
/// outside it is in equilibrium, traction-free off the contact, normal (frictionless) on the
/// conical face, and continuous in traction across r = a. The hydrostatic part meets
/// √J2 + ασ_m ≤ c_s for any p; the equal-biaxial part has √J2 + ασ_m = p(1/√3 − 2α/3), ≤ 0
/// for every p once α ≥ √3/2. By the static theorem H ≥ p for any p. The static program is
/// then unbounded (Clarabel reports the dual infeasible), while at α = 0.8 it is finite: no
/// hardness table can reach past α = √3/2.
#[test]
fn hardness_is_unbounded_beyond_the_biaxial_compression_limit() {
    let cone = Indenter::berkovich_equivalent();
    let m = MeshParams::coarse();
    let s3 = 3f64.sqrt();
    let p = 1.0e3;
    for alpha in [s3 / 2.0, 0.9] {
        // equal-biaxial (−p, −p, 0): √J2 = p/√3, σ_m = −2p/3
        let outside = p / s3 - alpha * 2.0 * p / 3.0;
        // hydrostatic −p: √J2 = 0, σ_m = −p
        let inside = -alpha * p;
        assert!(
            outside <= 1e-9 && inside <= 1.0,
            "{alpha}: {outside} {inside}"
        );
    }
    assert!(
        p / s3 - 0.8 * 2.0 * p / 3.0 > 1.0,
        "alpha 0.8 bounds the biaxial stress"
    );
    let dp = DruckerPrager::new(1.0, 0.9).unwrap();
    let unbounded = IndentationProblem {
        symmetry: Symmetry::Axisymmetric,
        indenter: cone,
        criterion: &dp,
        mesh: m,
    }
    .bracket();
    match unbounded {
        Err(mesodem_yield_design::YieldDesignError::SolverFailed { status, bound, .. }) => {
            assert_eq!(bound, "lower");
            assert!(status.contains("Infeasible"), "{status}");
        }
        other => panic!("alpha 0.9 must have no finite static bound: {other:?}"),
    }
    let finite = bracket(
        Symmetry::Axisymmetric,
        cone,
        &DruckerPrager::new(1.0, 0.8).unwrap(),
        m,
    );
    assert!(finite.lower.hardness.is_finite() && finite.lower.hardness <= finite.upper.hardness);
}
