//! Regression (found by `fuzz_checkpoint_resume`): a specimen or checkpoint file whose
//! flat-joint state had `elements` > 16 or a bond mask beyond its elements loaded without
//! error, and the first step then panicked (`1 << elements` overflowed, element arrays were
//! indexed past their end in `FlatJoint::intact`). Cause: the state was deserialized without
//! the checks its law relies on; now deserializing validates it (`FlatJointState::validate`)
//! and the file is a typed `InvalidSpecimen`.

use mesodem_contact::{
    ContactKinematics, DiskState, ElasticProps, FlatJoint, FlatJointParams, InstallBond,
    MaterialContact, PhaseTable,
};
use mesodem_core::{Particles, Phase, Vec2};
use mesodem_packing::{PackingError, SPECIMEN_FORMAT, Specimen, SpecimenContact};

fn two_disks() -> Specimen<MaterialContact> {
    let paste = PhaseTable::uniform(ElasticProps::new(30e9, 2.5).unwrap());
    let joint =
        FlatJoint::new(FlatJointParams::new(paste, 15e6, 150e6, 0.3, 0.0).unwrap()).unwrap();
    let mut p = Particles::new(1.0);
    let r = 1e-4;
    for x in [0.0, 2.0 * r] {
        p.push_disk(Vec2::new(x, 0.0), r, 2400.0, Phase::Paste)
            .unwrap();
    }
    let disk = |k: usize| DiskState {
        position: p.position[k],
        velocity: Vec2::ZERO,
        spin: 0.0,
        radius: r,
        mass: p.mass[k],
        phase: Phase::Paste,
    };
    let kin = ContactKinematics::disk_disk(&disk(0), &disk(1), 1.0, 1.0);
    let state = MaterialContact::Joint(joint.install(&kin));
    Specimen {
        format: SPECIMEN_FORMAT,
        particles: p,
        contacts: vec![SpecimenContact { i: 0, j: 1, state }],
        min: Vec2::new(-r, -r),
        max: Vec2::new(3.0 * r, r),
        provenance: (),
    }
}

fn with_joint(edit: impl Fn(&mut mesodem_contact::FlatJointState)) -> Specimen<MaterialContact> {
    let mut s = two_disks();
    if let MaterialContact::Joint(j) = &mut s.contacts[0].state {
        edit(j);
    }
    s
}

#[test]
fn corrupt_joint_states_in_files_are_typed_errors() {
    let good = two_disks();
    let json = serde_json::to_vec(&good).unwrap();
    let bin = good.to_binary_bytes().unwrap();
    assert_eq!(
        Specimen::<MaterialContact>::from_json_bytes(&json).unwrap(),
        good
    );
    assert_eq!(
        Specimen::<MaterialContact>::from_binary_bytes(&bin).unwrap(),
        good
    );
    let bad = [
        with_joint(|j| j.elements = 40),
        with_joint(|j| j.elements = 0),
        with_joint(|j| j.bonded |= 1 << 20),
        with_joint(|j| j.broken_shear = 1 << 5),
        with_joint(|j| j.kn = f64::NAN),
        with_joint(|j| j.radius = 0.0),
    ];
    for s in &bad {
        // the in-memory state is not checked until it is read back
        let json = serde_json::to_vec(s).unwrap();
        let bin = s.to_binary_bytes().unwrap();
        let e = Specimen::<MaterialContact>::from_binary_bytes(&bin).unwrap_err();
        assert!(matches!(e, PackingError::InvalidSpecimen(_)), "{e:?}");
        match Specimen::<MaterialContact>::from_json_bytes(&json) {
            Err(PackingError::InvalidSpecimen(m)) => eprintln!("{m}"),
            other => panic!("expected InvalidSpecimen, got {other:?}"),
        }
    }
}
