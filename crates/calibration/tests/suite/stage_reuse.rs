//! Exact trajectory reuse in the calibration's runs (issue 27, point 2): a root finder's
//! sequence of compression runs along a (c, φ) family and tension runs in σ_t, served by the
//! stage stores, give bitwise the outcomes of the runs from scratch (record, cracks, final
//! particles and network, reference positions), and reuse some of their loading steps; the
//! trimmed quick pipeline gives the same summary with and without reuse.

use crate::common::quick_prism;
use mesodem_calibration::testing::{trimmed_quick, without_timings};
use mesodem_calibration::{
    MixturePreset, NoProgress, ReuseSettings, RigConfigs, RunOutcome, SpecimenScale, StageStores,
    Strengths, run_mixture, run_protocol, run_protocol_reusing,
};
use mesodem_protocols::Protocol;

/// The outcome without its wall time (which differs from run to run), as bytes.
fn bits(o: &RunOutcome) -> Vec<u8> {
    let mut o = o.clone();
    o.record.wall_seconds = 0.0;
    o.record.particle_steps_per_second = 0.0;
    postcard::to_stdvec(&o).unwrap()
}

#[test]
fn served_runs_are_the_runs_from_scratch_and_reuse_steps() {
    let prism = &quick_prism(3).specimen;
    let mut settings = RigConfigs::paper(SpecimenScale::Quick, 0.1, 0.0);
    // stop soon after the peak: the test's budget
    settings.compression.post_peak_fraction = 0.9;
    let stores = StageStores::new(ReuseSettings {
        every_steps: 500,
        trajectories: 2,
    })
    .unwrap()
    .unwrap();
    let at = |t: f64, c: f64, phi: f64| Strengths {
        tensile_strength: t,
        cohesion: c,
        friction_angle: phi,
    };
    // a bisection-like walk along a (c, φ) family, then σ_t neighbours in tension
    let runs = [
        (Protocol::Compression, at(8e6, 80e6, 0.5)),
        (Protocol::Compression, at(8e6, 70e6, 0.45)),
        (Protocol::Compression, at(8e6, 75e6, 0.475)),
        (Protocol::Tension, at(8e6, 80e6, 0.5)),
        (Protocol::Tension, at(7e6, 80e6, 0.5)),
    ];
    for (protocol, s) in runs {
        let plain = run_protocol(protocol, prism, &s, &settings).unwrap();
        let served = run_protocol_reusing(protocol, prism, &s, &settings, &stores).unwrap();
        assert!(bits(&served) == bits(&plain), "{protocol:?} at {s:?}");
    }
    let r = stores.stages();
    eprintln!("{r:?}");
    for (what, t) in [("compression", r.compression), ("tension", r.tension)] {
        eprintln!(
            "{what}: {} runs, {} of {} loading steps reused ({:.0} %)",
            t.runs,
            t.reused_steps,
            t.loading_steps,
            100.0 * t.fraction_saved()
        );
        assert!(t.reused_steps > 0, "{what}");
    }
    assert_eq!((r.compression.runs, r.tension.runs), (3, 2));
}

/// The pipeline with and without trajectory reuse: the same summary bit for bit (its reuse
/// counts aside), and the stages did reuse steps.
#[test]
fn the_pipeline_is_the_same_with_and_without_reuse() {
    let preset = MixturePreset::m20l30();
    let mut on = trimmed_quick(11, 2, 2);
    on.trajectory_reuse = ReuseSettings::default();
    let mut off = on.clone();
    off.trajectory_reuse.every_steps = 0;
    let t = std::time::Instant::now();
    let a = run_mixture(&preset, &on, &NoProgress).unwrap().summary;
    let b = run_mixture(&preset, &off, &NoProgress).unwrap().summary;
    let r = a.trajectory_reuse;
    eprintln!("{:.0} s: {r:?}", t.elapsed().as_secs_f64());
    assert_eq!(without_timings(&a), without_timings(&b));
    assert_eq!(b.trajectory_reuse.compression.reused_steps, 0);
    assert!(r.flexure.reused_steps > 0 && r.compression.reused_steps > 0);
}
