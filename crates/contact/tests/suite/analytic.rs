#![allow(clippy::float_cmp)] // exact zeros and exact arithmetic are asserted on purpose
//! Analytic single-contact cases (Itasca fistPkg's Test-TwoGrains and Test-InterlockedGrain
//! set-ups; `docs/validation.md §"Contact laws"`), expected numbers to 1e-9 relative.

use mesodem_contact::strategies::PairRig;
use mesodem_contact::*;
use mesodem_core::{Phase, Vec2};

const R: f64 = 6.25e-3;
const KN: f64 = 2.32e12; // E* = 29 GPa over L = 12.5 mm
const REL: f64 = 1e-9;

fn params(elements: usize, strength: f64) -> FlatJointParams {
    let props = ElasticProps::new(29e9, 2.3).unwrap();
    FlatJointParams::new(PhaseTable::uniform(props), strength, strength, 0.0, 0.0)
        .unwrap()
        .with_elements(elements)
        .unwrap()
        .with_radius_multiplier(0.8)
        .unwrap()
}

fn rel_eq(a: f64, b: f64) {
    assert!((a - b).abs() <= REL * b.abs(), "{a} vs {b}");
}

/// Interface: R_fj = 0.8·6.25 mm = 5 mm, A = 0.01 m², I = ⅔R³ = 8.333e-8 m⁴ (per m depth).
const A: f64 = 0.01;
const I: f64 = 2.0 / 3.0 * 1.25e-7;

#[test]
fn case1_normal_opening_then_tensile_breakage() {
    let joint = FlatJoint::new(params(4, 1e20)).unwrap();
    let mut rig = PairRig::new(R, R, 0.0, (Phase::Paste, Phase::Paste));
    let mut st = joint.install(&rig.kinematics());
    rel_eq(st.kn, KN);
    rel_eq(st.ks, KN / 2.3);
    let mut r = ContactResponse::default();
    // top ball at 0.05 m/s for 20,000 steps of 1 µs: δ = 1.0 mm
    for _ in 0..20_000 {
        r = joint.respond(
            &rig.step(Vec2::ZERO, 0.0, Vec2::new(0.05e-6, 0.0), 0.0),
            &mut st,
        );
    }
    rel_eq(r.normal_force, KN * A * 1e-3); // 2.32e7 N
    rel_eq(r.normal_force, 2.32e7);
    assert!(r.shear_force.abs() < 1e-9 * r.normal_force);
    assert!(r.moment.abs() < 1e-9 * r.normal_force * R);
    // force on body 2 points back to body 1
    rel_eq(-r.force.x, 2.32e7);
    // each element carries a quarter
    let (_, _, u) = joint.normal_resultants(&rig.kinematics(), &st);
    rel_eq(u, 0.5 * KN * A * 1e-6);
    rel_eq(r.stored_energy, 0.5 * KN * A * 1e-6);

    // strengths → 1e-20, hold the opening, cycle once: all four break in tension
    let weak = FlatJoint::new(params(4, 1e-20)).unwrap();
    let r = weak.respond(&rig.step(Vec2::ZERO, 0.0, Vec2::ZERO, 0.0), &mut st);
    assert_eq!(r.events.tension, 0b1111);
    assert_eq!(r.events.shear, 0);
    assert_eq!(r.events.count(), 4);
    assert_eq!((r.normal_force, r.shear_force, r.moment), (0.0, 0.0, 0.0));
    assert_eq!(r.force, Vec2::ZERO);
    assert_eq!(st.bonded, 0);
    assert!((0..4).all(|e| st.break_mode(e) == Some(BreakMode::Tension)));
    rel_eq(r.dissipated_breakage, 0.5 * KN * A * 1e-6);
    assert!(!weak.persists(&st));
}

/// Rotate body 1 by −0.2 rad and body 2 by +0.2 rad in `steps` steps.
fn rotate_pair(
    joint: &FlatJoint,
    rig: &mut PairRig,
    st: &mut FlatJointState,
    steps: usize,
) -> ContactResponse {
    let a = 0.2 / steps as f64;
    let mut r = ContactResponse::default();
    for _ in 0..steps {
        r = joint.respond(&rig.step(Vec2::ZERO, -a, Vec2::ZERO, a), st);
    }
    r
}

