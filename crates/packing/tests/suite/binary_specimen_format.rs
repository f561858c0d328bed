//! Regression (issue #17): binary specimens were bincode 1.x (unmaintained, RUSTSEC-2025-0141)
//! with no signature. They are now postcard behind `MESOSPEC` and a container version; a file
//! of the old format or of another version is refused with an error that says so, never read
//! as garbage.

use mesodem_core::{Particles, Phase, Vec2};
use mesodem_packing::{
    PackingError, SPECIMEN_BINARY_FORMAT, SPECIMEN_FORMAT, SPECIMEN_MAGIC, Specimen,
    SpecimenContact,
};

fn three_disks() -> Specimen<u8> {
    let mut p = Particles::new(1.0);
    let r = 1e-4;
    for k in 0..3 {
        p.push_disk(
            Vec2::new(2.0 * r * f64::from(k), 0.0),
            r,
            2400.0,
            Phase::Paste,
        )
        .unwrap();
    }
    Specimen {
        format: SPECIMEN_FORMAT,
        particles: p,
        contacts: vec![
            SpecimenContact {
                i: 0,
                j: 1,
                state: 7,
            },
            SpecimenContact {
                i: 1,
                j: 2,
                state: 9,
            },
        ],
        min: Vec2::new(-r, -r),
        max: Vec2::new(5.0 * r, r),
        provenance: (),
    }
}

#[test]
fn binary_files_are_signed_versioned_postcard() {
    let s = three_disks();
    let bytes = s.to_binary_bytes().unwrap();
    assert_eq!(bytes[..8], SPECIMEN_MAGIC);
    assert_eq!(bytes[8..12], SPECIMEN_BINARY_FORMAT.to_le_bytes());
    assert_eq!(Specimen::<u8>::from_binary_bytes(&bytes).unwrap(), s);

    // another container version: the typed error, naming both versions
    let mut other = bytes.clone();
    other[8..12].copy_from_slice(&7u32.to_le_bytes());
    match Specimen::<u8>::from_binary_bytes(&other) {
        Err(PackingError::SpecimenFormat {
            found: 7,
            supported,
            ..
        }) => assert_eq!(supported, SPECIMEN_BINARY_FORMAT),
        r => panic!("expected SpecimenFormat, got {r:?}"),
    }

    // a format-1 file (bincode: the u32 layout version 1 first, no signature)
    let mut old = 1u32.to_le_bytes().to_vec();
    old.extend_from_slice(&1.0f64.to_le_bytes());
    old.extend_from_slice(&3u64.to_le_bytes());
    match Specimen::<u8>::from_binary_bytes(&old) {
        Err(PackingError::InvalidSpecimen(m)) => {
            assert!(m.contains("binary format 1") && m.contains("JSON"), "{m}");
        }
        r => panic!("expected InvalidSpecimen, got {r:?}"),
    }
}
