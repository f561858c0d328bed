#![allow(clippy::float_cmp)] // exact zeros and exact arithmetic are asserted on purpose
//! Stiff and extreme cases: moduli 1e3–1e13 Pa, radius ratio 100:1, rotations up to ±1 rad,
//! σ_t = 0, c = 0, φ = 89.9°. Each asserts the analytic value, not only "no panic".

use mesodem_contact::strategies::PairRig;
use mesodem_contact::*;
use mesodem_core::{Phase, Vec2};

fn joint(modulus: f64, st: f64, c: f64, phi_deg: f64, n: usize) -> FlatJoint {
    let props = PhaseTable::uniform(ElasticProps::new(modulus, 2.5).unwrap());
    FlatJoint::new(
        FlatJointParams::new(props, st, c, phi_deg.to_radians(), 0.0)
            .unwrap()
            .with_elements(n)
            .unwrap(),
    )
    .unwrap()
}

/// The response of `j` to body 2 of `rig` moving by `d` (no rotation) in one step.
fn translate(
    j: &FlatJoint,
    rig: &mut PairRig,
    st: &mut <FlatJoint as ContactLaw>::State,
    d: Vec2,
) -> ContactResponse {
    j.respond(&rig.step(Vec2::ZERO, 0.0, d, 0.0), st)
}

fn rel(a: f64, b: f64, tol: f64) {
    assert!((a - b).abs() <= tol * b.abs(), "{a} vs {b}");
}

#[test]
fn opening_force_is_exact_over_thirteen_decades_of_modulus_and_100_to_1_radii() {
    for modulus in [1e3, 1e6, 1e9, 1e11, 1e13] {
        for (r1, r2) in [(1e-3, 1e-3), (1e-4, 1e-2), (1e-2, 1e-4)] {
            let j = joint(modulus, 1e300, 1e300, 30.0, 2);
            let mut rig = PairRig::new(r1, r2, 0.0, (Phase::Paste, Phase::Paste));
            let mut st = j.install(&rig.kinematics());
            let delta = 1e-3 * r1.min(r2);
            let r = translate(&j, &mut rig, &mut st, Vec2::new(delta, 0.0));
            let kn = modulus / (r1 + r2);
            let area = 2.0 * r1.min(r2);
            rel(r.normal_force, kn * area * delta, 1e-9);
            rel(r.stored_energy, 0.5 * kn * area * delta * delta, 1e-9);
            // the time-step stiffness is k_n·A
            rel(j.stiffness(&rig.kinematics(), &st).normal, kn * area, 1e-15);
        }
    }
}

#[test]
fn bonded_rotation_up_to_one_radian_each_way() {
    for theta in [-1.0, -0.3, 0.3, 1.0] {
        let j = joint(35e9, 1e300, 1e300, 20.0, 4);
        let mut rig = PairRig::new(1e-3, 1e-3, 0.0, (Phase::Paste, Phase::Paste));
        let mut st = j.install(&rig.kinematics());
        let steps = 1000;
        let mut r = ContactResponse::default();
        for _ in 0..steps {
            r = j.respond(
                &rig.step(
                    Vec2::ZERO,
                    -0.5 * theta / steps as f64,
                    Vec2::ZERO,
                    0.5 * theta / steps as f64,
                ),
                &mut st,
            );
        }
        let inertia = 2.0 / 3.0 * 1e-9;
        rel(r.moment, -st.kn * inertia * theta, 1e-9);
        assert!(r.normal_force.abs() < 1e-9 * st.kn * 2e-3 * 1e-3);
    }
}

#[test]
fn unbonded_rotation_of_one_radian_closes_one_half() {
    let j = joint(35e9, 1e300, 1e300, 20.0, 3);
    let rig = PairRig::new(1e-3, 1e-3, 0.0, (Phase::Paste, Phase::Paste));
    let mut st = j.install_with(&rig.kinematics(), Bonding::Unbonded);
    let mut rig = rig;
    let r = j.respond(&rig.step(Vec2::ZERO, 0.0, Vec2::ZERO, 1.0), &mut st);
    // g(ξ) = −ξ: compression on ξ ∈ [0, R]: F_n = −k_n t R²/2, M = −k_n t R³/3
    let radius = 1e-3;
    rel(r.normal_force, -st.kn * radius * radius / 2.0, 1e-12);
    rel(r.moment, -st.kn * radius.powi(3) / 3.0, 1e-12);
}

