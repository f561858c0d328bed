//! The multi-fidelity pipeline (`PipelineConfig::coarse`) on quick specimens, with the coarse
//! scale equal to the fine one: each fine stage's first run is then the coarse answer's run on
//! the same specimen, bit for bit, so a coarse stage that met its tolerance settles its fine
//! stage in exactly one run. Resumed from its ledger (the coarse pipeline in the sub-ledger
//! `coarse/`), the pipeline gives the same summary without running anything.
//!
//! The same ledger carried without its specimen entries (as `docs/` keeps Paper-scale
//! ledgers: manifest, stage and run entries, `specimens.json`): the specimens are regenerated
//! from their seeds, match their recorded fingerprints, and the summary is the same with no
//! run made again; a fingerprint that does not match is refused by name. With `lab_tests` the
//! fine pipeline also splits the prism's largest disk at the calibrated strengths.

use std::path::{Path, PathBuf};
use std::time::SystemTime;

use mesodem_calibration::testing::{trimmed_quick, without_timings};
use mesodem_calibration::{MixturePreset, NoProgress, PipelineConfig, SpecimenScale};
use mesodem_runner::{
    LedgerError, LedgerFolder, ResumeMode, RunnerError, SPECIMEN_RECORD, run_mixtures_in,
};

fn config() -> PipelineConfig {
    let mut c = trimmed_quick(11, 3, 2);
    c.coarse = Some(SpecimenScale::Quick);
    c.lab_tests = true;
    c
}

