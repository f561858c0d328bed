//! A real kill, four times: the quick pipeline (one mixture) runs in a child process (this
//! test binary re-executed, see [`child_pipeline`]) writing its ledger, and is killed
//! with SIGKILL at four points — inside the beam's genesis, between the deformability and the
//! flexure stage, inside a flexure run (after at least one root-finder evaluation has
//! finished), inside a compression run — and resumed each time with
//! [`ResumeMode::Continue`]. The last child finishes and writes the output folder. Its
//! `summary.json` must equal, bit for bit apart from wall times, that of an uninterrupted
//! pipeline run in this process without any ledger; no checkpoint file may be left.

use std::path::Path;
use std::process::Child;
use std::time::{Duration, Instant};

use mesodem_calibration::testing::trimmed_quick;
use mesodem_calibration::{MixturePreset, NoProgress, PipelineConfig, SpecimenScale, run_mixture};
use mesodem_core::child_test::ChildTest;
use mesodem_outputs::{RunMeta, write_outputs};
use mesodem_runner::{
    CheckpointCadence, LedgerFolder, RESUME_DIR, ResumeMode, checkpoint_files, run_mixtures_in,
};
use serde_json::Value;

/// Set in the child: the output folder.
const DIR: &str = "MESODEM_RESUME_TEST_DIR";
/// Set in the child to continue rather than start afresh.
const CONTINUE: &str = "MESODEM_RESUME_TEST_CONTINUE";

/// The quick pipeline, trimmed so that the test fits its budget: three pairs, the root
/// finders with fewer iterations. Every stage and every kind of run is still there.
fn config() -> PipelineConfig {
    trimmed_quick(11, 3, 2)
}

/// Quick runs take 10⁴–10⁵ steps: checkpoints by steps, so that every run has some.
const CADENCE: CheckpointCadence = CheckpointCadence {
    every_steps: 2_000,
    every_seconds: None,
};

fn meta() -> RunMeta {
    RunMeta {
        command: "kill_and_resume".into(),
        threads: 1,
        ranks: 1,
        wall_seconds: 0.0,
        version: env!("CARGO_PKG_VERSION").into(),
        notes: Vec::new(),
    }
}

/// The child test, [`child_pipeline`].
const CHILD: ChildTest = ChildTest::new(module_path!(), "child_pipeline", DIR);

/// The child's job (a no-op without its environment): the resumable pipeline in `$DIR`,
/// then the output folder.
#[test]
#[ignore = "helper: the kill test runs it in a child process"]
fn child_pipeline() {
    let Some(dir) = CHILD.dir() else {
        return;
    };
    let mode = if std::env::var_os(CONTINUE).is_some() {
        ResumeMode::Continue
    } else {
        ResumeMode::Fresh
    };
    let presets = [MixturePreset::m20l30()];
    let folder = LedgerFolder::open(&dir, &presets, &config(), mode)
        .unwrap()
        .with_cadence(CADENCE);
    let r = run_mixtures_in(&presets, &config(), &NoProgress, &folder, &[]).unwrap();
    write_outputs(&dir, &r, &meta()).unwrap();
}

fn spawn(dir: &Path, resume: bool) -> Child {
    let mut cmd = CHILD.command(dir);
    cmd.env("RAYON_NUM_THREADS", "1");
    if resume {
        cmd.env(CONTINUE, "1");
    }
    cmd.spawn().unwrap()
}

/// Files of the mixture's ledger folder (`resume/m0_*`), recursively, as relative names.
fn ledger_files(dir: &Path) -> Vec<String> {
    fn walk(root: &Path, d: &Path, out: &mut Vec<String>) {
        if let Ok(rd) = std::fs::read_dir(d) {
            for e in rd.flatten() {
                let p = e.path();
                if p.is_dir() {
                    walk(root, &p, out);
                } else {
                    out.push(p.strip_prefix(root).unwrap().display().to_string());
                }
            }
        }
    }
    let mut out = Vec::new();
    walk(&dir.join(RESUME_DIR), &dir.join(RESUME_DIR), &mut out);
    out
}