#[test]
fn zero_tensile_strength_breaks_at_the_first_opening_and_never_pulls() {
    let j = joint(35e9, 0.0, 50e6, 20.0, 2);
    let mut rig = PairRig::new(1e-3, 1e-3, 0.0, (Phase::Paste, Phase::Paste));
    let mut st = j.install(&rig.kinematics());
    // compression is carried while bonded
    let r = translate(&j, &mut rig, &mut st, Vec2::new(-1e-9, 0.0));
    assert!(r.normal_force < 0.0 && r.events.is_empty());
    // the smallest opening breaks both elements in tension
    let r = translate(&j, &mut rig, &mut st, Vec2::new(1.5e-9, 0.0));
    assert_eq!(r.events.tension, 0b11);
    assert_eq!(r.normal_force, 0.0);
    assert_eq!(r.force, Vec2::ZERO);
}

#[test]
fn zero_cohesion_breaks_in_shear_under_any_slip_without_compression() {
    let j = joint(35e9, 10e6, 0.0, 20.0, 2);
    let mut rig = PairRig::new(1e-3, 1e-3, 0.0, (Phase::Paste, Phase::Paste));
    let mut st = j.install(&rig.kinematics());
    let r = translate(&j, &mut rig, &mut st, Vec2::new(0.0, 1e-9));
    assert_eq!(r.events.shear, 0b11);
    assert_eq!(r.events.tension, 0);
    assert_eq!(r.shear_force, 0.0); // μ = 0
    assert!((0..2).all(|e| st.break_mode(e) == Some(BreakMode::Shear)));
}

#[test]
fn friction_angle_near_ninety_degrees_makes_compressed_elements_shear_proof() {
    // φ = 89.9°: tan φ ≈ 573, so a compressive stress σ gives a shear strength c + 573|σ|
    let c = 1e3;
    let j = joint(35e9, 10e6, c, 89.9, 2);
    let tan_phi = 89.9f64.to_radians().tan();
    let mut rig = PairRig::new(1e-3, 1e-3, 0.0, (Phase::Paste, Phase::Paste));
    let mut st = j.install(&rig.kinematics());
    let close = -1e-10;
    translate(&j, &mut rig, &mut st, Vec2::new(close, 0.0));
    let sigma = st.kn * close; // < 0
    let strength = c - sigma * tan_phi;
    assert!(strength > 500.0 * sigma.abs());
    // shear without changing the gap: turn both grains by −a, δ_s = (R₁ + R₂ + g)·a
    let lever = 2e-3 + close;
    let ks = st.ks;
    let turn = |tau: f64| tau / ks / lever;
    let a = turn(0.999 * strength);
    let r = j.respond(&rig.step(Vec2::ZERO, -a, Vec2::ZERO, -a), &mut st);
    assert!(r.events.is_empty(), "{:?}", r.events);
    rel(r.shear_force.abs() / (2e-3), 0.999 * strength, 1e-6);
    let a = turn(0.002 * strength);
    let r = j.respond(&rig.step(Vec2::ZERO, -a, Vec2::ZERO, -a), &mut st);
    assert_eq!(r.events.shear, 0b11);
    assert_eq!(r.events.tension, 0);
}

#[test]
fn mixed_phase_stiffness_follows_each_particle() {
    let props = PhaseTable {
        paste: ElasticProps::new(35e9, 3.0).unwrap(),
        aggregate: ElasticProps::new(70e9, 2.4).unwrap(),
    };
    let j = FlatJoint::new(FlatJointParams::new(props, 15e6, 180e6, 0.2, 0.0).unwrap()).unwrap();
    // paste radius 0.1 mm against an aggregate of 5 mm (50:1)
    let rig = PairRig::new(1e-4, 5e-3, 0.0, (Phase::Paste, Phase::Aggregate));
    let st = j.install(&rig.kinematics());
    rel(st.kn, 1.0 / (1e-4 / 35e9 + 5e-3 / 70e9), 1e-14);
    assert!(st.kn < 70e9 / 5.1e-3 && st.kn > 35e9 / 5.1e-3);
    rel(st.radius, 1e-4, 1e-15);
}
