//! Fuzz targets for the packing readers: the specimen JSON and binary formats and the sieve
//! CSV. Each takes random bytes and mutations of a valid file (byte and bit flips, truncation,
//! insertion, deletion, duplication) and must return `Ok` or a typed error, never panic.
//! Cases per target: `MESODEM_FUZZ_CASES` (default 512); see `docs/robustness.md`.

use std::sync::LazyLock;

use mesodem_contact::{ContactKinematics, DiskState, InstallBond, MaterialContact};
use mesodem_core::fuzz;
use mesodem_core::{Particles, Phase, Vec2};
use mesodem_packing::genesis::genesis_law;
use mesodem_packing::*;
use proptest::prelude::*;

/// A small specimen with every part a genesis file has: a jointed 4 × 3 lattice of paste and
/// aggregate disks with its genesis record.
fn specimen() -> GeneratedSpecimen {
    let mix = paper_mixture(Paste::M20L30, presets::PASTE_MEDIAN).unwrap();
    let geometry = Geometry {
        width: 2.5e-3,
        height: 5e-3,
    };
    let params = GenesisParams::paper(geometry, mix, 3, DEFAULT_INSTALLATION_GAP).unwrap();
    let law = genesis_law(&params).unwrap();
    let r = 1e-4;
    let mut p = Particles::new(1.0);
    for row in 0..3 {
        for col in 0..4 {
            let x = Vec2::new(
                2.0 * r * col as f64 + r * (row % 2) as f64,
                3f64.sqrt() * r * row as f64,
            );
            let phase = if (row + col) % 3 == 0 {
                Phase::Aggregate
            } else {
                Phase::Paste
            };
            p.push_disk(x, r, 2400.0, phase).unwrap();
        }
    }
    let disk = |k: usize| DiskState::of_particle(&p, k);
    let mut contacts = Vec::new();
    for i in 0..p.len() {
        for j in i + 1..p.len() {
            if (p.position[j] - p.position[i]).length() < 2.01 * r {
                let kin = ContactKinematics::disk_disk(&disk(i), &disk(j), 1.0, 1.0);
                let state = if (i + j) % 4 == 0 {
                    MaterialContact::Linear(mesodem_contact::LinearState {
                        normal_stiffness: 1e7,
                        shear_stiffness: 4e6,
                        shear_force: 0.25,
                        slipping: true,
                    })
                } else {
                    law.install(&kin)
                };
                contacts.push(SpecimenContact {
                    i: i as u32,
                    j: j as u32,
                    state,
                });
            }
        }
    }
    let outcome = GenesisOutcome {
        particles: p.len(),
        count_by_phase: (8, 4),
        phase_fractions: (0.65, 0.35),
        solid_fraction: 0.8,
        area_fraction: 0.8,
        coordination: 4.0,
        joints: contacts.len(),
        installation_gap: 1e-5,
        joints_per_particle: 2.0 * contacts.len() as f64 / 12.0,
        pressure: 1e5,
        removed_particles: 0,
        capped_volume: (0.0, 0.1),
        cap: 1e-3,
        stages: Vec::new(),
        seconds: 0.1,
    };
    let s = Specimen {
        format: SPECIMEN_FORMAT,
        particles: p,
        contacts,
        min: Vec2::new(-r, -r),
        max: Vec2::new(8.0 * r, 5.0 * r),
        provenance: GenesisRecord {
            params,
            outcome,
            law,
        },
    };
    s.validate().unwrap();
    s
}

static JSON: LazyLock<Vec<u8>> = LazyLock::new(|| serde_json::to_vec_pretty(&specimen()).unwrap());
static BINARY: LazyLock<Vec<u8>> = LazyLock::new(|| specimen().to_binary_bytes().unwrap());
const SIEVE: &str =
    "# coarse sand\ndiameter [mm]; passing [%]\n0.15;0\n0.3;12\n0.6;35\n1.18;70\n2.36;100\n";

#[test]
fn the_valid_files_read_back() {
    let s = specimen();
    assert_eq!(GeneratedSpecimen::from_json_bytes(&JSON).unwrap(), s);
    assert_eq!(GeneratedSpecimen::from_binary_bytes(&BINARY).unwrap(), s);
    assert_eq!(SieveCurve::from_csv(SIEVE).unwrap().diameters().len(), 5);
    // a mutated file is mostly an error, and the errors are the typed ones
    assert!(matches!(
        GeneratedSpecimen::from_binary_bytes(&BINARY[..BINARY.len() - 3]),
        Err(PackingError::InvalidSpecimen(_))
    ));
}