/// Runs a child until `point` holds for the ledger, then SIGKILLs it; returns the ledger
/// files at the kill. Panics if the child ends first.
fn kill_when(
    dir: &Path,
    resume: bool,
    name: &str,
    point: impl Fn(&[String]) -> bool,
) -> Vec<String> {
    let mut child = spawn(dir, resume);
    let t = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("{name}: the child ended ({status}) before the kill point");
        }
        let files = ledger_files(dir);
        if point(&files) {
            child.kill().unwrap(); // SIGKILL on Unix
            child.wait().unwrap();
            eprintln!(
                "killed {name} after {:.1} s: {} ledger files",
                t.elapsed().as_secs_f64(),
                files.len()
            );
            return ledger_files(dir);
        }
        assert!(
            t.elapsed() < Duration::from_secs(600),
            "{name}: no kill point"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
}

fn has(files: &[String], pred: impl Fn(&str) -> bool) -> bool {
    files.iter().any(|f| pred(f))
}

/// A `protocol` run is in progress: its checkpoint is there and its entry is not. (A finished
/// run writes its entry before it removes its checkpoint, so "a checkpoint exists" alone is
/// also true for a moment after a run has ended.)
fn in_progress(files: &[String], protocol: &str) -> bool {
    files.iter().any(|f| {
        f.contains(&format!("{protocol}-"))
            && f.ends_with(".ckpt")
            && !files.contains(&f.replace(".ckpt", ".entry"))
    })
}

/// The summary without what depends on the clock.
fn without_wall_times(v: &mut Value) {
    match v {
        Value::Object(m) => {
            for key in [
                "wall_seconds",
                "particle_steps_per_second",
                "genesis_seconds",
                "stage_times",
                "seconds",
                // which runs each process made and reused, not a result
                "trajectory_reuse",
                // which runs this process read back from the ledger
                "from_ledger",
            ] {
                m.remove(key);
            }
            m.values_mut().for_each(without_wall_times);
        }
        Value::Array(a) => a.iter_mut().for_each(without_wall_times),
        _ => {}
    }
}

fn mixtures(summary: &Path) -> Value {
    let text = std::fs::read_to_string(summary).unwrap();
    let mut v: Value = serde_json::from_str(&text).unwrap();
    let mut m = v["mixtures"].take();
    without_wall_times(&mut m);
    m
}

