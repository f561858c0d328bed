//! The work–precision machinery on a tiny bonded hexagonal prism (6 × 12 disks, elastic
//! compression to 2e-4 strain; brittle tension): the reference has zero error, every error is
//! finite, a coarser time step never gives a smaller energy-balance error than a finer one, re-partitioning
//! intact joints into another N_r leaves the elastic response unchanged, and the outputs
//! (CSV, SVG, error bands) are written and consistent.

// the protocols crate's test helpers (materials, lattice specimens), one copy for both crates
#[path = "../../protocols/tests/suite/common/mod.rs"]
mod common;

use common::*;
use mesodem_protocols::*;
use mesodem_study::*;

fn study(test: LabTest, law: mesodem_contact::FlatJointedMaterial) -> (Sweep, SweepResults) {
    let base = prism(&law, 6, 12, 1e-4);
    let sweep = Sweep {
        test,
        reference: KnobValues {
            time_step_safety: 0.2,
            velocity_factor: 1.0,
            damping: 0.1,
            elements: 2,
            particle_scale: 1.0,
        },
        knobs: KnobSweep::table(vec![
            (Knob::TimeStepSafety, vec![0.2, 0.5, 0.9]),
            (Knob::LoadingVelocity, vec![4.0]),
            (Knob::FlatJointElements, vec![5.0]),
        ]),
        sample_every: 10,
        extra: vec![("paper".to_owned(), KnobValues::PAPER)],
    };
    let mut built = 0;
    let results = run_sweep(
        &sweep,
        |s: &KnobValues| {
            built += 1;
            let (specimen, law) = with_flat_joint_elements(&base, &law, s.elements)?;
            Ok(Case {
                specimen,
                law,
                wall_law: law.linear,
            })
        },
        |r| {
            eprintln!(
                "{:18} {:>4} steps {:>6} dt {:.3e} σ {:.6e} errors {:?} {:?} {:?} energy {:.3e} K/U {:?}",
                r.label,
                r.value,
                r.steps,
                r.time_step,
                r.peak_stress.unwrap_or(f64::NAN),
                r.peak_stress_error,
                r.peak_strain_error,
                r.modulus_error,
                r.energy_balance_error,
                r.kinetic_to_stored
            )
        },
    )
    .unwrap();
    // one case per distinct N_r (2 and 5), reused by the other runs
    assert_eq!(built, 2);
    (sweep, results)
}

/// Coarser step ⇒ energy-balance error not smaller, on the same test (σt = 20 MPa: the joints
/// break; measured 6.8e-3, 1.9e-2, 5.0e-2 at safety 0.2, 0.5, 0.9).
#[test]
fn brittle_tension_energy_error_grows_with_the_time_step() {
    let law = material(table(E_STAR, KAPPA), 20e6, 150e6, 0.35);
    let (_, results) = study(LabTest::Tension(TensionConfig::default()), law);
    let e: Vec<f64> = results.rows[..3]
        .iter()
        .map(|r| r.energy_balance_error)
        .collect();
    assert!(e[0] <= e[1] && e[1] <= e[2], "{e:?}");
}

