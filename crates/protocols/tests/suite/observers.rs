//! Observers of the loading stage: called at loading step 0, at every multiple of their
//! period and once at the end, and the result is bitwise that of the run without them.

use crate::common::*;
use mesodem_contact::ContactLaw;
use mesodem_protocols::*;
use mesodem_scene::{BodyForce, Loading, Observer, ObserverError, Scene, Walls};

/// Records the step count of every call, and of the final one.
#[derive(Default)]
struct Steps {
    every: u64,
    seen: Vec<u64>,
    finished: Option<u64>,
}

impl<L: ContactLaw, W: Walls, G: BodyForce, D: Loading> Observer<Scene<L, W, G, D>> for Steps {
    fn every(&self) -> u64 {
        self.every
    }
    fn observe(&mut self, scene: &Scene<L, W, G, D>) -> Result<(), ObserverError> {
        self.seen.push(scene.step_count());
        Ok(())
    }
    fn finish(&mut self, scene: &Scene<L, W, G, D>) -> Result<(), ObserverError> {
        self.finished = Some(scene.step_count());
        Ok(())
    }
}

#[test]
fn observers_see_the_period_and_the_end_and_change_nothing() {
    let law = strong();
    let sp = prism(&law, 10, 20, 1e-4);
    let cfg = elastic_compression(1e-4);
    let plain = run_compression(&sp, law, law.linear, &cfg).unwrap();
    let mut obs = Steps {
        every: 50,
        ..Steps::default()
    };
    let seen = run_compression_observed(&sp, law, law.linear, &cfg, &mut [&mut obs]).unwrap();
    // every f64 as its bits
    let bits = |r: &CompressionResult| postcard::to_stdvec(r).unwrap();
    assert!(
        bits(&seen) == bits(&plain),
        "an observer changed the result"
    );
    let steps = plain.measurements.steps;
    let start = obs.finished.unwrap() - steps;
    let expected: Vec<u64> = (0..=steps).step_by(50).map(|k| start + k).collect();
    assert_eq!(obs.seen, expected);
    assert_eq!(obs.finished, Some(start + steps));

    // an observer's error is the run's, typed
    struct Fails;
    impl<L: ContactLaw, W: Walls, G: BodyForce, D: Loading> Observer<Scene<L, W, G, D>> for Fails {
        fn every(&self) -> u64 {
            10
        }
        fn observe(&mut self, _: &Scene<L, W, G, D>) -> Result<(), ObserverError> {
            Err("disk full".into())
        }
    }
    let e =
        run_tension_observed(&sp, law, &TensionConfig::default(), &mut [&mut Fails]).unwrap_err();
    assert!(
        matches!(&e, ProtocolError::Scene(mesodem_scene::SceneError::Observer { step: 0, message }) if message == "disk full"),
        "{e:?}"
    );
}
