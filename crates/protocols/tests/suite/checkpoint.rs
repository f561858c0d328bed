//! Checkpoint and restart: a run resumed from its last checkpoint (compression, tension;
//! flexure from seating and from loading) gives bitwise the result of the uninterrupted run;
//! writing checkpoints does not change the result; a corrupt, truncated, foreign (other
//! configuration, protocol or contact laws) or inconsistent checkpoint is a typed error; a
//! layout-2 checkpoint resumes an axial compression bitwise and is refused for a servo run.

use std::path::{Path, PathBuf};

use crate::common::*;
use mesodem_contact::{FlatJointedMaterial, LinearLaw, LinearParams, LinearStiffness};
use mesodem_protocols::*;
use serde::Serialize;

type CompressionCk = CompressionCheckpoint<FlatJointedMaterial, LinearLaw>;

fn scratch(name: &str) -> PathBuf {
    scratch_dir("checkpoint", name)
}

/// Every f64 as its bits: postcard writes them verbatim.
fn bits<T: Serialize + ?Sized>(x: &T) -> Vec<u8> {
    postcard::to_stdvec(x).unwrap()
}

fn brittle() -> FlatJointedMaterial {
    material(table(E_STAR, KAPPA), 15e6, 150e6, 0.35)
}

/// Ten times the paper's platen speed: a small brittle prism fails within a few 10⁴ steps.
fn compression_config() -> CompressionConfig {
    fast_compression(200_000)
}

/// The result without the settings that do not change it (checkpoint file, threads).
fn compression_bits(r: &CompressionResult) -> Vec<u8> {
    let mut r = r.clone();
    r.config.run.checkpoint = None;
    r.config.run.threads = 1;
    bits(&r)
}

/// Equal byte strings, or the first differing byte (not the whole dump).
fn assert_same(a: &[u8], b: &[u8], what: &str) {
    if a != b {
        let k = a.iter().zip(b).position(|(x, y)| x != y);
        panic!(
            "{what}: results differ (lengths {} and {}, first difference at byte {k:?})",
            a.len(),
            b.len()
        );
    }
}

/// Runs the compression `cfg` on `sp` writing checkpoints to `path` every `every` steps (it
/// sets `cfg.run.checkpoint` so, without resume), checks that writing them leaves the result
/// bitwise the uninterrupted run's `plain`, and reads the last checkpoint written.
fn write_one_checkpoint(
    sp: &TestSpecimen,
    law: FlatJointedMaterial,
    cfg: &mut CompressionConfig,
    path: &Path,
    every: u64,
    plain: &CompressionResult,
) -> CompressionCk {
    cfg.run.checkpoint = checkpointing(path, every, false);
    let written = run_compression(sp, law, law.linear, cfg).unwrap();
    assert_same(
        &compression_bits(&written),
        &compression_bits(plain),
        "writing checkpoints changed the result",
    );
    CompressionCk::read(path).unwrap()
}

