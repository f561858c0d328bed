//! A calibration stage on decomposed runs (issue 30, point 5, `--ranks-per-run`): a trimmed
//! quick compression stage (a root finder along a (c, φ) family) gives bitwise the same match
//! on 1 and 2 in-process ranks a run; what decomposed runs cannot do yet (watching, trajectory
//! reuse, the lab tests, a job whose settings say otherwise) is a typed error before any run.

use crate::common::quick_prism;
use mesodem_calibration::testing::trimmed_quick;
use mesodem_calibration::{
    CalibrationError, CompressionMatch, CompressionStageParams, FamilyMember, InProcessRanks,
    MixtureJob, MixturePreset, NoProgress, ReuseSettings, RigConfigs, RunContext, RunKey,
    RunOutcome, RunRanks, RunWatch, RunWatcher, SpecimenScale, StageStores, Strengths,
    match_cohesion,
};
use mesodem_protocols::Protocol;

/// The outcome without its wall time, as bytes.
fn bits(o: &RunOutcome) -> Vec<u8> {
    let mut o = o.clone();
    o.record.wall_seconds = 0.0;
    o.record.particle_steps_per_second = 0.0;
    postcard::to_stdvec(&o).unwrap()
}

/// The match without its runs' wall times, as bytes.
fn match_bits(m: &CompressionMatch) -> Vec<u8> {
    let mut runs = m.runs.clone();
    for r in &mut runs {
        r.wall_seconds = 0.0;
        r.particle_steps_per_second = 0.0;
    }
    let head = (m.chosen, m.parameter, m.bracketed, &m.root, runs);
    let mut b = postcard::to_stdvec(&head).unwrap();
    b.extend(bits(&m.best));
    b
}

/// The quick rig, stopped soon after the peak (the test's budget).
fn settings() -> RigConfigs {
    let mut s = RigConfigs::paper(SpecimenScale::Quick, 0.1, 0.0);
    s.compression.post_peak_fraction = 0.9;
    s
}

/// Three members of a (c, φ) family about the quick prism's strength.
fn family() -> Vec<FamilyMember> {
    [(60e6, 0.40), (80e6, 0.47), (100e6, 0.55)]
        .into_iter()
        .map(|(cohesion, friction_angle)| FamilyMember {
            cohesion,
            friction_angle,
            alpha: 0.0,
            dp_cohesion: cohesion,
            objective: 0.0,
        })
        .collect()
}

#[test]
fn a_compression_stage_is_bitwise_equal_on_one_and_two_in_process_ranks_a_run() {
    let prism = &quick_prism(3).specimen;
    let settings = settings();
    let params = CompressionStageParams {
        max_iterations: 1,
        ..CompressionStageParams::default()
    };
    let stage = |ranks: usize| {
        let t = std::time::Instant::now();
        let ranks = InProcessRanks::new(ranks).unwrap();
        let ctx = RunContext {
            ranks: Some(&ranks),
            ..RunContext::new(&settings, &NoProgress)
        };
        let m = match_cohesion(prism, &family(), 8e6, 100e6, &params, &ctx, "c", None).unwrap();
        eprintln!(
            "{} rank(s) a run: {} runs, c {:.4e} Pa, peak {:.6e} Pa, {:.1} s",
            ranks.ranks_per_run(),
            m.runs.len(),
            m.chosen.cohesion,
            m.best.record.peak_stress,
            t.elapsed().as_secs_f64()
        );
        m
    };
    let one = stage(1);
    let two = stage(2);
    assert!(one.runs.len() >= 2);
    assert!(match_bits(&one) == match_bits(&two));
}

/// A watcher that is never asked to watch (the runs are refused before).
struct NoWatch;

impl RunWatcher for NoWatch {
    fn watch(&self, _: &RunKey) -> Box<dyn RunWatch + '_> {
        unreachable!("a decomposed run is refused before it is watched")
    }
    fn forget(&self, _: &RunKey) {}
}

#[test]
fn what_decomposed_runs_cannot_do_yet_is_refused_before_any_run() {
    let prism = &quick_prism(3).specimen;
    let settings = settings();
    let ranks = InProcessRanks::new(2).unwrap();
    let s = Strengths {
        tensile_strength: 8e6,
        cohesion: 80e6,
        friction_angle: 0.47,
    };
    let stores = StageStores::new(ReuseSettings::default()).unwrap().unwrap();
    let decomposed = RunContext {
        ranks: Some(&ranks),
        ..RunContext::new(&settings, &NoProgress)
    };
    let refused = |r: mesodem_calibration::Result<RunOutcome>| {
        matches!(r, Err(CalibrationError::NotDecomposable { .. }))
    };
    let watched = RunContext {
        watcher: Some(&NoWatch),
        ..decomposed
    };
    assert!(refused(watched.run(Protocol::Tension, prism, &s)));
    let reused = RunContext {
        reuse: Some(&stores),
        ..decomposed
    };
    assert!(refused(reused.run(Protocol::Tension, prism, &s)));
    // 0 ranks a run
    assert!(matches!(
        InProcessRanks::new(0),
        Err(CalibrationError::Invalid(_))
    ));
    // a pipeline: its settings and its ranks must agree, no lab tests (the pinned beam is
    // decomposed: protocols' `a_pinned_beam_on_frictionless_supports_is_the_plain_run_…`)
    let preset = MixturePreset::m20l30();
    let plain = trimmed_quick(1, 1, 1);
    let mut on = plain.clone();
    on.decomposed = true;
    let mut lab = on.clone();
    lab.lab_tests = true;
    let job = |config, ranks| MixtureJob {
        ranks,
        ..MixtureJob::new(&preset, config, &NoProgress)
    };
    for (config, ranks) in [
        (&plain, Some(&ranks as &dyn RunRanks)),
        (&on, None),
        (&lab, Some(&ranks)),
    ] {
        let e = job(config, ranks).prepare().unwrap_err();
        assert!(matches!(e, CalibrationError::NotDecomposable { .. }), "{e}");
    }
    let e = MixtureJob {
        watcher: Some(&NoWatch),
        ..job(&on, Some(&ranks))
    }
    .prepare()
    .unwrap_err();
    assert!(matches!(e, CalibrationError::NotDecomposable { .. }), "{e}");
}
