//! The in-memory VTK frames of one mixture's runs: a [`FrameStore`] is the run watcher of a
//! pipeline ([`RunWatcher`]), which gives every run an in-memory [`FrameRecorder`] and keeps
//! its frames under the run's key until the pipeline forgets the run, so the accepted runs'
//! series are written after the pipeline without a replay.

use std::collections::HashMap;
use std::sync::{Mutex, PoisonError};

use mesodem_calibration::{LoadingView, RunKey, RunWatch, RunWatcher};
use mesodem_scene::ObserverError;

use crate::recorder::{FrameRecorder, RecordedFrames};

/// The frames of the runs of one mixture's pipeline (module doc): `frames` to `2 · frames` a
/// run ([`FrameRecorder::in_memory`]).
#[derive(Debug)]
pub struct FrameStore {
    frames: u64,
    kept: Mutex<HashMap<RunKey, RecordedFrames>>,
}

impl FrameStore {
    /// A store whose runs keep `frames` to `2 · frames` frames (0 is taken as 1).
    #[must_use]
    pub fn new(frames: u64) -> Self {
        Self {
            frames,
            kept: Mutex::new(HashMap::new()),
        }
    }

    /// One store for each of `mixtures` mixtures; none when `frames` is 0 (runs not watched).
    #[must_use]
    pub fn per_mixture(mixtures: usize, frames: u64) -> Vec<Self> {
        if frames == 0 {
            return Vec::new();
        }
        (0..mixtures).map(|_| Self::new(frames)).collect()
    }

    /// The frame count the store's recorders aim at.
    #[must_use]
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// The frames of run `key`, if it was watched to its end and not forgotten.
    #[must_use]
    pub fn get(&self, key: &RunKey) -> Option<RecordedFrames> {
        self.kept
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .get(key)
            .cloned()
    }

    /// Whether the store holds the frames of run `key` ([`Self::get`] without the copy).
    #[must_use]
    pub fn contains(&self, key: &RunKey) -> bool {
        self.kept
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .contains_key(key)
    }

    fn put(&self, key: RunKey, frames: RecordedFrames) {
        self.kept
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .insert(key, frames);
    }
}

/// The watch of one run: an in-memory recorder whose frames go to the store when the
/// loading ends.
struct StoreWatch<'s> {
    store: &'s FrameStore,
    key: RunKey,
    recorder: FrameRecorder,
}

impl RunWatch for StoreWatch<'_> {
    fn every(&self) -> u64 {
        RunWatch::every(&self.recorder)
    }

    fn observe(&mut self, view: &dyn LoadingView) -> Result<(), ObserverError> {
        RunWatch::observe(&mut self.recorder, view)
    }

    fn finish(&mut self, view: &dyn LoadingView) -> Result<(), ObserverError> {
        RunWatch::finish(&mut self.recorder, view)?;
        if let Some(frames) = self.recorder.take_frames() {
            self.store.put(self.key, frames);
        }
        Ok(())
    }
}

impl RunWatcher for FrameStore {
    fn watch(&self, key: &RunKey) -> Box<dyn RunWatch + '_> {
        Box::new(StoreWatch {
            store: self,
            key: *key,
            recorder: FrameRecorder::in_memory(self.frames),
        })
    }

    fn forget(&self, key: &RunKey) {
        self.kept
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .remove(key);
    }
}
