//! Deliberately unstable runs stop with a typed divergence naming the step and the particle,
//! within a bounded number of steps, and no NaN reaches an output: the protocol returns `Err`
//! (no result) and every checkpoint written before the failure holds finite values only.

use std::path::{Path, PathBuf};

use crate::common::*;
use mesodem_contact::{FlatJointedMaterial, LinearLaw};
use mesodem_protocols::*;
use mesodem_scene::SceneError;

fn scratch(name: &str) -> PathBuf {
    scratch_dir("divergence", name)
}

/// The run's error as (step, particle), after checking it is a divergence whose message
/// names both.
fn diverged<T: std::fmt::Debug>(r: Result<T, ProtocolError>, max_step: u64) -> (u64, u32) {
    let e = r.expect_err("the unstable run must fail");
    let ProtocolError::Scene(SceneError::Diverged {
        step,
        particle,
        quantity,
        value,
    }) = e
    else {
        panic!("expected a divergence, got {e:?}");
    };
    let text = e.to_string();
    eprintln!("{text}");
    assert!(text.contains(&format!("step {step}")), "{text}");
    assert!(text.contains(&format!("particle {}", particle.0)), "{text}");
    assert!(!quantity.is_empty());
    assert!(
        step <= max_step,
        "diverged only at step {step} (bound {max_step})"
    );
    let _ = value;
    (step, particle.0)
}

/// The checkpoint left behind exists and every value in it is finite.
fn checkpoint_is_finite(path: &Path) {
    let ck = CompressionCheckpoint::<FlatJointedMaterial, LinearLaw>::read(path).unwrap();
    let p = &ck.scene.particles;
    assert!(
        p.is_consistent(),
        "non-finite particle state in a checkpoint"
    );
    for c in &ck.progress.unwrap().curve {
        assert!(c.stress.is_finite() && c.strain.is_finite() && c.kinetic_energy.is_finite());
    }
}

/// A run at the time step `dt` (whatever its stability), capped at 10⁵ steps.
fn forced_step(dt: f64) -> RunConfig {
    RunConfig {
        time_step: Some(dt),
        max_steps: 100_000,
        ..RunConfig::default()
    }
}

fn stable_step(law: FlatJointedMaterial) -> f64 {
    let sp = prism(&law, 6, 10, 1e-4);
    let cfg = capped_compression(10);
    run_compression(&sp, law, law.linear, &cfg)
        .unwrap()
        .measurements
        .time_step
}

#[test]
fn a_time_step_above_the_critical_one_diverges_with_a_typed_error() {
    let law = strong();
    // the default step is 0.8 of the stable estimate; 2.5 times it is just beyond critical
    // (the instability grows over ~100 steps, so checkpoints are written before it shows),
    // ten times it far beyond
    let dt = stable_step(law);
    let sp = prism(&law, 6, 10, 1e-4);
    let dir = scratch("dt");
    let ckpt = dir.join("run.ckpt");
    let cfg = CompressionConfig {
        run: RunConfig {
            checkpoint: Some(CheckpointConfig {
                path: ckpt.clone(),
                every_steps: 5,
                resume: false,
                every_seconds: None,
            }),
            ..forced_step(2.5 * dt)
        },
        ..CompressionConfig::default()
    };
    let (step, _) = diverged(run_compression(&sp, law, law.linear, &cfg), 2000);
    assert!(step > 5, "diverged before the first checkpoint");
    checkpoint_is_finite(&ckpt);
    let dt = 10.0 * dt;

    let tension = TensionConfig {
        run: forced_step(dt),
        ..TensionConfig::default()
    };
    diverged(run_tension(&sp, law, &tension), 2000);

    let beam_sp = beam(&law, 24, 6, 1e-4);
    let flexure = FlexureConfig {
        run: RunConfig {
            time_step: Some(dt),
            ..RunConfig::default()
        },
        ..FlexureConfig::default().scaled(0.2)
    };
    diverged(run_flexure(&beam_sp, law, law.linear, &flexure), 2000);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_absurd_stiffness_diverges_at_a_normal_time_step_and_stays_finite_at_its_own() {
    let normal = strong();
    let dt = stable_step(normal);
    let absurd = material(table(1e30, KAPPA), 1e9, 5e9, 0.3);
    let sp = prism(&absurd, 6, 10, 1e-4);
    // the paste's time step with E* = 1e30 Pa: ~10^10 times too long
    let cfg = CompressionConfig {
        run: forced_step(dt),
        ..CompressionConfig::default()
    };
    diverged(run_compression(&sp, absurd, absurd.linear, &cfg), 100);
    // with its own stable step the run is sound: finite, stopped by its rule or the cap
    // (the joints break at a strain of ~1e-21)
    let own = capped_compression(2000);
    let r = run_compression(&sp, absurd, absurd.linear, &own).unwrap();
    eprintln!(
        "E* = 1e30 Pa, own time step {:.3e} s: stop {:?} after {} steps",
        r.measurements.time_step, r.measurements.stop, r.measurements.steps
    );
    assert!(r.measurements.steps <= 2000);
    // the stable step scales as 1/√E*: (3e10/1e30)^½ ≈ 1.7e-10
    assert!(r.measurements.time_step < 1e-9 * dt);
    assert!(
        r.curve
            .iter()
            .all(|p| p.stress.is_finite() && p.kinetic_energy.is_finite())
    );
    assert!(serde_json::to_string(&r).is_ok());
}
