//! Exact trajectory reuse (issue 27, point 2): a tension run B served by a store holding run
//! A's trajectory restarts after step 0 and gives bitwise the result of B from scratch, for a
//! weaker and a stronger neighbour in tension (σ_t) and along a (c, φ) family; a B far from A
//! restarts at step 0 and still matches; recording changes no result, for 1 and 2 threads.

use crate::common::*;
use mesodem_contact::FlatJointedMaterial;
use mesodem_protocols::*;
use serde::Serialize;

fn bits<T: Serialize + ?Sized>(x: &T) -> Vec<u8> {
    postcard::to_stdvec(x).unwrap()
}

/// σ_t = 15 MPa, and a cohesion close enough for shear breaks to matter.
fn law(sigma_t: f64, cohesion: f64, phi: f64) -> FlatJointedMaterial {
    material(table(E_STAR, KAPPA), sigma_t, cohesion, phi)
}

fn config(threads: usize) -> TensionConfig {
    TensionConfig {
        run: RunConfig {
            sample_every: 50,
            max_steps: 200_000,
            threads,
            ..RunConfig::default()
        },
        ..TensionConfig::default()
    }
}

/// Runs A into a fresh store, then B from scratch and B through the store; asserts B's two
/// results are bitwise equal and returns (restart step, loading steps) of B.
fn reuse(a: FlatJointedMaterial, b: FlatJointedMaterial) -> RunReuse {
    let sp = jittered(&a, 8, 16, 1e-4, false, 4);
    let cfg = config(1);
    let mut store = TrajectoryStore::new(200, 4).unwrap();
    let ra = run_tension_reusing(&sp, a, &cfg, &mut store, &mut []).unwrap();
    assert!(ra.measurements.finished() && !ra.measurements.cracks.is_empty());
    assert_eq!(store.last_run().unwrap().restart_step, 0);
    let plain = run_tension(&sp, b, &cfg).unwrap();
    let served = run_tension_reusing(&sp, b, &cfg, &mut store, &mut []).unwrap();
    served_as_plain("", &store, &served, &plain)
}

/// The store's last run (B's), after asserting that B through the store (`served`) is
/// bitwise B from scratch (`plain`); prints its restart step after `what`.
fn served_as_plain<T: Serialize>(
    what: &str,
    store: &TrajectoryStore,
    served: &T,
    plain: &T,
) -> RunReuse {
    assert!(bits(served) == bits(plain), "B through the store differs");
    let r = store.last_run().unwrap();
    eprintln!(
        "{what}restart after {} of {} loading steps ({:.0} %)",
        r.restart_step,
        r.loading_steps,
        100.0 * r.restart_step as f64 / r.loading_steps as f64
    );
    r
}

/// One test per neighbour B = (σt, c, φ) of A = (15 MPa, 40 MPa, 0.35 rad): B through a store
/// that holds A gives B from scratch bitwise and restarts late (after its first loading step).
macro_rules! restarts_late {
    ($($name:ident: $sigma_t:expr, $cohesion:expr, $phi:expr;)+) => {$(
        #[test]
        fn $name() {
            let r = reuse(law(15e6, 40e6, 0.35), law($sigma_t, $cohesion, $phi));
            assert!(r.restart_step > 0);
        }
    )+};
}

restarts_late! {
    weaker_in_tension_restarts_late_and_matches: 14e6, 40e6, 0.35;
    stronger_in_tension_restarts_late_and_matches: 16e6, 40e6, 0.35;
    weaker_in_shear_along_c_phi_restarts_late_and_matches: 15e6, 37e6, 0.30;
    stronger_in_shear_along_c_phi_restarts_late_and_matches: 15e6, 43e6, 0.40;
}

#[test]
fn a_far_neighbour_restarts_at_the_start_and_matches() {
    let r = reuse(law(15e6, 40e6, 0.35), law(0.0, 40e6, 0.35));
    assert_eq!(r.restart_step, 0);
}

/// Recording changes nothing, a chain of runs reuses the store's own recorded runs, and the
/// results do not depend on the thread count.
#[test]
fn recording_changes_no_result_and_threads_do_not_matter() {
    let a = law(15e6, 40e6, 0.35);
    let sp = jittered(&a, 8, 16, 1e-4, false, 4);
    let mut store = TrajectoryStore::new(200, 2).unwrap();
    let plain = run_tension(&sp, a, &config(1)).unwrap();
    let recorded = run_tension_reusing(&sp, a, &config(2), &mut store, &mut []).unwrap();
    let mut r2 = recorded.clone();
    r2.config.run.threads = 1;
    assert!(bits(&r2) == bits(&plain));
    // a bisection-like chain: each run is served by the ones before it
    for s in [14e6, 14.5e6, 14.2e6] {
        let b = law(s, 40e6, 0.35);
        let served = run_tension_reusing(&sp, b, &config(2), &mut store, &mut []).unwrap();
        let mut served = served.clone();
        served.config.run.threads = 1;
        assert!(bits(&served) == bits(&run_tension(&sp, b, &config(1)).unwrap()));
    }
    let t = store.totals();
    eprintln!(
        "{} runs, {} of {} loading steps reused ({:.0} %)",
        t.runs,
        t.reused_steps,
        t.loading_steps,
        100.0 * t.fraction_saved()
    );
    assert!(t.reused_steps > 0);
}