#[test]
fn sweep_errors_reference_energy_and_outputs() {
    let config = elastic_compression(2e-4);
    let (_, results) = study(LabTest::Compression(config), strong());
    let rows = &results.rows;
    // reference, safety 0.5 and 0.9 (0.2 is the reference), velocity ×4, N_r = 5, paper
    assert_eq!(rows.len(), 6);
    let reference = &rows[0];
    assert_eq!(reference.label, "reference");
    assert_eq!(reference.headline_error(), Some(0.0));
    for r in rows {
        assert_eq!(r.stop, StopReason::StrainLimit, "{}", r.label);
        for e in [r.peak_stress_error, r.peak_strain_error, r.modulus_error] {
            assert!(e.is_some_and(f64::is_finite), "{}: {e:?}", r.label);
        }
        assert!(r.energy_balance_error.is_finite());
        assert!(r.particle_steps_per_s > 0.0 && r.wall_time > 0.0);
    }

    // elastic loading: the balance error (1.36e-5 of the work) does not depend on the step
    // (0.2/0.5/0.9 differ by 5e-4 of it, not in order); the ordering is checked on a breaking
    // run, where the error is O(dt) (`brittle_tension_energy_error_grows_with_the_time_step`)
    let by_safety = |s: f64| {
        rows.iter()
            .find(|r| r.label != "paper" && (r.setting.time_step_safety - s).abs() < 1e-12)
            .unwrap()
    };
    assert!(by_safety(0.9).steps < by_safety(0.2).steps);

    // intact joints re-partitioned from N_r = 2 to 5: the same elastic response
    let nr = rows
        .iter()
        .find(|r| r.knob == Some(Knob::FlatJointElements))
        .unwrap();
    assert_eq!(nr.setting.elements, 5);
    assert!(
        nr.headline_error().unwrap() < 1e-9,
        "{:?}",
        nr.headline_error()
    );

    // recommendations: one per swept knob, a swept or the reference value
    let rec = recommend(&results, Tolerance::default());
    assert_eq!(rec.len(), 3);
    for r in &rec {
        let ok = rows
            .iter()
            .any(|row| (row.setting.value(r.knob) - r.value).abs() < 1e-12);
        assert!(ok && r.headline_error <= 0.02, "{r:?}");
    }

    // error bands: zero at the reference, the measured error at a studied value, in between
    let bands = ErrorBands::from_results(std::slice::from_ref(&results), "test");
    let at = |s: KnobValues| bands.expected(Protocol::Compression, &s).unwrap();
    let zero = at(reference.setting);
    assert!(zero.headline() <= 0.0 && !zero.extrapolated);
    let e9_band = at(reference.setting.with(Knob::TimeStepSafety, 0.9));
    let measured = by_safety(0.9).peak_stress_error.unwrap();
    assert!(
        (e9_band.peak_stress - measured.max(by_safety(0.5).peak_stress_error.unwrap())).abs()
            < 1e-15
    );
    let e7 = at(reference.setting.with(Knob::TimeStepSafety, 0.7));
    assert!(e7.peak_stress <= e9_band.peak_stress && !e7.extrapolated);
    assert!(at(reference.setting.with(Knob::Damping, 0.5)).extrapolated);
    assert!(
        bands
            .expected(Protocol::Tension, &reference.setting)
            .is_none()
    );

    // outputs
    let dir = std::env::temp_dir().join(format!("mesodem_wp_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    write_csv(&dir.join("c.csv"), rows).unwrap();
    write_svg(&dir.join("c.svg"), &results).unwrap();
    let csv = std::fs::read_to_string(dir.join("c.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some(CSV_HEADER));
    let columns = CSV_HEADER.split(',').count();
    assert!(lines.clone().all(|l| l.split(',').count() == columns));
    assert_eq!(lines.count(), rows.len());
    let svg = std::fs::read_to_string(dir.join("c.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("time_step_safety"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn broken_joints_cannot_be_repartitioned_and_bad_settings_are_rejected() {
    let law = strong();
    let mut sp = prism(&law, 4, 4, 1e-4);
    assert!(with_flat_joint_elements(&sp, &law, 17).is_err());
    if let mesodem_contact::MaterialContact::Joint(st) = &mut sp.contacts[0].state {
        st.bonded = 0b01;
        st.broken_tension = 0b10;
    }
    assert!(matches!(
        with_flat_joint_elements(&sp, &law, 4),
        Err(ProtocolError::InvalidSpecimen { .. })
    ));
    let sweep = Sweep {
        test: LabTest::Tension(TensionConfig::default()),
        reference: KnobValues {
            velocity_factor: 0.0,
            ..KnobValues::PAPER
        },
        knobs: Vec::new(),
        sample_every: 10,
        extra: Vec::new(),
    };
    let r = run_sweep(
        &sweep,
        |_: &KnobValues| {
            Ok(Case {
                specimen: sp.clone(),
                law,
                wall_law: law.linear,
            })
        },
        |_| {},
    );
    assert!(matches!(r, Err(ProtocolError::Invalid(_))));
}

/// The tabulated study: zero at each reference, the measured band at a studied value.
#[test]
fn study_bands_are_tabulated() {
    let bands = ErrorBands::study();
    for protocol in [Protocol::Tension, Protocol::Compression, Protocol::Flexure] {
        let (_, reference) = *bands
            .references
            .iter()
            .find(|(p, _)| *p == protocol)
            .unwrap();
        // at the reference the band is the protocol's trajectory noise, nothing below it
        let floor = bands
            .noise_floors
            .iter()
            .find(|n| n.protocol == protocol)
            .unwrap();
        let at_reference = bands.expected(protocol, &reference).unwrap();
        assert_eq!(
            [
                at_reference.peak_stress,
                at_reference.peak_strain,
                at_reference.modulus
            ]
            .map(f64::to_bits),
            [floor.peak_stress, floor.peak_strain, floor.modulus].map(f64::to_bits)
        );
        let fast = reference.with(Knob::LoadingVelocity, 2.0);
        let e = bands.expected(protocol, &fast).unwrap();
        assert!(e.peak_stress > 0.0 && e.headline().is_finite() && !e.extrapolated);
    }
}

/// A setting whose specimen cannot be prepared is listed as skipped and the sweep goes on; a
/// reference that cannot be prepared is an error.
#[test]
fn unpreparable_settings_are_skipped_but_not_the_reference() {
    let law = strong();
    let base = prism(&law, 6, 12, 1e-4);
    let config = elastic_compression(2e-4);
    let reference = KnobValues {
        time_step_safety: 0.5,
        velocity_factor: 4.0,
        damping: 0.1,
        elements: 2,
        particle_scale: 1.0,
    };
    let sweep = Sweep {
        test: LabTest::Compression(config),
        reference,
        knobs: KnobSweep::table(vec![(Knob::Resolution, vec![2.0])]),
        sample_every: 10,
        extra: vec![],
    };
    let factory = |fail_at: f64| {
        let base = base.clone();
        move |s: &KnobValues| {
            if (s.particle_scale - fail_at).abs() < 1e-12 {
                return Err(ProtocolError::InvalidSpecimen {
                    message: "too coarse".into(),
                });
            }
            let (specimen, law) = with_flat_joint_elements(&base, &law, s.elements)?;
            Ok(Case {
                specimen,
                law,
                wall_law: law.linear,
            })
        }
    };
    let results = run_sweep(&sweep, factory(2.0), |_| {}).unwrap();
    assert_eq!(results.rows.len(), 1);
    assert_eq!(
        results.skipped,
        vec![("particle_scale".to_owned(), 2.0, "too coarse".to_owned())]
    );
    assert!(matches!(
        run_sweep(&sweep, factory(1.0), |_| {}),
        Err(ProtocolError::InvalidSpecimen { .. })
    ));
}