#[test]
fn a_pipeline_killed_four_times_ends_with_the_uninterrupted_summary() {
    let base = std::env::temp_dir().join(format!("mesodem-kill-resume-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let (reference, killed) = (base.join("reference"), base.join("killed"));

    // 1. genesis: stage (a) is in the ledger, the beam not yet
    let at = kill_when(&killed, false, "inside genesis", |f| {
        has(f, |n| n.ends_with("indentation.entry"))
    });
    assert!(!has(&at, |n| n.ends_with("prism.entry")), "{at:?}");
    // 2. between stages: the deformed specimens are in, no flexure run has finished
    let at = kill_when(&killed, true, "between stages", |f| {
        has(f, |n| n.ends_with("deformed.entry"))
    });
    assert!(
        !has(&at, |n| n.contains("flexure-") && n.ends_with(".entry")),
        "{at:?}"
    );
    // 3. inside a flexure run, after the root finder's first evaluation
    // (a run that ends in the few microseconds between the look and the kill makes it a kill
    // between runs, also resumable: then the next run is tried, up to three times)
    let mut inside = false;
    for _ in 0..3 {
        let at = kill_when(&killed, true, "inside a flexure run", |f| {
            has(f, |n| n.contains("flexure-") && n.ends_with(".entry")) && in_progress(f, "flexure")
        });
        inside = in_progress(&at, "flexure");
        if inside {
            break;
        }
    }
    assert!(inside, "no kill landed inside a flexure run");
    // 4. inside compression
    let mut inside = false;
    for _ in 0..3 {
        let at = kill_when(&killed, true, "inside compression", |f| {
            in_progress(f, "compression")
        });
        inside = in_progress(&at, "compression");
        if inside {
            break;
        }
    }
    assert!(inside, "no kill landed inside a compression run");
    // the last resume finishes
    let status = spawn(&killed, true).wait().unwrap();
    assert!(status.success(), "the final resume failed: {status}");

    // the uninterrupted pipeline, no ledger at all, in this process
    let t = Instant::now();
    let r = run_mixture(&MixturePreset::m20l30(), &config(), &NoProgress).unwrap();
    eprintln!("uninterrupted pipeline: {:.1} s", t.elapsed().as_secs_f64());
    write_outputs(&reference, &[r], &meta()).unwrap();

    let (a, b) = (
        mixtures(&reference.join("summary.json")),
        mixtures(&killed.join("summary.json")),
    );
    assert!(
        a == b,
        "the resumed summary differs from the uninterrupted one"
    );
    assert!(
        checkpoint_files(&killed).is_empty(),
        "{:?}",
        checkpoint_files(&killed)
    );
    std::fs::remove_dir_all(&base).unwrap();
}

/// One run through the ledger: its entry is written, no checkpoint is left, and asking again
/// gives the same outcome bit for bit from the entry (the protocol is not run again: the
/// record's wall time is the first run's). A damaged entry is a typed error.
#[test]
fn a_finished_run_leaves_its_entry_and_no_checkpoint() {
    use mesodem_calibration::{RigConfigs, RunContext, Strengths, prism_specimen};
    use mesodem_protocols::Protocol;
    use mesodem_runner::{LedgerError, MixtureLedger, RunnerError};
    let dir = std::env::temp_dir().join(format!("mesodem-ledger-run-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let preset = MixturePreset::m20l30();
    let c = config();
    let folder =
        LedgerFolder::open(&dir, std::slice::from_ref(&preset), &c, ResumeMode::Fresh).unwrap();
    let ledger = folder.mixture(0, &preset).unwrap();
    let prism = prism_specimen(&preset, SpecimenScale::Quick, 3).unwrap();
    let settings = RigConfigs::paper(SpecimenScale::Quick, 0.1, 0.0);
    let s = Strengths {
        tensile_strength: 8e6,
        cohesion: 150e6,
        friction_angle: 0.3,
    };
    let ctx = RunContext {
        store: Some(&ledger),
        ..RunContext::new(&settings, &NoProgress)
    };
    let first = ctx.run(Protocol::Tension, &prism.specimen, &s).unwrap();
    assert!(
        checkpoint_files(&dir).is_empty(),
        "{:?}",
        checkpoint_files(&dir)
    );
    let entry = ledger.path().join("runs").join(format!(
        "{}.entry",
        MixtureLedger::run_stem(Protocol::Tension, &s)
    ));
    assert!(entry.is_file());
    let again = ctx.run(Protocol::Tension, &prism.specimen, &s).unwrap();
    let bits = |o: &mesodem_calibration::RunOutcome| {
        serde_json::to_string(&o.record).unwrap()
            + &serde_json::to_string(&o.particles_final).unwrap()
            + &serde_json::to_string(&o.cracks).unwrap()
    };
    assert_eq!(bits(&first), bits(&again));
    // a flipped byte in the entry
    let mut bytes = std::fs::read(&entry).unwrap();
    let k = bytes.len() / 2;
    bytes[k] ^= 0x40;
    std::fs::write(&entry, &bytes).unwrap();
    // the ledger's refusal comes through the science as a store error, taken back out
    let e = RunnerError::from(ctx.run(Protocol::Tension, &prism.specimen, &s).unwrap_err());
    assert!(
        matches!(e, RunnerError::Ledger(LedgerError::Corrupt { .. })),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
