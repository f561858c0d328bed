//! A real kill: a compression run in a child process (this test binary re-executed, see
//! [`child_process`]) writes checkpoints, is killed with SIGKILL after its first checkpoint,
//! and is run again with `resume = true`; its curve and measurements are bitwise those of an
//! uninterrupted run made in this process. (That the second child really continued from the
//! checkpoint follows from `checkpoint.rs`: with `resume` an existing file is always loaded,
//! and a corrupt one is an error.)

use std::path::Path;
use std::time::{Duration, Instant};

use crate::common::*;
use mesodem_contact::{FlatJointedMaterial, LinearLaw, MaterialContact};
use mesodem_core::child_test::ChildTest;
use mesodem_packing::Specimen;
use mesodem_protocols::*;

/// Set in the child: the folder for the checkpoint and the result.
const DIR: &str = "MESODEM_KILL_TEST_DIR";
/// Set in the child: the checkpoint period (steps).
const EVERY: &str = "MESODEM_KILL_TEST_EVERY";
/// Set in the child to resume.
const RESUME: &str = "MESODEM_KILL_TEST_RESUME";

fn setup() -> (
    FlatJointedMaterial,
    Specimen<MaterialContact>,
    CompressionConfig,
) {
    let law = material(table(E_STAR, KAPPA), 15e6, 150e6, 0.35);
    let sp = jittered(&law, 12, 24, 1e-4, false, 17);
    (law, sp, fast_compression(400_000))
}

/// The result as bytes, without the settings that do not change it.
fn result_bits(r: &CompressionResult) -> Vec<u8> {
    let mut r = r.clone();
    r.config.run.checkpoint = None;
    postcard::to_stdvec(&r).unwrap()
}

/// The child test, [`child_process`].
const CHILD: ChildTest = ChildTest::new(module_path!(), "child_process", DIR);

/// The child's job (run by the kill test in a child process, a no-op without its environment):
/// the compression run with checkpoints, its result written to `<dir>/result.bin`.
#[test]
#[ignore = "helper: the kill test runs it in a child process"]
fn child_process() {
    let Some(dir) = CHILD.dir() else {
        return;
    };
    let every: u64 = std::env::var(EVERY).unwrap().parse().unwrap();
    let (law, sp, mut cfg) = setup();
    cfg.run.checkpoint = Some(CheckpointConfig {
        path: dir.join("run.ckpt"),
        every_steps: every,
        resume: std::env::var(RESUME).is_ok(),
        every_seconds: None,
    });
    let r = run_compression(&sp, law, law.linear, &cfg).unwrap();
    mesodem_core::write_atomic(&dir.join("result.bin"), &result_bits(&r)).unwrap();
}

fn spawn(dir: &Path, every: u64, resume: bool) -> std::process::Child {
    let mut c = CHILD.command(dir);
    c.arg("--nocapture").env(EVERY, every.to_string());
    if resume {
        c.env(RESUME, "1");
    }
    c.spawn().unwrap()
}

#[test]
fn a_killed_and_resumed_run_gives_the_uninterrupted_result_bitwise() {
    let (law, sp, cfg) = setup();
    let t0 = Instant::now();
    let plain = run_compression(&sp, law, law.linear, &cfg).unwrap();
    let (steps, wall) = (plain.measurements.steps, t0.elapsed());
    eprintln!(
        "uninterrupted: {steps} steps, stop {:?}, {} cracks, {:.2} s",
        plain.measurements.stop,
        plain.measurements.cracks.len(),
        wall.as_secs_f64()
    );
    assert!(plain.measurements.finished() && !plain.measurements.cracks.is_empty());

    let dir = std::env::temp_dir().join(format!("mesodem-kill-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let ckpt = dir.join("run.ckpt");
    let every = steps / 10;

    // first child: kill it (SIGKILL) once a checkpoint exists, between two checkpoints
    let mut child = spawn(&dir, every, false);
    let deadline = Instant::now() + Duration::from_secs(120);
    while !ckpt.exists() {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the child ended ({status}) before writing a checkpoint");
        }
        assert!(Instant::now() < deadline, "no checkpoint after 120 s");
        std::thread::sleep(Duration::from_millis(5));
    }
    std::thread::sleep(wall / 20);
    assert!(
        child.try_wait().unwrap().is_none(),
        "the child finished before it could be killed"
    );
    child.kill().unwrap();
    let status = child.wait().unwrap();
    assert!(!status.success(), "the child was killed: {status:?}");
    assert!(!dir.join("result.bin").exists());
    let ck = CompressionCheckpoint::<FlatJointedMaterial, LinearLaw>::read(&ckpt).unwrap();
    let at = ck.progress.as_ref().unwrap().steps;
    eprintln!("killed after the checkpoint at step {at} of {steps}");
    assert!(at > 0 && at.is_multiple_of(every) && at < steps);

    // second child: resume from the last checkpoint and finish
    let status = spawn(&dir, every, true).wait().unwrap();
    assert!(status.success(), "the resumed child failed: {status:?}");
    let resumed = std::fs::read(dir.join("result.bin")).unwrap();
    let expected = result_bits(&plain);
    assert!(
        resumed == expected,
        "the resumed result differs from the uninterrupted one ({} vs {} bytes)",
        resumed.len(),
        expected.len()
    );
    let back: CompressionResult = postcard::from_bytes(&resumed).unwrap();
    assert_eq!(back.curve.len(), plain.curve.len());
    assert!(
        back.curve
            .iter()
            .zip(&plain.curve)
            .all(|(a, b)| a.stress.to_bits() == b.stress.to_bits()
                && a.strain.to_bits() == b.strain.to_bits())
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
