//! The capacity N of a flat joint's state is a storage choice only: the law on
//! `FlatJointState<2>` gives bitwise the same responses and states as on the default capacity,
//! and conversions refuse what does not fit by a typed error.

use mesodem_contact::strategies::PairRig;
use mesodem_contact::*;
use mesodem_core::{Phase, Vec2};

fn params(elements: usize) -> FlatJointParams {
    let props = PhaseTable::uniform(ElasticProps::new(30e9, 2.5).unwrap());
    FlatJointParams::new(props, 1e7, 2e7, 0.6, 0.4)
        .unwrap()
        .with_elements(elements)
        .unwrap()
}

/// Every field of a response as its stored bytes (each float bit for bit).
fn bits(r: &ContactResponse) -> Vec<u8> {
    postcard::to_stdvec(r).unwrap()
}

/// A path through bonded loading, breakage of both elements and frictional sliding, for
/// N_r = 1 and 2, on the material and on the bare joint: capacity 2 and capacity 8 agree bit
/// for bit on every update (responses and the stored bytes of the states).
#[test]
fn capacity_two_runs_bitwise_as_capacity_eight() {
    for n in [1, 2] {
        let j8 = FlatJoint::new(params(n)).unwrap();
        let j2: FlatJoint<2> = j8.resized().unwrap();
        assert_eq!(
            j2,
            FlatJoint::<2>::with_capacity(params(n)).unwrap(),
            "resized and built laws agree"
        );
        let m8 = FlatJointedMaterial {
            joint: j8,
            linear: LinearLaw::deformability(j8.params().materials, 0.3).unwrap(),
        };
        let m2: FlatJointedMaterial<2> = m8.resized().unwrap();
        let mut rig = PairRig::new(1e-3, 1.5e-3, 0.0, (Phase::Paste, Phase::Aggregate));
        let mut s8 = m8.install(&rig.kinematics());
        let mut s2 = s8.resized::<2>().unwrap();
        let (mut broke, mut slid) = (false, false);
        for step in 0..7000 {
            // open and slide, then close and slide back (frictional sliding of broken faces)
            let sign = if step < 3000 { 1.0 } else { -1.0 };
            let kin = rig.step(
                Vec2::ZERO,
                3e-6 * sign,
                Vec2::new(2e-9 * sign, 1e-9 * sign),
                2e-6,
            );
            let r8 = m8.respond(&kin, &mut s8);
            let r2 = m2.respond(&kin, &mut s2);
            assert_eq!(bits(&r8), bits(&r2), "n = {n}, step {step}");
            assert_eq!(
                postcard::to_stdvec(&s8).unwrap(),
                postcard::to_stdvec(&s2).unwrap(),
                "n = {n}, step {step}"
            );
            assert_eq!(m8.persists_at(&kin, &s8), m2.persists_at(&kin, &s2));
            if let MaterialContact::Joint(j) = s8 {
                broke |= j.bonded == 0;
                slid |= j.slipping != 0;
            }
        }
        assert!(broke && slid, "n = {n}: the path must break and slide");
    }
}

#[test]
fn conversions_refuse_what_does_not_fit() {
    // a law of 4 elements has no capacity-2 form
    let j4 = FlatJoint::new(params(4)).unwrap();
    assert!(matches!(
        j4.resized::<2>(),
        Err(ContactError::ElementCount { value: 4, max: 2 })
    ));
    assert!(matches!(
        FlatJoint::<2>::with_capacity(params(4)),
        Err(ContactError::ElementCount { value: 4, max: 2 })
    ));
    let linear = LinearLaw::deformability(j4.params().materials, 0.0).unwrap();
    let m4 = FlatJointedMaterial { joint: j4, linear };
    assert!(m4.resized::<2>().is_err());
    // nor is a capacity-2 law readable from one
    let json = serde_json::to_value(m4).unwrap();
    let err = serde_json::from_value::<FlatJointedMaterial<2>>(json.clone()).unwrap_err();
    assert!(err.to_string().contains("elements = 4"), "{err}");
    let back: FlatJointedMaterial = serde_json::from_value(json).unwrap();
    assert_eq!(back, m4);

    // a state whose unused entries are not zero (a corrupt one) is refused by a smaller
    // capacity, naming the field
    let rig = PairRig::new(1e-3, 1.5e-3, 0.0, (Phase::Paste, Phase::Paste));
    let j2 = FlatJoint::new(params(2)).unwrap();
    let mut st = j2.install(&rig.kinematics());
    let fresh = st.resized::<2>().unwrap();
    assert_eq!(
        fresh.resized::<8>().unwrap(),
        st,
        "2 → 8 restores the state"
    );
    st.shear[5] = 1.0;
    let err = st.resized::<2>().unwrap_err();
    assert!(err.to_string().contains("shear"), "{err}");
    assert!(st.resized::<6>().is_ok() && st.resized::<5>().is_err());
    // growing keeps everything and pads with zeros
    let big: FlatJointState<16> = fresh.resized().unwrap();
    assert!(big.shear[2..].iter().all(|v| v.to_bits() == 0));
    assert_eq!(FlatJointState::<16>::CAPACITY, 16);
}
