//! End to end: the pipeline on tiny specimens (one mixture, quick scale, a reduced grid), the
//! structure and sanity of its outputs, the calibrated σt reproducing the tiny run's target
//! flexural strength within the root finder's tolerance, the refusal of inconsistent
//! targets, and grid results independent of the thread count.

use crate::common::test_meta;
use mesodem_calibration::*;
use mesodem_calibration::{
    FamilyMember, NoProgress, PipelineConfig, RigConfigs, RunContext, SpecimenScale, flexure_grid,
    mixture_specimens, run_mixture,
};
use mesodem_outputs::{Summary, write_outputs};

fn tiny_config() -> PipelineConfig {
    let mut config = PipelineConfig::paper(SpecimenScale::Quick, 11);
    config.indentation_params.pairs = 3;
    config.indentation_params.inversion.alpha_step = 0.05;
    // two grid values far apart, so that Brent iterates inside the grid's bracket (the beam's
    // ASTM flexural strength is about 1.9–2.5 σt with the 0.2 d50 installation gap, and the
    // paper's one-punch reading of the 8 MPa target is an ASTM 16 MPa, so σt near 7 MPa)
    config.flexure.grid_tensile_strengths = vec![2e6, 30e6];
    config.compression.max_iterations = 3;
    config
}

#[test]
fn quick_pipeline_runs_end_to_end_and_writes_its_outputs() {
    let preset = MixturePreset::m20l30();
    let t = std::time::Instant::now();
    let r = run_mixture(&preset, &tiny_config(), &NoProgress).unwrap();
    let summary = r.summary.clone();
    let s = &summary;
    eprintln!(
        "tiny pipeline {:.1} s: sigma_t {:.3} MPa -> {:.3} MPa (target {}), {:?} after {} evaluations; c {:.1} MPa -> compression {:.1} MPa; tension {:.2} MPa",
        t.elapsed().as_secs_f64(),
        s.calibrated.tensile_strength / 1e6,
        s.flexural_strength_read / 1e6,
        preset.targets.flexural_strength / 1e6,
        s.flexure_root.stop,
        s.flexure_root.evaluations.len(),
        s.calibrated.cohesion / 1e6,
        s.compression.peak_stress / 1e6,
        s.tension.peak_stress / 1e6
    );
    // stage (a): labelled synthetic, pairs within the family, in cohesion order
    assert!(s.indentation.synthetic && s.indentation.source.contains("SYNTHETIC"));
    let fam = &s.indentation.family;
    assert!(!s.indentation.selected.is_empty() && s.indentation.selected.len() <= 3);
    assert!(
        s.indentation
            .selected
            .iter()
            .all(|p| p.cohesion >= fam[0].cohesion && p.cohesion <= fam[fam.len() - 1].cohesion)
    );
    // stage (b): grid in fixed order, strength increasing with sigma_t at each pair
    assert_eq!(s.flexure_grid.len(), 2 * s.indentation.selected.len());
    for pair in s.flexure_grid.chunks(2) {
        assert_eq!(
            pair[0].strengths.cohesion.to_bits(),
            pair[1].strengths.cohesion.to_bits()
        );
        assert!(pair[0].strengths.tensile_strength < pair[1].strengths.tensile_strength);
        assert!(pair[0].peak_stress < pair[1].peak_stress);
    }
    // the calibrated sigma_t reproduces the target within the root finder's tolerance, or the
    // finder pinned a jump of the response across the target to within its parameter
    // tolerance (the 224-grain beam's peak is discontinuous in sigma_t: on seed 11 it goes
    // 7.92 -> 8.18 MPa between sigma_t 4.348 and 4.365 MPa) and reports the nearer side
    let root = &s.flexure_root;
    // the root finder's target is the ASTM strength that reads as the target
    assert_eq!(
        root.target.to_bits(),
        s.flexural_reading
            .astm_target(preset.targets.flexural_strength)
            .to_bits()
    );
    if let Some([below, above]) = root.jump_across_target() {
        eprintln!("flexure response jumps across the target: {below:?} / {above:?}");
        assert!(below.response < root.target && above.response > root.target);
        let nearer = if root.target - below.response < above.response - root.target {
            below
        } else {
            above
        };
        assert_eq!(s.flexural_strength.to_bits(), root.response.to_bits());
        assert!((root.response - root.target).abs() <= (nearer.response - root.target).abs());
    } else {
        assert!(root.within_tolerance(), "{:?}", root.evaluations);
        // the root works on the ASTM strength: one punch's reading of it meets the target
        assert_eq!(s.flexural_reading, FlexuralReading::OnePunch);
        assert_eq!(
            s.flexural_strength_read.to_bits(),
            (0.5 * s.flexural_strength).to_bits()
        );
        assert!(
            (s.flexural_strength - 2.0 * preset.targets.flexural_strength).abs()
                <= root.params.response_tolerance
        );
    }
    assert!(
        s.flexure_root.evaluations.len() >= 3,
        "Brent iterated inside the grid bracket"
    );
    assert!(s.calibrated.tensile_strength > 2e6 && s.calibrated.tensile_strength < 30e6);
    // stages (c), (d): sane peaks, every run timed
    assert!(s.compression.peak_stress > s.tension.peak_stress && s.tension.peak_stress > 0.0);
    assert!(
        fam.iter()
            .any(|p| p.cohesion.to_bits() == s.calibrated.cohesion.to_bits())
            || s.compression_bracketed
    );
    for rec in s
        .flexure_grid
        .iter()
        .chain(&s.flexure_runs)
        .chain(&s.compression_runs)
        .chain([&s.tension])
    {
        assert!(
            rec.wall_seconds > 0.0
                && rec.steps > 0
                && rec.particle_steps_per_second > 0.0
                && !rec.curve.is_empty()
        );
        // the work–precision study covers all three protocols
        assert!(
            rec.expected_error.is_some(),
            "{:?}: expected error band",
            rec.protocol
        );
        if let Some(e) = rec.expected_error {
            assert!(e.headline().is_finite() && e.headline() >= 0.0);
        }
    }

    // (e) outputs
    let dir = std::env::temp_dir().join(format!("mesodem_calibration_e2e_{}", std::process::id()));
    let meta = test_meta();
    let files = write_outputs(&dir, &[r], &meta).unwrap();
    for name in [
        "report.md",
        "summary.json",
        "fig05_modulus_hardness.svg",
        "fig10b_flexure_M20L30.svg",
        "fig11_compression_M20L30.svg",
        "fig14a_tension.svg",
        "fig15_uniaxial.svg",
        "curves/M20L30_flexure.csv",
        "vtk/M20L30_tension_network.vtk",
        "vtk/M20L30_flexure_particles.vtk",
    ] {
        assert!(files.contains(&dir.join(name)), "{name} missing");
        assert!(std::fs::metadata(dir.join(name)).unwrap().len() > 0);
    }
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(
        report.contains("SYNTHETIC")
            && report.contains("| σt (MPa) |")
            && report.contains("total wall time")
            && report.contains("expected error (study)")
    );
    let summary: Summary =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary.mixtures.len(), 1);
    assert_eq!(summary.mixtures[0].calibrated, s.calibrated);
    let csv = std::fs::read_to_string(dir.join("curves/M20L30_flexure.csv")).unwrap();
    assert!(csv.starts_with(
        "run,protocol,tensile_strength_Pa,cohesion_Pa,friction_angle_rad,strain,stress_Pa\n"
    ));
    let vtk = std::fs::read_to_string(dir.join("vtk/M20L30_tension_network.vtk")).unwrap();
    assert!(vtk.starts_with("# vtk DataFile Version 3.0") && vtk.contains("LINES"));
    assert!(
        std::fs::read_to_string(dir.join("fig05_modulus_hardness.svg"))
            .unwrap()
            .contains("<svg")
    );
    // no non-finite number reaches a CSV, JSON or VTK file
    for f in &files {
        let name = f.to_string_lossy();
        if name.ends_with(".csv") || name.ends_with(".json") || name.ends_with(".vtk") {
            let text = std::fs::read_to_string(f).unwrap();
            let bad = text
                .split(|c: char| c == ',' || c.is_whitespace() || c == ':' || c == '[' || c == ']')
                .any(|tok| {
                    matches!(
                        tok.trim_matches('"'),
                        "NaN" | "nan" | "inf" | "-inf" | "Infinity" | "-Infinity"
                    )
                });
            assert!(!bad, "{name} holds a non-finite number");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn calibration_refuses_inconsistent_targets() {
    let mut preset = MixturePreset::m20l30();
    preset.targets.flexural_strength = 150e6;
    assert!(matches!(
        run_mixture(&preset, &tiny_config(), &NoProgress),
        Err(CalibrationError::InconsistentTargets {
            field: "targets.flexural_strength",
            ..
        })
    ));
    let mut preset = MixturePreset::f17_5m7_5l5();
    preset.targets.failure_strain = [0.0045, 0.003];
    assert!(matches!(
        run_mixture(&preset, &tiny_config(), &NoProgress),
        Err(CalibrationError::InconsistentTargets { .. })
    ));
    preset.targets.failure_strain = [0.003, f64::NAN];
    assert!(matches!(
        run_mixture(&preset, &tiny_config(), &NoProgress),
        Err(CalibrationError::Invalid(_))
    ));
}

#[test]
fn grid_results_do_not_depend_on_the_thread_count() {
    let preset = MixturePreset::m20l30();
    let sp = mixture_specimens(&preset, SpecimenScale::Quick, 5).unwrap();
    let settings = RigConfigs::paper(SpecimenScale::Quick, 0.1, 0.0);
    let ctx = RunContext::new(&settings, &NoProgress);
    let pairs: Vec<FamilyMember> = [(100e6, 0.1), (150e6, 0.2)]
        .iter()
        .map(|&(c, phi)| FamilyMember {
            cohesion: c,
            friction_angle: phi,
            alpha: 0.0,
            dp_cohesion: c,
            objective: 0.0,
        })
        .collect();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| flexure_grid(&sp.beam.specimen, &pairs, &[10e6], &ctx, "grid").unwrap())
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(one.len(), 2);
    for (a, b) in one.iter().zip(&two) {
        assert_eq!(a.strengths, b.strengths);
        assert_eq!(a.peak_stress.to_bits(), b.peak_stress.to_bits());
        assert_eq!(a.curve, b.curve);
    }
}
