//! Watching the loading stage of DEM runs from outside the science: a [`RunWatcher`] handed to
//! a run context gives every run it makes a [`RunWatch`] (a frame recorder, in
//! `mesodem-outputs`), which sees the scene through the object-safe [`LoadingView`] at its
//! period and when the loading ends. A watch only reads the scene, so a watched run gives the
//! bits of an unwatched one; what it records is the watcher's, never part of the run's
//! outcome.
//!
//! The watcher keeps what it recorded under the run's [`RunKey`] until the pipeline tells it
//! that it no longer holds the run ([`RunWatcher::forget`]: a grid run, a root-finder
//! evaluation that was not the answer), so a recording lives as long as the outcome it
//! belongs to.

use mesodem_core::{ParticleId, Particles, Vec2};
use mesodem_scene::{Crack, Observer, ObserverError, SceneParts};

use crate::run_key::RunKey;

/// What a watch sees of a scene: particles, contact forces, broken elements, time and step
/// count, whatever the scene's parts (object safe, so a watch is not generic over them).
pub trait LoadingView {
    /// The particles (caller order).
    fn particles(&self) -> &Particles;
    /// The broken elements so far.
    fn cracks(&self) -> &[Crack];
    /// Simulated time (s).
    fn time(&self) -> f64;
    /// Steps taken.
    fn step_count(&self) -> u64;
    /// Calls `f(i, j, force on j)` for every particle–particle contact, in the store's order.
    fn for_each_contact_force(&self, f: &mut dyn FnMut(ParticleId, ParticleId, Vec2));
}

/// The [`LoadingView`] of any scene.
pub struct SceneView<'s, S>(pub &'s S);

impl<S: SceneParts> LoadingView for SceneView<'_, S> {
    fn particles(&self) -> &Particles {
        self.0.scene().particles()
    }
    fn cracks(&self) -> &[Crack] {
        self.0.scene().cracks()
    }
    fn time(&self) -> f64 {
        self.0.scene().time()
    }
    fn step_count(&self) -> u64 {
        self.0.scene().step_count()
    }
    fn for_each_contact_force(&self, f: &mut dyn FnMut(ParticleId, ParticleId, Vec2)) {
        for (_, i, j, _, slot) in self.0.scene().contacts().iter() {
            f(i, j, slot.force);
        }
    }
}

/// Watches the loading stage of one run: a scene observer that sees the scene through a
/// [`LoadingView`].
pub trait RunWatch {
    /// Call period in loading steps (≥ 1).
    fn every(&self) -> u64;
    /// Looks at the scene after a loading step whose count is a multiple of [`Self::every`].
    fn observe(&mut self, view: &dyn LoadingView) -> Result<(), ObserverError>;
    /// Looks at the scene once more when the loading ends.
    fn finish(&mut self, view: &dyn LoadingView) -> Result<(), ObserverError>;
}

/// A [`RunWatch`] as the scene observer the protocols take.
pub struct Watching<'w>(pub &'w mut dyn RunWatch);

impl<S: SceneParts> Observer<S> for Watching<'_> {
    fn every(&self) -> u64 {
        self.0.every()
    }
    fn observe(&mut self, scene: &S) -> Result<(), ObserverError> {
        self.0.observe(&SceneView(scene))
    }
    fn finish(&mut self, scene: &S) -> Result<(), ObserverError> {
        self.0.finish(&SceneView(scene))
    }
}

/// Hands a [`RunWatch`] to every run made in a run context, and keeps what the watches saw
/// (module doc). Called from the threads of runs made in parallel.
pub trait RunWatcher: Sync {
    /// The watch of run `key`, about to start its loading stage.
    fn watch(&self, key: &RunKey) -> Box<dyn RunWatch + '_>;
    /// The pipeline holds the run `key` no more: what was kept of it can go.
    fn forget(&self, key: &RunKey);
}
