//! The scene observer every DEM run carries: [`LastParticles`] keeps the first and the last
//! particle state of the loading stage, so the legacy particle file shows the same
//! configuration as the network file and displacements count from the start of loading.

use mesodem_core::{Particles, Vec2};
use mesodem_scene::{Observer, ObserverError, SceneParts};

/// Keeps the particles at the start of loading (`reference`) and at the end (`last`).
#[derive(Debug, Default, Clone)]
pub struct LastParticles {
    /// Positions at the start of loading (empty until observed).
    pub reference: Vec<Vec2>,
    /// The particles when the test ended (`None` until it ended).
    pub last: Option<Particles>,
}

impl<S: SceneParts> Observer<S> for LastParticles {
    fn every(&self) -> u64 {
        // called at loading step 0 only
        u64::MAX
    }

    fn observe(&mut self, scene: &S) -> Result<(), ObserverError> {
        if self.reference.is_empty() {
            self.reference = scene.scene().particles().position.clone();
        }
        Ok(())
    }

    fn finish(&mut self, scene: &S) -> Result<(), ObserverError> {
        self.last = Some(scene.scene().particles().clone());
        Ok(())
    }
}
