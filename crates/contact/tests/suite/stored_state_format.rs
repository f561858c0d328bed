//! The stored form of a flat-joint state keeps the 16-entry shear array of the format written
//! before `MAX_ELEMENTS` became 8, so files stay readable both ways, and a stored state the
//! smaller capacity cannot hold is a decoding error.

use mesodem_contact::flat_joint::installed_flat_joint;
use mesodem_contact::*;
use mesodem_core::Vec2;

/// A joint of `elements` elements (σ_t = 10 MPa, c = 20 MPa) opened, slid and bent along one
/// path until its first elements break.
fn broken_on_path(elements: usize) -> FlatJointState {
    let (joint, mut rig, mut st) = installed_flat_joint(1e7, 2e7, elements).unwrap();
    let all = (1 << elements) - 1;
    for _ in 0..10_000 {
        joint.respond(
            &rig.step(Vec2::ZERO, 0.0, Vec2::new(2e-9, 1e-9), 2e-6),
            &mut st,
        );
        if st.bonded != all {
            break;
        }
    }
    st
}

/// A joint of [`MAX_ELEMENTS`] elements broken on the path: masks and shear forces all
/// non-trivial.
fn worked_state() -> FlatJointState {
    let st = broken_on_path(MAX_ELEMENTS);
    let all = (1 << MAX_ELEMENTS) - 1;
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

/// A worked joint of N_r = 2 (both elements stressed, one broken) in the default capacity.
fn worked_two_element_state() -> FlatJointState {
    let st = broken_on_path(2);
    assert_eq!(st.bonded.count_ones(), 1, "the path must break one element");
    assert!(st.shear[..2].iter().any(|v| *v != 0.0));
    st
}

/// The capacity is no part of the stored form: a joint in capacity 2 and in capacity 8 writes
/// the same JSON and postcard bytes (inside a `MaterialContact` too), either reads back into
/// either capacity bit for bit, and a joint of 4 elements is refused by a capacity-2 read, by
/// an error that names `elements` and the capacity.
#[test]
fn capacities_two_and_eight_store_the_same_bytes_and_read_each_other() {
    let eight = worked_two_element_state();
    let two: FlatJointState<2> = eight.resized().unwrap();
    assert_eq!(
        two.shear.map(f64::to_bits),
        [eight.shear[0], eight.shear[1]].map(f64::to_bits)
    );

    let json8 = serde_json::to_string(&eight).unwrap();
    let json2 = serde_json::to_string(&two).unwrap();
    assert_eq!(json8, json2);
    let bin8 = postcard::to_stdvec(&eight).unwrap();
    let bin2 = postcard::to_stdvec(&two).unwrap();
    assert_eq!(bin8, bin2);
    let contact8 = postcard::to_stdvec(&MaterialContact::Joint(eight)).unwrap();
    let contact2 = postcard::to_stdvec(&MaterialContact::<2>::Joint(two)).unwrap();
    assert_eq!(contact8, contact2);

    // each read back into either capacity, bit for bit
    let bits8 = postcard::to_stdvec(&eight).unwrap();
    let from2_as8: FlatJointState = postcard::from_bytes(&bin2).unwrap();
    let from8_as2: FlatJointState<2> = postcard::from_bytes(&bin8).unwrap();
    assert_eq!(postcard::to_stdvec(&from2_as8).unwrap(), bits8);
    assert_eq!(postcard::to_stdvec(&from8_as2).unwrap(), bits8);
    assert_eq!(
        from2_as8.shear.map(f64::to_bits),
        eight.shear.map(f64::to_bits)
    );
    assert_eq!(
        from8_as2.shear.map(f64::to_bits),
        two.shear.map(f64::to_bits)
    );
    let json_as2: FlatJointState<2> = serde_json::from_str(&json8).unwrap();
    assert_eq!(
        json_as2.shear.map(f64::to_bits),
        two.shear.map(f64::to_bits)
    );
    assert_eq!(json_as2.bonded, eight.bonded);
    assert_eq!(json_as2.rotation2.to_bits(), eight.rotation2.to_bits());

    // a joint of 4 elements fits capacity 8, not capacity 2
    let mut json = serde_json::to_value(worked_state().resized::<8>().unwrap()).unwrap();
    json["elements"] = serde_json::json!(4);
    json["bonded"] = serde_json::json!(0b1111);
    json["broken_tension"] = serde_json::json!(0);
    json["broken_shear"] = serde_json::json!(0);
    json["slipping"] = serde_json::json!(0);
    for e in 4..16 {
        json["shear"][e] = serde_json::json!(0.0);
    }
    let four: FlatJointState = serde_json::from_value(json.clone()).unwrap();
    assert_eq!(four.elements, 4);
    let err = serde_json::from_value::<FlatJointState<2>>(json).unwrap_err();
    assert!(
        err.to_string()
            .contains("elements = 4 is outside the admissible range [1, 2]"),
        "{err}"
    );
    assert!(matches!(
        four.resized::<2>(),
        Err(ContactError::ElementCount { value: 4, max: 2 })
    ));
    assert!(matches!(
        MaterialContact::Joint(four).resized::<2>(),
        Err(ContactError::ElementCount { value: 4, max: 2 })
    ));
}