/// A run of another family (here another specimen) is a typed error, and so is an empty store.
#[test]
fn another_family_and_empty_stores_are_typed_errors() {
    let a = law(15e6, 40e6, 0.35);
    let sp = jittered(&a, 4, 8, 1e-4, false, 4);
    let other = jittered(&a, 4, 8, 1e-4, false, 5);
    let mut cfg = config(1);
    cfg.run.max_steps = 100;
    cfg.max_strain = None;
    let mut store = TrajectoryStore::new(20, 1).unwrap();
    // capped runs are fine for the store: only the family matters here
    let _ = run_tension_reusing(&sp, a, &cfg, &mut store, &mut []);
    match run_tension_reusing(&other, a, &cfg, &mut store, &mut []) {
        Err(ProtocolError::Reuse(ReuseError::OtherFamily { .. })) => {}
        r => panic!("expected OtherFamily, got {r:?}"),
    }
    assert!(matches!(
        TrajectoryStore::new(0, 1),
        Err(ReuseError::Empty { .. })
    ));
    assert!(matches!(
        TrajectoryStore::new(10, 0),
        Err(ReuseError::Empty { .. })
    ));
}

/// Compression breaks joints in shear as well: runs A, B from scratch and B through the
/// store on a small brittle prism; returns B's reuse after asserting bitwise equality.
fn reuse_in_compression(a: FlatJointedMaterial, b: FlatJointedMaterial) -> RunReuse {
    let sp = jittered(&a, 8, 16, 1e-4, false, 21);
    let cfg = fast_compression(200_000);
    let mut store = TrajectoryStore::new(200, 4).unwrap();
    let ra = run_compression_reusing(&sp, a, a.linear, &cfg, &mut store, &mut []).unwrap();
    let shear = ra.measurements.breaks.shear;
    assert!(
        ra.measurements.finished() && shear > 0,
        "{shear} shear breaks"
    );
    let plain = run_compression(&sp, b, b.linear, &cfg).unwrap();
    let served = run_compression_reusing(&sp, b, b.linear, &cfg, &mut store, &mut []).unwrap();
    let what = format!("compression ({shear} shear breaks in A): ");
    served_as_plain(&what, &store, &served, &plain)
}

#[test]
fn compression_weaker_and_stronger_along_c_phi_restart_late_and_match() {
    let a = law(15e6, 40e6, 0.35);
    let r = reuse_in_compression(a, law(15e6, 37e6, 0.30));
    assert!(r.restart_step > 0);
    let r = reuse_in_compression(a, law(15e6, 43e6, 0.40));
    assert!(r.restart_step > 0);
}

/// Keeps the positions at loading step 0 and the step count at the end, observing every
/// `every` steps (counted).
struct Ends {
    every: u64,
    seen: u64,
    start: Vec<mesodem_core::Vec2>,
    end: u64,
}

impl<S: mesodem_scene::SceneParts> mesodem_scene::Observer<S> for Ends {
    fn every(&self) -> u64 {
        self.every
    }
    fn observe(&mut self, scene: &S) -> Result<(), mesodem_scene::ObserverError> {
        if self.start.is_empty() {
            self.start = scene.scene().particles().position.clone();
        }
        self.seen += 1;
        Ok(())
    }
    fn finish(&mut self, scene: &S) -> Result<(), mesodem_scene::ObserverError> {
        self.end = scene.scene().step_count();
        Ok(())
    }
}

/// An observer of loading step 0 and the end only is shown both on a restarted run, as on
/// the run from scratch; one that watches every 100 steps keeps the run from restarting.
#[test]
fn observers_see_what_they_would_have_seen() {
    let a = law(15e6, 40e6, 0.35);
    let b = law(14e6, 40e6, 0.35);
    let sp = jittered(&a, 8, 16, 1e-4, false, 4);
    let cfg = config(1);
    let mut store = TrajectoryStore::new(200, 4).unwrap();
    run_tension_reusing(&sp, a, &cfg, &mut store, &mut []).unwrap();
    let ends = |every| Ends {
        every,
        seen: 0,
        start: Vec::new(),
        end: 0,
    };
    for every in [u64::MAX, 100] {
        let (mut plain_obs, mut served_obs) = (ends(every), ends(every));
        let plain = run_tension_observed(&sp, b, &cfg, &mut [&mut plain_obs]).unwrap();
        let served = run_tension_reusing(&sp, b, &cfg, &mut store, &mut [&mut served_obs]).unwrap();
        assert!(bits(&served) == bits(&plain));
        let restart = store.last_run().unwrap().restart_step;
        if every == u64::MAX {
            assert!(restart > 0);
            assert_eq!(served_obs.seen, 1);
            assert!(bits(&served_obs.start) == bits(&plain_obs.start));
        } else {
            assert_eq!(restart, 0);
            assert_eq!(served_obs.seen, plain_obs.seen);
        }
        assert_eq!(served_obs.end, plain_obs.end);
    }
}

/// Flexure: a served run skips its seating (strength-dependent too: the seating's decisions
/// are witnessed, across the rebuild of the scene for the loading damping) and matches.
#[test]
fn flexure_weaker_and_stronger_restart_late_and_match() {
    let a = law(3e6, 30e6, 0.35);
    let sp = beam(&a, 24, 6, 1e-4);
    let cfg = short_flexure(1e-4);
    let mut store = TrajectoryStore::new(200, 4).unwrap();
    let ra = run_flexure_reusing(&sp, a, a.linear, &cfg, &mut store, &mut []).unwrap();
    eprintln!(
        "flexure A: {} seating cycles, {} loading steps, {:?}, {} cracks",
        ra.seating.cycles,
        ra.measurements.steps,
        ra.measurements.stop,
        ra.measurements.cracks.len()
    );
    for b in [law(2.8e6, 30e6, 0.35), law(3.3e6, 33e6, 0.4)] {
        let plain = run_flexure(&sp, b, b.linear, &cfg).unwrap();
        let served = run_flexure_reusing(&sp, b, b.linear, &cfg, &mut store, &mut []).unwrap();
        let r = served_as_plain("flexure: ", &store, &served, &plain);
        assert!(r.restart_step > 0);
    }
}
