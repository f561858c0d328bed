//! The stored form of a flat-joint state keeps the 16-entry shear array of the format written
//! before `MAX_ELEMENTS` became 8, so files stay readable both ways, and a stored state the
//! smaller capacity cannot hold is a decoding error.

use mesodem_contact::strategies::PairRig;
use mesodem_contact::*;
use mesodem_core::{Phase, Vec2};

fn worked_state() -> FlatJointState {
    let props = PhaseTable::uniform(ElasticProps::new(30e9, 2.5).unwrap());
    let params = FlatJointParams::new(props, 1e7, 2e7, 0.6, 0.4)
        .unwrap()
        .with_elements(MAX_ELEMENTS)
        .unwrap();
    let joint = FlatJoint::new(params).unwrap();
    let mut rig = PairRig::new(1e-3, 1.5e-3, 0.0, (Phase::Paste, Phase::Aggregate));
    let mut st = joint.install(&rig.kinematics());
    // open, slide and bend until the first elements break, so that masks and shear forces
    // are all non-trivial
    let all = (1 << MAX_ELEMENTS) - 1;
    for _ in 0..10_000 {
        joint.respond(
            &rig.step(Vec2::ZERO, 0.0, Vec2::new(2e-9, 1e-9), 2e-6),
            &mut st,
        );
        if st.bonded != all {
            break;
        }
    }
    assert!(
        st.bonded != all && st.bonded != 0,
        "the path must break some elements"
    );
    assert!(st.shear.iter().any(|v| *v != 0.0));
    st
}

#[test]
fn stored_form_has_sixteen_shear_entries_and_round_trips_bitwise() {
    let st = worked_state();
    let json = serde_json::to_value(st).unwrap();
    let shear = json["shear"].as_array().unwrap();
    assert_eq!(shear.len(), 16);
    assert!(
        shear[MAX_ELEMENTS..]
            .iter()
            .all(|v| v.as_f64() == Some(0.0))
    );
    let back: FlatJointState = serde_json::from_value(json).unwrap();
    assert_eq!(back.shear.map(f64::to_bits), st.shear.map(f64::to_bits));
    assert_eq!(back.bonded, st.bonded);
    assert_eq!(back.rotation2.to_bits(), st.rotation2.to_bits());
}

#[test]
fn stored_state_beyond_the_capacity_is_a_decoding_error() {
    let mut json = serde_json::to_value(worked_state()).unwrap();
    // a force on an element the capacity has no room for
    json["shear"][MAX_ELEMENTS + 2] = serde_json::json!(1.5);
    let err = serde_json::from_value::<FlatJointState>(json.clone()).unwrap_err();
    assert!(err.to_string().contains("past MAX_ELEMENTS"), "{err}");
    // a joint of more elements than the capacity
    json["shear"][MAX_ELEMENTS + 2] = serde_json::json!(0.0);
    json["elements"] = serde_json::json!(16);
    json["bonded"] = serde_json::json!(0xffff);
    let err = serde_json::from_value::<FlatJointState>(json).unwrap_err();
    assert!(err.to_string().contains("16"), "{err}");
}