#[test]
fn case3_pure_rotation_moment_is_independent_of_element_count() {
    let expected = -KN * I * 0.4; // −7.733e4 N·m
    assert!((expected + 7.7333e4).abs() < 1.0);
    for n in [1, 2, 3, 4, 5, 6, 7, MAX_ELEMENTS] {
        let joint = FlatJoint::new(params(n, 1e20)).unwrap();
        let mut rig = PairRig::new(R, R, 0.0, (Phase::Paste, Phase::Paste));
        let mut st = joint.install(&rig.kinematics());
        let r = rotate_pair(&joint, &mut rig, &mut st, 1000);
        rel_eq(st.bend(), 0.4);
        rel_eq(r.moment, expected);
        // no normal force, no relative shear at the contact point
        assert!(
            r.normal_force.abs() < REL * KN * A * R,
            "n = {n}: F_n = {}",
            r.normal_force
        );
        assert!(r.shear_force.abs() < REL * KN * A * R);
        rel_eq(r.stored_energy, 0.5 * KN * I * 0.16);
    }
}

#[test]
fn case3_rotation_then_breakage_keeps_the_closing_half() {
    let joint = FlatJoint::new(params(4, 1e20)).unwrap();
    let mut rig = PairRig::new(R, R, 0.0, (Phase::Paste, Phase::Paste));
    let mut st = joint.install(&rig.kinematics());
    rotate_pair(&joint, &mut rig, &mut st, 1000);
    let weak = FlatJoint::new(params(4, 1e-20)).unwrap();
    let r = weak.respond(&rig.step(Vec2::ZERO, 0.0, Vec2::ZERO, 0.0), &mut st);
    let rfj = 5e-3;
    rel_eq(r.normal_force, -KN * 0.4 * rfj * rfj / 2.0); // −1.16e7 N
    rel_eq(r.normal_force, -1.16e7);
    rel_eq(r.moment, -KN * 0.4 * rfj.powi(3) / 3.0); // −3.867e4 N·m
    // θ_b > 0 closes ξ > 0: elements 0, 1 (ξ < 0) open and break in tension; elements 2, 3
    // have their centroids in compression and must not break in tension
    assert_eq!(r.events.tension, 0b0011);
    assert_eq!(r.events.shear, 0);
    assert_eq!(st.bonded, 0b1100);
    assert!(weak.persists(&st));
}

#[test]
fn interlocked_grain_keeps_moment_resistance_when_fully_unbonded() {
    let joint = FlatJoint::new(params(4, 0.0)).unwrap();
    // central grain at the origin, four grains around it, joints installed unbonded (slit)
    let dirs = [Vec2::X, Vec2::Y, -Vec2::X, -Vec2::Y];
    let centre = DiskState {
        position: Vec2::ZERO,
        velocity: Vec2::ZERO,
        spin: 0.0,
        radius: R,
        mass: 1.0,
        phase: Phase::Paste,
    };
    let outer: Vec<DiskState> = dirs
        .iter()
        .map(|d| DiskState {
            position: *d * 2.0 * R,
            ..centre
        })
        .collect();
    let dt = 1e-6;
    let mut states: Vec<FlatJointState> = outer
        .iter()
        .map(|o| {
            joint.install_with(
                &ContactKinematics::disk_disk(&centre, o, 1.0, dt),
                Bonding::Unbonded,
            )
        })
        .collect();
    // rotate the central grain by 0.2 rad in 2,000 steps, outer grains fixed
    let steps = 2000;
    let spinning = DiskState {
        spin: 0.2 / (steps as f64 * dt),
        ..centre
    };
    let mut torque = 0.0;
    let mut last = Vec::new();
    for _ in 0..steps {
        torque = 0.0;
        last.clear();
        for (o, st) in outer.iter().zip(states.iter_mut()) {
            let kin = ContactKinematics::disk_disk(&spinning, o, 1.0, dt);
            let r = joint.respond(&kin, st);
            torque += kin.torques(r.force, r.moment).0;
            last.push(r);
        }
    }
    let rfj = 5e-3;
    for r in &last {
        rel_eq(r.normal_force, -KN * 0.2 * rfj * rfj / 2.0); // −5.8e6 N
        rel_eq(r.normal_force, -5.8e6);
        // the centre is body 1, so θ_b = −0.2 and the couple on body 2 is +k_n t θ R³/3
        rel_eq(r.moment, KN * 0.2 * rfj.powi(3) / 3.0); // 1.933e4 N·m
        assert_eq!(r.shear_force, 0.0); // μ = 0
        assert!(r.events.is_empty());
    }
    // net restoring moment on the central grain: 4 × 1.933e4 = 7.733e4 N·m, clockwise
    rel_eq(torque, -4.0 * KN * 0.2 * rfj.powi(3) / 3.0);
    assert!((torque + 7.7333e4).abs() < 1.0);
}