#[test]
fn compression_resumed_from_its_last_checkpoint_is_bitwise_the_uninterrupted_run() {
    let law = brittle();
    // more than one 512-pair chunk: the candidate-pair order then shows in the sums
    let sp = jittered(&law, 12, 24, 1e-4, false, 21);
    let cfg = compression_config();
    let t0 = std::time::Instant::now();
    let plain = run_compression(&sp, law, law.linear, &cfg).unwrap();
    let m = &plain.measurements;
    eprintln!(
        "compression: {} steps, stop {:?}, {} cracks, {:.2} s",
        m.steps,
        m.stop,
        m.cracks.len(),
        t0.elapsed().as_secs_f64()
    );
    assert!(m.finished() && !m.cracks.is_empty());

    let dir = scratch("compression");
    let path = dir.join("run.ckpt");
    // one checkpoint, at mid-run: half the run is then continued from it
    let every = m.steps / 2 + 7;
    let mut with = cfg.clone();
    let ck = write_one_checkpoint(&sp, law, &mut with, &path, every, &plain);
    let progress = ck.progress.as_ref().unwrap();
    assert_eq!(progress.steps, every, "the only checkpoint is at mid-run");
    assert!(progress.steps < m.steps && !progress.curve.is_empty());
    assert!(
        progress.counted_cracks > 0,
        "the checkpoint should be taken after breakage started"
    );

    with.run.checkpoint = checkpointing(&path, every, true);
    with.run.threads = 2;
    let resumed = run_compression(&sp, law, law.linear, &with).unwrap();
    assert_same(
        &compression_bits(&resumed),
        &compression_bits(&plain),
        "resumed on 2 threads",
    );
    // the resumed run really started from the checkpoint: its curve up to there is the
    // checkpoint's (bitwise), so it was not recomputed
    assert_same(
        &bits(&resumed.curve[..progress.curve.len()]),
        &bits(&progress.curve),
        "curve up to the checkpoint",
    );
    resumes_from_format_2(&ck, &plain, |path| {
        with.run.checkpoint = checkpointing(path, every, true);
        run_compression(&sp, law, law.linear, &with)
    });
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The compression sample of checkpoint layout 2 (before the median lateral strain), field by
/// field as that layout wrote it; written out here, not taken from the crate.
#[derive(Serialize)]
struct CompressionSampleV2 {
    lateral_strain: f64,
    platen_forces: [f64; 2],
    region_stress: Tensor2,
    region_strain: Tensor2,
}

/// The checkpoint `ck` rewritten in layout 2 (its samples without the median, format 2 in
/// the header) and resumed by `run` from a file: the curve and measurements are bitwise the
/// uninterrupted run's `plain`; the samples after the checkpoint are too, those before it
/// carry the mean lateral strain as their median. The layout-2 payload does not decode as
/// layout 3: the reader really takes the old layout.
fn resumes_from_format_2(
    ck: &CompressionCk,
    plain: &CompressionResult,
    run: impl FnOnce(&Path) -> Result<CompressionResult, ProtocolError>,
) {
    let p = ck.progress.as_ref().unwrap();
    let (v2, payload) = format_2_bytes(ck, ck.fingerprint);
    assert!(matches!(
        CompressionCk::from_bytes(&checkpoint::frame(CHECKPOINT_MAGIC, 3, &payload)),
        Err(CheckpointError::Decode { .. })
    ));
    let back = CompressionCk::from_bytes(&v2).unwrap();
    assert_eq!(back.progress.unwrap().samples.len(), p.samples.len());
    let dir = scratch("format2");
    let path = dir.join("run.ckpt");
    std::fs::write(&path, &v2).unwrap();
    let resumed = run(&path).unwrap();
    assert_same(
        &bits(&resumed.curve),
        &bits(&plain.curve),
        "format 2: curve",
    );
    assert_same(
        &bits(&resumed.measurements),
        &bits(&plain.measurements),
        "format 2: measurements",
    );
    let n = p.samples.len();
    assert_eq!(resumed.samples.len(), plain.samples.len());
    for (a, b) in resumed.samples[..n].iter().zip(&plain.samples) {
        let mean_as_median = CompressionSample {
            lateral_strain_median: b.lateral_strain,
            ..*b
        };
        assert_eq!(bits(a), bits(&mean_as_median));
    }
    assert_same(
        &bits(&resumed.samples[n..]),
        &bits(&plain.samples[n..]),
        "format 2: samples after the checkpoint",
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The checkpoint `ck` as layout 2 wrote it, under `fingerprint`: the file bytes (format 2 in
/// the header) and their payload.
fn format_2_bytes(ck: &CompressionCk, fingerprint: u64) -> (Vec<u8>, Vec<u8>) {
    let p = ck.progress.as_ref().unwrap();
    let old = Checkpoint {
        protocol: ck.protocol.clone(),
        fingerprint,
        scene: &ck.scene,
        stage: (),
        progress: Some(LoadingProgress {
            samples: p
                .samples
                .iter()
                .map(|x| CompressionSampleV2 {
                    lateral_strain: x.lateral_strain,
                    platen_forces: x.platen_forces,
                    region_stress: x.region_stress,
                    region_strain: x.region_strain,
                })
                .collect(),
            steps: p.steps,
            start_step: p.start_step,
            start_time: p.start_time,
            start_cracks: p.start_cracks,
            counted_cracks: p.counted_cracks,
            counts: p.counts,
            curve: p.curve.clone(),
            peak: p.peak,
            network_at_peak: p.network_at_peak.clone(),
        }),
    };
    let payload = postcard::to_stdvec(&old).unwrap();
    (checkpoint::frame(CHECKPOINT_MAGIC, 2, &payload), payload)
}

/// A layout-2 checkpoint of a compression under the lateral-strain servo is refused with a
/// typed error (issue 28): that layout held no median lateral strain, the reading the servo's
/// state is rebuilt from, so the resumed run would be neither the layout-2 run (whose servo
/// read the mean) nor the present one. The checkpoint is taken after the switch, where the
/// median and the mean differ; it is refused under this run's fingerprint and under another
/// one (a real layout-2 file's: the servo settings gained `crack_arrest` since), the file is
/// left as it was, and the same checkpoint in layout 3 resumes bitwise.
#[test]
fn a_format_2_checkpoint_of_a_servo_run_is_refused() {
    let law = brittle();
    let sp = jittered(&law, 12, 24, 1e-4, false, 21);
    let control = LateralControl {
        max_lateral_strain: Some(1e-3),
        ..LateralControl::default()
    };
    let dir = scratch("format2_servo");
    let path = dir.join("run.ckpt");
    let mut cfg = CompressionConfig {
        control: PlatenControl::LateralStrainRate(control),
        ..fast_compression(60_000)
    };
    let t0 = std::time::Instant::now();
    let plain = run_compression(&sp, law, law.linear, &cfg).unwrap();
    let m = &plain.measurements;
    let g = plain.servo.as_ref().unwrap().gains;
    let switch_step = plain.curve[g.switch_index].step;
    eprintln!(
        "servo compression: {} steps, stop {:?}, switch at step {switch_step}, {:.2} s",
        m.steps,
        m.stop,
        t0.elapsed().as_secs_f64()
    );
    // one checkpoint, half-way between the switch and the end
    let every = (switch_step + m.steps) / 2;
    let ck = write_one_checkpoint(&sp, law, &mut cfg, &path, every, &plain);
    let p = ck.progress.as_ref().unwrap();
    assert!(
        g.switch_index < p.curve.len() && p.steps < m.steps,
        "the checkpoint (loading step {}) lies after the switch (sample {}) and before the end",
        p.steps,
        g.switch_index
    );
    assert!(
        p.samples
            .iter()
            .any(|x| x.lateral_strain_median.to_bits() != x.lateral_strain.to_bits()),
        "the servo's reading (the median) differs from the mean layout 2 held"
    );
    let layout_3 = std::fs::read(&path).unwrap();
    cfg.run.checkpoint = checkpointing(&path, every, true);
    for fingerprint in [ck.fingerprint, ck.fingerprint ^ 1] {
        let (v2, _) = format_2_bytes(&ck, fingerprint);
        std::fs::write(&path, &v2).unwrap();
        let e = checkpoint_error(run_compression(&sp, law, law.linear, &cfg));
        assert!(
            matches!(e, CheckpointError::Superseded { found: 2, .. }),
            "fingerprint {fingerprint:#x}: {e:?}"
        );
        assert_eq!(
            std::fs::read(&path).unwrap(),
            v2,
            "the refused file is kept"
        );
    }
    std::fs::write(&path, &layout_3).unwrap();
    let resumed = run_compression(&sp, law, law.linear, &cfg).unwrap();
    assert_same(
        &compression_bits(&resumed),
        &compression_bits(&plain),
        "the layout-3 checkpoint resumed",
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn tension_resumed_from_its_last_checkpoint_is_bitwise_the_uninterrupted_run() {
    let law = brittle();
    let sp = jittered(&law, 8, 16, 1e-4, false, 4);
    let cfg = TensionConfig {
        run: RunConfig {
            sample_every: 50,
            max_steps: 200_000,
            ..RunConfig::default()
        },
        ..TensionConfig::default()
    };
    let plain = run_tension(&sp, law, &cfg).unwrap();
    let steps = plain.measurements.steps;
    assert!(plain.measurements.finished() && !plain.measurements.cracks.is_empty());
    let dir = scratch("tension");
    let path = dir.join("run.ckpt");
    let mut with = cfg.clone();
    with.run.checkpoint = checkpointing(&path, steps / 2 + 3, false);
    run_tension(&sp, law, &with).unwrap();
    with.run.checkpoint = checkpointing(&path, steps / 2 + 3, true);
    let mut resumed = run_tension(&sp, law, &with).unwrap();
    resumed.config.run.checkpoint = None;
    assert_same(&bits(&resumed), &bits(&plain), "tension resumed");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A short flexure: the loading checkpoint falls inside the smooth start, and the loading
/// stays shorter than the seating.
fn flexure_config() -> FlexureConfig {
    short_flexure(3e-5)
}

#[test]
fn flexure_resumed_while_seating_or_loading_is_bitwise_the_uninterrupted_run() {
    let law = strong();
    let sp = beam(&law, 24, 6, 1e-4);
    let cfg = flexure_config();
    let plain = run_flexure(&sp, law, law.linear, &cfg).unwrap();
    let (seat, load) = (plain.seating.cycles, plain.measurements.steps);
    eprintln!(
        "flexure: {seat} seating cycles, {load} loading steps, stop {:?}",
        plain.measurements.stop
    );
    assert!(plain.measurements.finished());
    let dir = scratch("flexure");
    let path = dir.join("run.ckpt");
    let run = |every: u64, resume: bool| {
        let mut c = cfg.clone();
        c.run.checkpoint = checkpointing(&path, every, resume);
        let mut r = run_flexure(&sp, law, law.linear, &c).unwrap();
        r.config.run.checkpoint = None;
        r
    };
    // (every, stage of the last checkpoint): one past half the seating cycles and longer
    // than the loading leaves a seating checkpoint; a short period a loading one
    let seating_every = (seat / 2 + 1).max(load + 1);
    assert!(
        seating_every < seat,
        "the test needs seating longer than loading"
    );
    for (every, seating_stage) in [(seating_every, true), (load / 3 + 1, false)] {
        let written = run(every, false);
        assert_same(&bits(&written), &bits(&plain), "flexure with checkpoints");
        let ck = FlexureCheckpoint::<FlatJointedMaterial, LinearLaw>::read(&path).unwrap();
        assert_eq!(
            matches!(ck.stage, FlexureStage::Seating { .. }),
            seating_stage
        );
        let resumed = run(every, true);
        assert_same(&bits(&resumed), &bits(&plain), "flexure resumed");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A checkpoint of a short compression run, its path, and the specimen/config that wrote it.
fn small_checkpoint(
    dir: &Path,
) -> (
    PathBuf,
    mesodem_packing::Specimen<mesodem_contact::MaterialContact>,
    CompressionConfig,
) {
    let law = strong();
    let sp = prism(&law, 6, 10, 1e-4);
    let path = dir.join("small.ckpt");
    let mut cfg = capped_compression(400);
    cfg.run.checkpoint = checkpointing(&path, 150, false);
    run_compression(&sp, law, law.linear, &cfg).unwrap();
    cfg.run.checkpoint = checkpointing(&path, 150, true);
    (path, sp, cfg)
}

fn checkpoint_error(r: Result<CompressionResult, ProtocolError>) -> CheckpointError {
    match r {
        Err(ProtocolError::Checkpoint { source, .. }) => source,
        other => panic!("expected a checkpoint error, got {other:?}"),
    }
}

#[test]
fn corrupt_truncated_foreign_or_inconsistent_checkpoints_are_typed_errors() {
    let dir = scratch("corrupt");
    let (path, sp, cfg) = small_checkpoint(&dir);
    let law = strong();
    let good = std::fs::read(&path).unwrap();
    let run = |bytes: &[u8]| {
        std::fs::write(&path, bytes).unwrap();
        run_compression(&sp, law, law.linear, &cfg)
    };
    // the good file resumes
    assert!(run(&good).is_ok());

    for cut in [0, 5, 20, good.len() / 2, good.len() - 1] {
        let e = checkpoint_error(run(&good[..cut]));
        assert!(
            matches!(
                e,
                CheckpointError::NotACheckpoint | CheckpointError::Length { .. }
            ),
            "cut at {cut}: {e:?}"
        );
    }
    let mut padded = good.clone();
    padded.push(0);
    assert!(matches!(
        checkpoint_error(run(&padded)),
        CheckpointError::Length { .. }
    ));
    let mut flipped = good.clone();
    let k = good.len() - 100;
    flipped[k] ^= 0x10;
    assert!(matches!(
        checkpoint_error(run(&flipped)),
        CheckpointError::Checksum { .. }
    ));
    let mut version = good.clone();
    version[8] = 9;
    assert!(matches!(
        checkpoint_error(run(&version)),
        CheckpointError::Format {
            found: 9,
            supported: CHECKPOINT_FORMAT
        }
    ));
    assert!(matches!(
        checkpoint_error(run(b"{\"not\": \"a checkpoint\"}")),
        CheckpointError::NotACheckpoint
    ));

    // another run's checkpoint: a different configuration, a different protocol
    std::fs::write(&path, &good).unwrap();
    let other = CompressionConfig {
        platen_velocity: 2.0 * cfg.platen_velocity,
        ..cfg.clone()
    };
    let e = checkpoint_error(run_compression(&sp, law, law.linear, &other));
    assert!(matches!(
        e,
        CheckpointError::OtherRun {
            what: "fingerprint",
            ..
        }
    ));
    // other contact laws (the fingerprint covers them): a weaker bond, a rougher platen
    let weaker = material(table(E_STAR, KAPPA), 0.5e9, 5e9, 0.3);
    let rough = LinearLaw::new(
        LinearParams::new(
            LinearStiffness::Deformability(table(E_STAR, KAPPA)),
            0.5,
            0.0,
        )
        .unwrap(),
    )
    .unwrap();
    for (what, r) in [
        (
            "bond law",
            run_compression(&sp, weaker, weaker.linear, &cfg),
        ),
        ("wall law", run_compression(&sp, law, rough, &cfg)),
    ] {
        assert!(
            matches!(
                checkpoint_error(r),
                CheckpointError::OtherRun {
                    what: "fingerprint",
                    ..
                }
            ),
            "{what}"
        );
    }
    let tension = TensionConfig {
        run: cfg.run.clone(),
        ..TensionConfig::default()
    };
    match run_tension(&sp, law, &tension) {
        Err(ProtocolError::Checkpoint {
            source: CheckpointError::Decode { .. } | CheckpointError::OtherRun { .. },
            ..
        }) => {}
        other => panic!("expected a foreign-checkpoint error, got {other:?}"),
    }

    // a well-formed file whose content does not fit: re-encoded with a valid checksum
    let mut ck = CompressionCk::from_bytes(&good).unwrap();
    ck.scene.particles.radius[2] *= 2.0;
    assert!(matches!(
        checkpoint_error(run(&ck.to_bytes().unwrap())),
        CheckpointError::Scene(mesodem_scene::SceneError::InvalidSnapshot { index: 2, .. })
    ));
    let mut ck = CompressionCk::from_bytes(&good).unwrap();
    ck.progress.as_mut().unwrap().counted_cracks = 1_000_000;
    assert!(matches!(
        checkpoint_error(run(&ck.to_bytes().unwrap())),
        CheckpointError::Inconsistent {
            what: "counted cracks",
            ..
        }
    ));
    let mut ck = CompressionCk::from_bytes(&good).unwrap();
    ck.progress.as_mut().unwrap().steps = cfg.run.max_steps;
    assert!(matches!(
        checkpoint_error(run(&ck.to_bytes().unwrap())),
        CheckpointError::Inconsistent {
            what: "loading steps",
            ..
        }
    ));
    let mut ck = CompressionCk::from_bytes(&good).unwrap();
    ck.progress = None;
    assert!(matches!(
        checkpoint_error(run(&ck.to_bytes().unwrap())),
        CheckpointError::Inconsistent { .. }
    ));

    // a missing file with resume starts afresh; an unreadable path is an I/O error
    std::fs::remove_file(&path).unwrap();
    assert!(run_compression(&sp, law, law.linear, &cfg).is_ok());
    assert!(path.exists(), "the fresh run writes its checkpoints");
    let mut bad_dir = cfg.clone();
    bad_dir.run.checkpoint = checkpointing(&dir.join("missing/dir/x.ckpt"), 150, false);
    assert!(matches!(
        run_compression(&sp, law, law.linear, &bad_dir),
        Err(ProtocolError::Io { .. })
    ));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn checkpoint_settings_load_from_toml_and_are_validated() {
    let c = CompressionConfig::from_toml_str(
        "[run]\nmax_steps = 10\n[run.checkpoint]\npath = \"a/b.ckpt\"\nevery_steps = 5\n",
    )
    .unwrap();
    let ck = c.run.checkpoint.as_ref().unwrap();
    assert_eq!(ck.path, Path::new("a/b.ckpt"));
    assert_eq!((ck.every_steps, ck.resume), (5, false));
    assert_eq!(
        CompressionConfig::from_toml_str(&c.to_toml_string().unwrap()).unwrap(),
        c
    );
    assert_eq!(
        invalid_field(
            TensionConfig::from_toml_str,
            "[run.checkpoint]\npath = \"x\"\nevery_steps = 0\n"
        ),
        "run.checkpoint.every_steps"
    );
    assert!(matches!(
        FlexureConfig::from_toml_str("[run.checkpoint]\npath = \"x\"\nevery = 3\n"),
        Err(ProtocolError::Toml { .. })
    ));
    // files without the table still load, with no checkpointing
    assert_eq!(
        FlexureConfig::from_toml_str("[run]\nthreads = 2\n")
            .unwrap()
            .run
            .checkpoint,
        None
    );
}