proptest! {
    #![proptest_config(fuzz::config())]

    /// Specimen JSON: random bytes and mutated files give a specimen that validates, or
    /// `InvalidSpecimen`.
    #[test]
    fn fuzz_specimen_json(bytes in fuzz::input(JSON.clone(), 4096)) {
        match GeneratedSpecimen::from_json_bytes(&bytes) {
            Ok(s) => prop_assert!(s.validate().is_ok()),
            Err(e) => prop_assert!(matches!(e, PackingError::InvalidSpecimen(_)), "{e:?}"),
        }
    }

    /// Binary specimen: as for JSON; length fields never allocate beyond the file's size.
    #[test]
    fn fuzz_specimen_binary(bytes in fuzz::input(BINARY.clone(), 4096)) {
        match GeneratedSpecimen::from_binary_bytes(&bytes) {
            Ok(s) => prop_assert!(s.validate().is_ok()),
            Err(e) => prop_assert!(
                matches!(e, PackingError::InvalidSpecimen(_) | PackingError::SpecimenFormat { .. }),
                "{e:?}"
            ),
        }
    }

    /// Sieve CSV: random bytes (as lossy UTF-8), random text over the format's characters,
    /// and mutated files give a valid curve or a typed error.
    #[test]
    fn fuzz_sieve_csv(
        bytes in fuzz::input(SIEVE.as_bytes().to_vec(), 512),
        text in fuzz::text("0123456789.,;\t\n #%[]()mu µeE+-diameterpassing", 200),
    ) {
        for t in [String::from_utf8_lossy(&bytes).into_owned(), text] {
            match SieveCurve::from_csv(&t) {
                Ok(c) => prop_assert!(
                    SieveCurve::new(c.diameters().to_vec(), c.passing().to_vec()).is_ok()
                ),
                Err(e) => prop_assert!(matches!(
                    e,
                    PackingError::Csv { .. }
                        | PackingError::EmptySieveCurve
                        | PackingError::NonMonotoneSieveCurve { .. }
                        | PackingError::SieveCurveNotClosed { .. }
                        | PackingError::Invalid(_)
                ), "{e:?}"),
            }
        }
    }
}

/// Regression: a binary specimen whose genesis record holds an out-of-range setting (found by
/// `fuzz_specimen_binary`: a flipped byte made `threads` 0 or `width` negative) came back as
/// the record's own range error instead of `InvalidSpecimen` naming the file, because the
/// loader passed every error but `InvalidSpecimen` through unwrapped.
#[test]
fn a_loaded_genesis_record_with_an_out_of_range_setting_is_an_invalid_specimen() {
    let mut threads = specimen();
    threads.provenance.params.threads = 0;
    let mut width = specimen();
    width.provenance.params.geometry.width = -1e-3;
    for (name, s) in [("threads", threads), ("width", width)] {
        let bytes = s.to_binary_bytes().unwrap();
        match GeneratedSpecimen::from_binary_bytes(&bytes) {
            Err(PackingError::InvalidSpecimen(m)) => assert!(m.contains(name), "{m}"),
            other => panic!("{name}: {other:?}"),
        }
    }
}

/// A genesis record read from a file is validated like the particles: a law that its own
/// constructor would refuse (negative strength), a friction tangent that disagrees with its
/// angle, or a negative measured value is `InvalidSpecimen`, naming the field, on both readers.
#[test]
fn a_genesis_record_with_a_bad_law_or_outcome_is_refused() {
    let good: serde_json::Value = serde_json::from_slice(&JSON).unwrap();
    type Edit = fn(&mut serde_json::Value);
    let edits: [(&str, Edit); 3] = [
        ("law.joint", |v| {
            v["provenance"]["law"]["joint"]["params"]["tensile_strength"] = (-1.0).into();
        }),
        ("friction tangent", |v| {
            v["provenance"]["law"]["joint"]["tan_friction_angle"] = 9.0.into();
        }),
        ("report.solid_fraction", |v| {
            v["provenance"]["report"]["solid_fraction"] = (-0.5).into();
        }),
    ];
    for (what, edit) in edits {
        let mut v = good.clone();
        edit(&mut v);
        let json = serde_json::to_vec(&v).unwrap();
        let spec: GeneratedSpecimen = serde_json::from_slice(&json).unwrap();
        for r in [
            GeneratedSpecimen::from_json_bytes(&json),
            GeneratedSpecimen::from_binary_bytes(&spec.to_binary_bytes().unwrap()),
        ] {
            match r {
                Err(PackingError::InvalidSpecimen(m)) => assert!(m.contains(what), "{what}: {m}"),
                other => panic!("{what}: {other:?}"),
            }
        }
    }
}
