#![allow(clippy::float_cmp)] // exact zeros and exact arithmetic are asserted on purpose
//! Property tests of the flat joint (≥ 1,000 cases each; `PROPTEST_CASES` overrides).
//!
//! Every case draws parameters (moduli 1e3–1e13 Pa, strengths, φ < 89.9°, N_r 1–8, λ), a pair
//! (radius ratio up to 100:1, either phase) and a path of relative motions, then checks one
//! law of mechanics along the whole path.

use mesodem_contact::strategies::*;
use mesodem_contact::*;
use mesodem_core::Vec2;
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;

fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|c| c.parse().ok())
        .unwrap_or(1000);
    ProptestConfig {
        cases,
        // beside this file: properties.proptest-regressions
        failure_persistence: Some(Box::new(FileFailurePersistence::WithSource(
            "proptest-regressions",
        ))),
        ..ProptestConfig::default()
    }
}

/// Force scale of a contact: k_n·A·R_min (the force of an opening equal to the radius).
fn force_scale(st: &FlatJointState, rig: &PairRig) -> f64 {
    st.kn * 2.0 * st.radius * rig.thickness * rig.body1.radius.min(rig.body2.radius)
}

/// Applies one motion step (body 2 translated, both rotated) scaled by the smaller radius.
fn apply(rig: &mut PairRig, m: &MotionStep) -> ContactKinematics {
    let r = rig.body1.radius.min(rig.body2.radius);
    rig.step(Vec2::ZERO, m.rotation1, m.translation * r, m.rotation2)
}

/// One step of [`twin_paths`]: the kinematics and responses of the rig and of its image, the
/// force scale of the rig's installed joint ([`force_scale`]) and the smaller radius.
struct Twin {
    ka: ContactKinematics,
    kb: ContactKinematics,
    ra: ContactResponse,
    rb: ContactResponse,
    scale: f64,
    r: f64,
}

/// Moves the rig `a` along `steps` ([`apply`]) and its image `b` by `image` (given the step and
/// the smaller radius), both under one flat joint of `p` installed at the start; `check` sees
/// every step.
fn twin_paths(
    p: FlatJointParams,
    mut a: PairRig,
    mut b: PairRig,
    steps: &[MotionStep],
    image: impl Fn(&mut PairRig, &MotionStep, f64) -> ContactKinematics,
    mut check: impl FnMut(Twin) -> Result<(), TestCaseError>,
) -> Result<(), TestCaseError> {
    let joint = FlatJoint::new(p).unwrap();
    let mut sa = joint.install(&a.kinematics());
    let mut sb = joint.install(&b.kinematics());
    let scale = force_scale(&sa, &a);
    let r = a.body1.radius.min(a.body2.radius);
    for m in steps {
        let ka = apply(&mut a, m);
        let kb = image(&mut b, m, r);
        let ra = joint.respond(&ka, &mut sa);
        let rb = joint.respond(&kb, &mut sb);
        check(Twin {
            ka,
            kb,
            ra,
            rb,
            scale,
            r,
        })?;
    }
    Ok(())
}

fn path() -> impl Strategy<Value = Vec<MotionStep>> {
    prop::collection::vec(motion_step(2e-3), 1..16)
}

