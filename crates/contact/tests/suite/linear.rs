#![allow(clippy::float_cmp)] // exact zeros and exact arithmetic are asserted on purpose
//! The linear law against its closed forms.

use mesodem_contact::strategies::PairRig;
use mesodem_contact::*;
use mesodem_core::{Phase, Vec2};

fn law(mu: f64, beta: f64) -> LinearLaw {
    LinearLaw::new(
        LinearParams::new(
            LinearStiffness::Constant {
                normal: 1e8,
                shear: 4e7,
            },
            mu,
            beta,
        )
        .unwrap(),
    )
    .unwrap()
}

#[test]
fn overlap_pushes_apart_and_separation_carries_nothing() {
    let l = law(0.5, 0.0);
    let mut rig = PairRig::new(1e-3, 2e-3, -1e-6, (Phase::Paste, Phase::Aggregate));
    let mut st = l.new_state(&rig.kinematics());
    let r = l.respond(&rig.step(Vec2::ZERO, 0.0, Vec2::ZERO, 0.0), &mut st);
    approx::assert_relative_eq!(r.normal_force, -1e8 * 1e-6, max_relative = 1e-9);
    approx::assert_relative_eq!(r.force.x, 100.0, max_relative = 1e-9); // pushes body 2 along +n
    approx::assert_relative_eq!(r.stored_energy, 0.5 * 1e8 * 1e-12, max_relative = 1e-9);
    // pull apart: no tension
    let r = l.respond(
        &rig.step(Vec2::ZERO, 0.0, Vec2::new(2e-6, 0.0), 0.0),
        &mut st,
    );
    assert_eq!(r.force, Vec2::ZERO);
    assert_eq!(r.stored_energy, 0.0);
}

#[test]
fn coulomb_slip_caps_the_shear_force_and_dissipates_force_times_slip() {
    let l = law(0.5, 0.0);
    let mut rig = PairRig::new(1e-3, 1e-3, -1e-6, (Phase::Paste, Phase::Paste));
    let mut st = l.new_state(&rig.kinematics());
    // elastic shear: 1e-7 m × 4e7 N/m = 4 N < μ·100 N = 50 N
    let r = l.respond(
        &rig.step(Vec2::ZERO, 0.0, Vec2::new(0.0, 1e-7), 0.0),
        &mut st,
    );
    approx::assert_relative_eq!(r.shear_force, -4.0, max_relative = 1e-6);
    assert!(!st.slipping);
    // a further 2e-6 m: the trial force exceeds μ·F_n and is capped; the energy dissipated is
    // the sliding force times the slip (|F*| − μF_n)/K_s
    let kin = rig.step(Vec2::ZERO, 0.0, Vec2::new(0.0, 2e-6), 0.0);
    let trial = r.shear_force - 4e7 * kin.rel_velocity.dot(kin.tangent()) * kin.dt;
    let limit = 0.5 * 1e8 * (-kin.gap);
    let r = l.respond(&kin, &mut st);
    assert!(st.slipping && trial.abs() > limit);
    approx::assert_relative_eq!(r.shear_force, -limit, max_relative = 1e-12);
    approx::assert_relative_eq!(
        r.dissipated_friction,
        limit * (trial.abs() - limit) / 4e7,
        max_relative = 1e-12
    );
}

#[test]
fn dashpot_force_is_2_beta_sqrt_mk_times_the_normal_rate() {
    let beta = 0.3;
    let l = law(0.0, beta);
    let mut rig = PairRig::new(1e-3, 1e-3, -1e-6, (Phase::Paste, Phase::Paste));
    let mut st = l.new_state(&rig.kinematics());
    let kin = rig.step(Vec2::ZERO, 0.0, Vec2::new(-1e-9, 0.0), 0.0); // closing at 1e-3 m/s
    let r = l.respond(&kin, &mut st);
    let vn = -1e-3;
    let dashpot = 2.0 * beta * (kin.contact_mass() * 1e8).sqrt() * vn;
    approx::assert_relative_eq!(r.normal_force, 1e8 * kin.gap + dashpot, max_relative = 1e-9);
    approx::assert_relative_eq!(
        r.dissipated_friction,
        dashpot * vn * kin.dt,
        max_relative = 1e-9
    );
    assert!(r.dissipated_friction > 0.0);
    // separating fast: the dashpot cannot pull (no tension)
    let kin = rig.step(Vec2::ZERO, 0.0, Vec2::new(5e-7, 0.0), 0.0);
    let r = l.respond(&kin, &mut st);
    assert!(kin.gap < 0.0);
    assert_eq!(r.normal_force, 0.0);
}

#[test]
fn deformability_gives_pfc_linear_stiffness() {
    let props = PhaseTable::uniform(ElasticProps::new(30e9, 2.0).unwrap());
    let l =
        LinearLaw::new(LinearParams::new(LinearStiffness::Deformability(props), 0.0, 0.0).unwrap())
            .unwrap();
    let rig = PairRig::new(1e-3, 3e-3, 0.0, (Phase::Paste, Phase::Paste));
    let (kn, ks) = l.springs(&rig.kinematics());
    // K_n = A E*/L with A = 2 r t, r = min R, L = R₁ + R₂
    approx::assert_relative_eq!(kn, 2e-3 * 30e9 / 4e-3, max_relative = 1e-14);
    approx::assert_relative_eq!(ks, kn / 2.0, max_relative = 1e-14);
    // against a wall L = R₁: K_n = 2 t E*
    let d = rig.body1;
    let kin = ContactKinematics::disk_wall(&d, Vec2::new(0.0, -1e-3), Vec2::ZERO, 0.0, 1.0, 1e-6);
    approx::assert_relative_eq!(l.springs(&kin).0, 2.0 * 30e9, max_relative = 1e-14);
}