#[test]
fn fine_stages_start_at_the_coarse_answer_and_the_ledger_resumes_without_its_specimens() {
    let preset = MixturePreset::m20l30();
    let dir = std::env::temp_dir().join(format!("mesodem-mf-{}", std::process::id()));
    let run = |mode| {
        let presets = std::slice::from_ref(&preset);
        let folder = LedgerFolder::open(&dir, presets, &config(), mode)?;
        run_mixtures_in(presets, &config(), &NoProgress, &folder, &[])
    };
    let t = std::time::Instant::now();
    let r = run(ResumeMode::Fresh).unwrap();
    let s = &r[0].summary;
    let c = s.coarse.as_deref().expect("the coarse summary is kept");
    eprintln!(
        "multi-fidelity quick/quick {:.1} s: coarse σt {:.3} MPa ({} runs, {:?}), c {:.1} MPa ({} runs); fine {} / {} runs",
        t.elapsed().as_secs_f64(),
        c.calibrated.tensile_strength / 1e6,
        c.flexure_runs.len(),
        c.flexure_root.stop,
        c.calibrated.cohesion / 1e6,
        c.compression_runs.len(),
        s.flexure_runs.len(),
        s.compression_runs.len()
    );
    assert_eq!(c.scale, SpecimenScale::Quick);
    assert!(c.coarse.is_none());
    // flexure: the first fine run is at the coarse σt and gives the coarse response bitwise
    let first = &s.flexure_root.evaluations[0];
    assert_eq!(
        first.parameter.to_bits(),
        c.flexure_root.parameter.to_bits()
    );
    assert_eq!(first.response.to_bits(), c.flexure_root.response.to_bits());
    if c.flexure_root.within_tolerance() {
        assert_eq!(s.flexure_runs.len(), 1, "{:?}", s.flexure_root);
        assert_eq!(
            s.calibrated.tensile_strength.to_bits(),
            c.calibrated.tensile_strength.to_bits()
        );
    }
    // compression: the first fine run is the coarse choice's run
    let fine_first = &s.compression_runs[0];
    assert_eq!(
        fine_first.strengths.cohesion.to_bits(),
        c.calibrated.cohesion.to_bits()
    );
    if s.calibrated.tensile_strength.to_bits() == c.calibrated.tensile_strength.to_bits() {
        assert_eq!(
            fine_first.peak_stress.to_bits(),
            c.compression.peak_stress.to_bits()
        );
        let coarse_settled = c
            .compression_root
            .as_ref()
            .is_some_and(|r| r.within_tolerance_or_noise())
            || !c.compression_bracketed;
        if coarse_settled {
            assert_eq!(s.compression_runs.len(), 1, "{:?}", s.compression_runs);
            assert_eq!(
                s.calibrated.cohesion.to_bits(),
                c.calibrated.cohesion.to_bits()
            );
            assert_eq!(s.compression_bracketed, c.compression_bracketed);
        }
    }
    // the report names both scales' runs per stage
    assert_eq!(s.runs_per_stage()[1], s.compression_runs.len());
    // the lab tests: a splitting run at the calibrated strengths, in the fine pipeline only
    let split = s
        .splitting
        .as_ref()
        .expect("--lab-tests runs the Brazilian test");
    assert!(c.splitting.is_none());
    assert_eq!(split.protocol, mesodem_protocols::Protocol::Brazilian);
    assert!(split.peak_stress.is_finite() && split.peak_stress > 0.0);
    assert_eq!(
        split.strengths.tensile_strength.to_bits(),
        s.calibrated.tensile_strength.to_bits()
    );
    eprintln!(
        "splitting {:.2} MPa, direct tension {:.2} MPa",
        split.peak_stress / 1e6,
        s.tension.peak_stress / 1e6
    );
    // and the confined series, one biaxial run per confining stress, σ1 rising with σ3
    assert!(c.confined.is_empty());
    let sigma: Vec<[f64; 2]> = s
        .confined
        .iter()
        .map(|r| {
            let c = r.confined.expect("a biaxial record holds its confinement");
            c.strength_point.expect("every confined run has a peak")
        })
        .collect();
    assert_eq!(
        s.confined
            .iter()
            .map(|r| r.confined.unwrap().confining_stress)
            .collect::<Vec<_>>(),
        mesodem_calibration::LAB_CONFINING_STRESSES.to_vec()
    );
    eprintln!("confined (σ3, σ1) at the peaks: {sigma:?}");
    assert!(sigma.iter().all(|p| p[1].is_finite() && p[1] > p[0]));
    // resumed: everything from the ledger, the same summary
    let t = std::time::Instant::now();
    let again = run(ResumeMode::Continue).unwrap();
    let resumed = t.elapsed().as_secs_f64();
    assert!(dir.join("resume/m0_M20L30/coarse/runs").is_dir());
    assert_eq!(without_timings(&again[0].summary), without_timings(s));
    eprintln!("resumed in {resumed:.2} s");

    // carried without the specimen entries: regenerated, checked, nothing re-run
    let mixture = dir.join("resume/m0_M20L30");
    let runs_before = run_entries(&mixture);
    let specimen_entries = ["beam.entry", "prism.entry", "deformed.entry"];
    for sub in [mixture.clone(), mixture.join("coarse")] {
        for f in specimen_entries {
            std::fs::remove_file(sub.join(f)).unwrap();
        }
        assert!(sub.join(SPECIMEN_RECORD).is_file());
    }
    let carried = run(ResumeMode::Continue).unwrap();
    assert_eq!(without_timings(&carried[0].summary), without_timings(s));
    assert_eq!(run_entries(&mixture), runs_before, "no run was made again");

    // a regenerated specimen that is not the recorded one is refused, by name
    let record = mixture.join(SPECIMEN_RECORD);
    let text = std::fs::read_to_string(&record).unwrap();
    let mut map: std::collections::BTreeMap<String, String> = serde_json::from_str(&text).unwrap();
    let recorded = map["prism"].clone();
    map.insert("prism".into(), "0123456789abcdef".into());
    std::fs::write(&record, serde_json::to_string(&map).unwrap()).unwrap();
    std::fs::remove_file(mixture.join("prism.entry")).unwrap();
    let err = run(ResumeMode::Continue).unwrap_err();
    match &err {
        RunnerError::Ledger(LedgerError::SpecimenMismatch {
            specimen,
            recorded: r,
            now,
            ..
        }) => {
            assert_eq!(specimen, "prism");
            assert_eq!(r, "0123456789abcdef");
            assert_eq!(*now, recorded);
        }
        other => panic!("expected a specimen mismatch, got {other}"),
    }
    assert!(err.to_string().contains("prism"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// Every run entry of a mixture folder and its sub-folders with its modification time.
fn run_entries(dir: &Path) -> Vec<(PathBuf, SystemTime)> {
    let mut out = Vec::new();
    for sub in [dir.join("runs"), dir.join("coarse/runs")] {
        for e in std::fs::read_dir(sub).unwrap() {
            let p = e.unwrap().path();
            let t = std::fs::metadata(&p).unwrap().modified().unwrap();
            out.push((p, t));
        }
    }
    out.sort();
    out
}