proptest! {
    #![proptest_config(config())]

    /// Swapping the bodies negates the force and couple and exchanges the body torques.
    #[test]
    fn action_reaction(p in flat_joint_params(), rig in pair(), steps in path()) {
        // the same motion seen from the other labelling: body 1 of b is body 2 of a
        let image = |b: &mut PairRig, m: &MotionStep, r: f64| {
            b.step(m.translation * r, m.rotation2, Vec2::ZERO, m.rotation1)
        };
        twin_paths(p, rig, rig.swapped(), &steps, image, |t| {
            let (ka, kb, ra, rb, r) = (t.ka, t.kb, t.ra, t.rb, t.r);
            let tol = 1e-9 * t.scale;
            prop_assert!((ra.force + rb.force).length() <= tol + 1e-9 * ra.force.length());
            let (ta1, ta2) = ka.torques(ra.force, ra.moment);
            let (tb1, tb2) = kb.torques(rb.force, rb.moment);
            let tt = tol * r * 4.0 + 1e-9 * (ta1.abs() + ta2.abs());
            prop_assert!((ta1 - tb2).abs() <= tt && (ta2 - tb1).abs() <= tt, "{ta1} {ta2} {tb1} {tb2}");
            prop_assert_eq!(ra.events.count(), rb.events.count());
            Ok(())
        })?;
    }

    /// Turning the whole pair by any angle turns the force; scalars are unchanged.
    #[test]
    fn objectivity(p in flat_joint_params(), rig in pair(), steps in path(), angle in -7.0..7.0f64) {
        let rot = Vec2::from_angle(angle);
        let image = |b: &mut PairRig, m: &MotionStep, r: f64| {
            b.step(Vec2::ZERO, m.rotation1, rot.rotate(m.translation * r), m.rotation2)
        };
        twin_paths(p, rig, rig.transformed(angle, Vec2::ZERO), &steps, image, |t| {
            let (ra, rb, r) = (t.ra, t.rb, t.r);
            let tol = 1e-9 * t.scale;
            prop_assert!((rot.rotate(ra.force) - rb.force).length() <= tol + 1e-9 * ra.force.length());
            prop_assert!((ra.normal_force - rb.normal_force).abs() <= tol + 1e-9 * ra.normal_force.abs());
            prop_assert!((ra.moment - rb.moment).abs() <= tol * r + 1e-9 * ra.moment.abs());
            let e = tol * r + 1e-9 * ra.stored_energy;
            prop_assert!((ra.stored_energy - rb.stored_energy).abs() <= e);
            prop_assert_eq!(ra.events, rb.events);
            Ok(())
        })?;
    }

    /// Shifting the whole pair changes nothing.
    #[test]
    fn translation_invariance(p in flat_joint_params(), rig in pair(), steps in path(),
                              sx in -0.1..0.1f64, sy in -0.1..0.1f64) {
        let b = rig.transformed(0.0, Vec2::new(sx, sy));
        twin_paths(p, rig, b, &steps, |b, m, _| apply(b, m), |t| {
            let (ra, rb, r) = (t.ra, t.rb, t.r);
            // positions carry |shift|·ε of absolute error, relative to the motion scale R·2e-3
            let tol = (1e-9 + 0.1 * f64::EPSILON / (2e-3 * r) * 64.0) * t.scale;
            prop_assert!((ra.force - rb.force).length() <= tol + 1e-9 * ra.force.length());
            prop_assert!((ra.moment - rb.moment).abs() <= tol * r + 1e-9 * ra.moment.abs());
            Ok(())
        })?;
    }

    /// Inside the strength envelope a bonded joint is elastic: any path that returns to the
    /// start gives back the start force and couple, and stores no energy.
    #[test]
    fn bonded_elastic_reversibility(p in flat_joint_params(), rig in pair(), steps in path(),
                                    current_gap in any::<bool>()) {
        let mut p = p.with_strengths(1e300, 1e300).unwrap();
        if current_gap {
            p = p.with_installation(Installation::CurrentGap);
        }
        let joint = FlatJoint::new(p).unwrap();
        let mut a = rig;
        let mut st = joint.install(&a.kinematics());
        let start = joint.respond(&a.step(Vec2::ZERO, 0.0, Vec2::ZERO, 0.0), &mut st);
        let mut peak = start.force.length();
        for m in &steps {
            peak = peak.max(joint.respond(&apply(&mut a, m), &mut st).force.length());
        }
        let mut end = start;
        for m in steps.iter().rev() {
            let back = MotionStep { translation: -m.translation, rotation1: -m.rotation1, rotation2: -m.rotation2 };
            end = joint.respond(&apply(&mut a, &back), &mut st);
        }
        let tol = 1e-9 * peak.max(1e-6 * force_scale(&st, &a));
        prop_assert_eq!(st.bonded_count(), u32::from(st.elements));
        prop_assert!((end.force - start.force).length() <= tol, "{:?} vs {:?}", end.force, start.force);
        let r = a.body1.radius.min(a.body2.radius);
        prop_assert!((end.moment - start.moment).abs() <= tol * r);
        prop_assert!((end.stored_energy - start.stored_energy).abs() <= tol * r);
    }

    /// The element invariants after every update: unbonded elements carry no tension and
    /// respect Coulomb's limit; bonded elements lie inside the strength envelope; a broken
    /// element never re-bonds; dissipation is never negative; all outputs are finite.
    #[test]
    fn element_invariants(p in flat_joint_params(), rig in pair(),
                          steps in prop::collection::vec(motion_step(2e-2), 1..24)) {
        let joint = FlatJoint::new(p).unwrap();
        let mut a = rig;
        let mut st = joint.install(&a.kinematics());
        let tan_phi = p.friction_angle.tan();
        for m in &steps {
            let before = st.bonded;
            let kin = apply(&mut a, m);
            let r = joint.respond(&kin, &mut st);
            prop_assert!(r.force.is_finite() && r.moment.is_finite() && r.stored_energy.is_finite());
            prop_assert!(r.dissipated_friction >= 0.0 && r.dissipated_breakage >= 0.0);
            prop_assert!(r.stored_energy >= 0.0);
            prop_assert_eq!(st.bonded & !before, 0, "an element re-bonded");
            prop_assert_eq!(r.events.tension | r.events.shear, before & !st.bonded);
            for e in 0..usize::from(st.elements) {
                let el = joint.element(&kin, &st, e);
                if el.bonded {
                    let sigma = el.normal_stress();
                    prop_assert!(sigma <= p.tensile_strength);
                    prop_assert!(el.shear_stress() <= p.cohesion - sigma * tan_phi);
                } else {
                    prop_assert!(el.normal_force <= 0.0, "tension {} in an unbonded element", el.normal_force);
                    let limit = p.friction * (-el.normal_force).max(0.0);
                    prop_assert!(el.shear_force.abs() <= limit * (1.0 + 1e-12));
                }
            }
        }
    }

    /// Work done on the contact by the bodies' motion (trapezoidal rule over fine substeps)
    /// equals the change of stored energy plus the energy dissipated.
    #[test]
    fn work_equals_stored_plus_dissipated(p in flat_joint_params(), rig in pair(),
                                          segments in prop::collection::vec(motion_step(1e-2), 1..5)) {
        const SUB: usize = 400;
        let joint = FlatJoint::new(p).unwrap();
        let mut a = rig;
        let mut st = joint.install(&a.kinematics());
        let mut prev = joint.respond(&a.step(Vec2::ZERO, 0.0, Vec2::ZERO, 0.0), &mut st);
        let mut prev_kin = a.kinematics();
        let start_energy = prev.stored_energy;
        let (mut work, mut dissipated, mut work_abs, mut jumps) = (0.0, 0.0, 0.0, 0.0);
        let stiff = joint.stiffness(&prev_kin, &st);
        let rmin = a.body1.radius.min(a.body2.radius);
        for m in &segments {
            let sub = MotionStep {
                translation: m.translation / SUB as f64,
                rotation1: m.rotation1 / SUB as f64,
                rotation2: m.rotation2 / SUB as f64,
            };
            for _ in 0..SUB {
                let (x1, x2) = (a.body1.position, a.body2.position);
                let kin = apply(&mut a, &sub);
                let r = joint.respond(&kin, &mut st);
                let (p1, p2) = prev_kin.torques(prev.force, prev.moment);
                let (t1, t2) = kin.torques(r.force, r.moment);
                // work done by the contact on the bodies, trapezoidal in time
                let on_bodies = 0.5 * (-(prev.force + r.force)).dot(a.body1.position - x1)
                    + 0.5 * (prev.force + r.force).dot(a.body2.position - x2)
                    + 0.5 * (p1 + t1) * sub.rotation1
                    + 0.5 * (p2 + t2) * sub.rotation2;
                work -= on_bodies;
                work_abs += on_bodies.abs();
                dissipated += r.dissipated();
                if !r.events.is_empty() {
                    // on a break step the reported force is the post-break one; the trapezoid
                    // misses at most ½|F_trial − F_after|·|Δ| with |F_trial| ≤ |F_prev| + K|Δ|
                    let d = kin.rel_velocity.length() * kin.dt + (kin.rel_spin * kin.dt).abs() * st.radius;
                    let k = stiff.normal.max(stiff.shear) + stiff.rotational / (rmin * rmin);
                    jumps += (prev.force.length() + r.force.length() + k * d) * d
                        + (prev.moment.abs() + r.moment.abs()) * (sub.rotation1.abs() + sub.rotation2.abs());
                }
                prev = r;
                prev_kin = kin;
            }
        }
        let balance = work - (prev.stored_energy - start_energy) - dissipated;
        // the trapezoidal rule and the first-order kinematics each err by O(1/SUB) of the work
        // exchanged along the path
        let scale = work_abs + prev.stored_energy + dissipated;
        prop_assert!(balance.abs() <= 20.0 / SUB as f64 * scale + 1e-12 * scale + jumps,
            "balance {balance:e}, work {work:e}, stored {:e}, dissipated {dissipated:e}", prev.stored_energy);
    }

    /// Any finite kinematics, coincident centres included, give finite outputs.
    #[test]
    fn finite_output_for_finite_input(p in flat_joint_params(), rig in pair(),
                                      x in -1e-2..1e-2f64, y in -1e-2..1e-2f64,
                                      vx in -1e3..1e3f64, w in -1e4..1e4f64, coincident in any::<bool>()) {
        let joint = FlatJoint::new(p).unwrap();
        let mut a = rig;
        let mut st = joint.install(&a.kinematics());
        a.body2.position = if coincident { a.body1.position } else { Vec2::new(x, y) };
        a.body2.velocity = Vec2::new(vx, -vx);
        a.body2.spin = w;
        let kin = a.kinematics();
        prop_assert!(kin.normal.is_finite() && kin.gap.is_finite());
        let r = joint.respond(&kin, &mut st);
        prop_assert!(r.force.is_finite() && r.moment.is_finite());
        prop_assert!(r.stored_energy.is_finite() && r.dissipated().is_finite());
        let lin = LinearLaw::new(LinearParams::new(
            LinearStiffness::Deformability(p.materials), 0.5, 0.3).unwrap()).unwrap();
        let mut ls = lin.new_state(&kin);
        let r = lin.respond(&kin, &mut ls);
        prop_assert!(r.force.is_finite() && r.stored_energy.is_finite());
    }
}
