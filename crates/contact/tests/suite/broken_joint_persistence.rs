//! Regression: a flat joint installed across a centre gap was deleted the moment its last
//! element broke, even with its faces in compression (symptom: compression specimens failing by
//! grain rotation at a third of the paper's strength; cause: `persists` looked only at the
//! bond flags, and the scene deletes every non-persisting contact whose gap exceeds the
//! detection range 0). A fully broken joint now persists while its faces touch and have slid
//! less than the joint length 2R (`FlatJoint::persists_at`, Potyondy 2015).

use mesodem_contact::{
    ContactLaw, ElasticProps, FlatJoint, FlatJointParams, InstallBond, PairRig, PhaseTable,
    faces_engaged,
};
use mesodem_core::{Phase, Vec2};

const R: f64 = 0.5e-3;
/// Installation gap of the pair: a tenth of the radius, as in a genesis with g_i = 0.1 d.
const GAP: f64 = 0.05e-3;

fn joint() -> FlatJoint {
    let materials = PhaseTable::uniform(ElasticProps::new(30e9, 2.0).unwrap());
    // strong in tension, weak in shear (c = 1 MPa, φ = 0): a small slide breaks both elements
    FlatJoint::new(FlatJointParams::new(materials, 50e6, 1e6, 0.0, 0.0).unwrap()).unwrap()
}

#[test]
fn a_sheared_off_joint_with_closed_faces_persists_and_carries_compression() {
    let law = joint();
    let mut rig = PairRig::new(R, R, GAP, (Phase::Paste, Phase::Paste));
    let mut st = law.install(&rig.kinematics());
    assert_eq!(
        st.initial_gap.to_bits(),
        0f64.to_bits(),
        "faces are installed touching (g0 = 0)"
    );
    // press the faces 10 nm together, then slide body 2 along +y until every element breaks
    let mut kin = rig.step(Vec2::ZERO, 0.0, Vec2::new(-10e-9, 0.0), 0.0);
    law.respond(&kin, &mut st);
    for _ in 0..200 {
        kin = rig.step(Vec2::ZERO, 0.0, Vec2::new(0.0, 0.2e-6), 0.0);
        law.respond(&kin, &mut st);
        if st.bonded == 0 {
            break;
        }
    }
    assert_eq!(st.bonded, 0, "both elements broke in shear");
    assert_eq!(st.broken_shear.count_ones(), 2);
    assert!(
        kin.gap > 0.0,
        "the centre gap is open: the old rule deleted the joint here"
    );
    let r = law.respond(&kin, &mut st);
    assert!(
        r.normal_force < 0.0,
        "the broken faces carry compression: {} N",
        r.normal_force
    );
    assert!(faces_engaged(&kin, &st));
    assert!(law.persists_at(&kin, &st), "kept while the faces touch");
    assert!(
        !law.persists(&st),
        "the bond-only rule would have deleted it"
    );
}

#[test]
fn a_broken_joint_is_released_once_its_faces_open_or_slide_past_the_joint_length() {
    let law = joint();
    // opened: pull the faces 10 nm apart after a shear break
    let mut rig = PairRig::new(R, R, GAP, (Phase::Paste, Phase::Paste));
    let mut st = law.install(&rig.kinematics());
    let kin = rig.step(Vec2::ZERO, 0.0, Vec2::new(-10e-9, 0.0), 0.0);
    law.respond(&kin, &mut st);
    while st.bonded != 0 {
        let k = rig.step(Vec2::ZERO, 0.0, Vec2::new(0.0, 0.2e-6), 0.0);
        law.respond(&k, &mut st);
    }
    let mut rig_open = rig;
    let mut opened = st;
    let k_open = rig_open.step(Vec2::ZERO, 0.0, Vec2::new(20e-9, 0.0), 0.0);
    let r = law.respond(&k_open, &mut opened);
    assert_eq!(
        r.normal_force.to_bits(),
        0f64.to_bits(),
        "open broken faces carry nothing"
    );
    assert!(!law.persists_at(&k_open, &opened), "opened faces: deleted");

    // slid past 2R with the faces still pressed: deleted as well. Body 2 orbits body 1 at a
    // fixed centre distance, so the faces stay closed while δ_s = d·Δψ grows.
    let mut slid = st;
    let mut last_engaged = true;
    for _ in 0..20_000 {
        let arm = rig.body2.position - rig.body1.position;
        let dpsi = 0.5e-6 / arm.length();
        let turned = Vec2::new(
            arm.x * dpsi.cos() - arm.y * dpsi.sin(),
            arm.x * dpsi.sin() + arm.y * dpsi.cos(),
        );
        let k = rig.step(Vec2::ZERO, 0.0, turned - arm, 0.0);
        let r = law.respond(&k, &mut slid);
        assert!(r.normal_force < 0.0, "the faces stay pressed while sliding");
        last_engaged = law.persists_at(&k, &slid);
        if !last_engaged {
            break;
        }
    }
    assert!(!last_engaged, "released after sliding");
    assert!(
        slid.shear_displacement.abs() > 2.0 * slid.radius,
        "released only past the joint length: δs = {} m, 2R = {} m",
        slid.shear_displacement,
        2.0 * slid.radius
    );
    assert!(
        slid.shear_displacement.abs() < 2.0 * slid.radius + 1e-6,
        "released within one step of the joint length"
    );
}
