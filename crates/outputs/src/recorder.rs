//! The frame recorder: [`FrameRecorder`] writes a `.vtu` frame every k loading steps and, when
//! the test ends, the last frame and the `.pvd` collection, so ParaView plays the test as an
//! animation; or keeps its frames in memory ([`RecordedFrames`]) for a run of unknown length.
//!
//! It is a run watch of the calibration ([`RunWatch`], handed to a run by a run watcher or to
//! `run_protocol_watched`) and a scene observer of any scene; it reads the scene and never
//! changes it.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use mesodem_calibration::{LoadingView, RunWatch, SceneView};
use mesodem_core::{Phase, Vec2};
use mesodem_scene::{Crack, Observer, ObserverError, SceneParts};

use crate::error::OutputError;
use crate::vtu::{Frame, Joint, collection_pvd, frame_vtu};

/// Broken elements per contact pair and per particle.
fn broken_counts(n: usize, cracks: &[Crack]) -> (HashMap<(u32, u32), u32>, Vec<u32>) {
    let mut pairs = HashMap::new();
    let mut per_particle = vec![0u32; n];
    for c in cracks {
        let (a, b) = (c.particles.0.index() as u32, c.particles.1.index() as u32);
        *pairs.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        for k in [a, b] {
            if let Some(x) = per_particle.get_mut(k as usize) {
                *x += 1;
            }
        }
    }
    (pairs, per_particle)
}

/// The frame of the scene `view` shows now, displacements from `reference`.
pub fn scene_frame(view: &dyn LoadingView, reference: &[Vec2]) -> Frame {
    let p = view.particles();
    let (pairs, broken) = broken_counts(p.len(), view.cracks());
    let mut joints = Vec::new();
    view.for_each_contact_force(&mut |i, j, force| {
        let (a, b) = (p.position[i.index()], p.position[j.index()]);
        let n = (b - a).normalize_or(Vec2::X);
        let key = (i.index() as u32, j.index() as u32);
        joints.push(Joint {
            i: key.0,
            j: key.1,
            normal_force: -force.dot(n),
            shear_force: force.dot(n.perp()),
            broken_elements: pairs
                .get(&(key.0.min(key.1), key.0.max(key.1)))
                .copied()
                .unwrap_or(0),
        });
    });
    Frame {
        position: p.position.clone(),
        radius: p.radius.clone(),
        phase: p
            .phase
            .iter()
            .map(|ph| u8::from(*ph == Phase::Aggregate))
            .collect(),
        displacement: p
            .position
            .iter()
            .zip(reference.iter().chain(std::iter::repeat(&Vec2::ZERO)))
            .map(|(x, r)| {
                if reference.is_empty() {
                    Vec2::ZERO
                } else {
                    *x - *r
                }
            })
            .collect(),
        velocity: p.velocity.clone(),
        broken,
        joints,
    }
}

/// Writes a `.vtu` frame every `every` loading steps into `dir/<stem>/`, the last state when
/// the test ends (if not already written), and `dir/<stem>.pvd` listing the frames with their
/// time since the start of loading (s). Displacements count from the first frame.
///
/// [`FrameRecorder::in_memory`] keeps the frames instead, for a run whose length is not known
/// in advance: see [`RecordedFrames`].
#[derive(Debug)]
pub struct FrameRecorder {
    every: u64,
    dir: PathBuf,
    stem: String,
    reference: Vec<Vec2>,
    start_time: Option<f64>,
    last_step: Option<u64>,
    frames: Vec<(f64, String)>,
    written: Vec<PathBuf>,
    /// In-memory mode: at most this many frames on the period (then thinned), and the frames.
    memory: Option<(usize, Vec<(f64, Frame)>)>,
}

/// The frames of one run kept in memory by [`FrameRecorder::in_memory`]: evenly spaced in
/// loading steps from the first (loading step 0), between `frames` and `2 · frames` of them,
/// and the last state. Written after the run by [`RecordedFrames::write`], in the layout of a
/// file recorder, so the calibration's accepted runs need no replay for their VTK series.
///
/// The frames are a recording of the run, not part of its result: outcomes compare equal
/// whatever frames they carry, and frames are never serialised.
#[derive(Debug, Clone, Default)]
pub struct RecordedFrames {
    /// (time since the start of loading (s), frame), in order.
    pub frames: Vec<(f64, Frame)>,
}

impl PartialEq for RecordedFrames {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl RecordedFrames {
    /// Writes `dir/<stem>/<stem>_<k>.vtu` for every frame and `dir/<stem>.pvd`, as a
    /// [`FrameRecorder`] of `stem` into `dir` would; returns the files written.
    pub fn write(&self, dir: &Path, stem: &str) -> std::io::Result<Vec<PathBuf>> {
        std::fs::create_dir_all(dir.join(stem))?;
        let mut listed = Vec::with_capacity(self.frames.len());
        let mut written = Vec::with_capacity(self.frames.len() + 1);
        for (k, (t, frame)) in self.frames.iter().enumerate() {
            let name = frame_file(stem, k);
            let path = dir.join(&name);
            mesodem_core::write_atomic(&path, frame_vtu(frame).as_bytes())?;
            listed.push((*t, name));
            written.push(path);
        }
        let path = dir.join(format!("{stem}.pvd"));
        mesodem_core::write_atomic(&path, collection_pvd(&listed).as_bytes())?;
        written.push(path);
        Ok(written)
    }
}

impl FrameRecorder {
    /// A recorder of `stem` into `dir` (the frames' folder is created on the first frame),
    /// one frame every `every` loading steps (0 is taken as 1).
    #[must_use]
    pub fn new(dir: &Path, stem: &str, every: u64) -> Self {
        Self {
            every: every.max(1),
            dir: dir.to_path_buf(),
            stem: stem.to_string(),
            reference: Vec::new(),
            start_time: None,
            last_step: None,
            frames: Vec::new(),
            written: Vec::new(),
            memory: None,
        }
    }

    /// A recorder that keeps its frames in memory ([`RecordedFrames`]) for a run of unknown
    /// length: a frame every loading step at first; whenever the frames on the period reach
    /// `2 · frames + 1`, every other one is dropped and the period doubled (the kept frames
    /// are those on the new period), so the run ends with `frames` to `2 · frames` frames
    /// evenly spaced, and its last state. `frames` 0 is taken as 1.
    #[must_use]
    pub fn in_memory(frames: u64) -> Self {
        let mut r = Self::new(Path::new(""), "", 1);
        let cap = usize::try_from(frames.max(1)).unwrap_or(usize::MAX / 4);
        r.memory = Some((cap, Vec::new()));
        r
    }

    /// The frames of an in-memory recorder (`None` for a file recorder).
    #[must_use]
    pub fn into_frames(self) -> Option<RecordedFrames> {
        self.memory.map(|(_, frames)| RecordedFrames { frames })
    }

    /// The frames an in-memory recorder kept so far, taken out of it (`None` for a file
    /// recorder).
    pub fn take_frames(&mut self) -> Option<RecordedFrames> {
        self.memory.as_mut().map(|(_, frames)| RecordedFrames {
            frames: std::mem::take(frames),
        })
    }

    /// A recorder whose period gives about `frames` frames over a test of `steps` loading
    /// steps (the last state is added when it is not on the period).
    #[must_use]
    pub fn with_frame_count(dir: &Path, stem: &str, steps: u64, frames: u64) -> Self {
        Self::new(dir, stem, steps.div_ceil(frames.max(1)).max(1))
    }

    /// The period that [`Self::in_memory`]`(frames)` ends with over a test of `steps` loading
    /// steps: the least power of two P whose frames at steps 0, P, 2P, … ≤ `steps` number at
    /// most 2·`frames` (the count at which it halves them), so that `Self::new(dir, stem, P)`
    /// writes, frame for frame, what the in-memory recorder keeps of the same run (a replay
    /// writes the series of the uninterrupted run).
    #[must_use]
    pub fn in_memory_period(steps: u64, frames: u64) -> u64 {
        let most = frames.max(1).saturating_mul(2);
        let mut period = 1u64;
        // frames on the period: steps / P + 1, at most `most`
        while steps / period >= most {
            period *= 2;
        }
        period
    }

    /// The files written so far (frames, then the collection once the test ended).
    #[must_use]
    pub fn written(&self) -> &[PathBuf] {
        &self.written
    }

    /// Frames written so far.
    #[must_use]
    pub fn frame_count(&self) -> usize {
        self.frames.len()
    }

    /// Path of the collection file.
    #[must_use]
    pub fn collection_path(&self) -> PathBuf {
        self.dir.join(format!("{}.pvd", self.stem))
    }

    /// Records the frame of `scene` now: on disk, or kept in memory, where `thin` lets the
    /// frames on the period be halved (the last state, off the period, is never thinned).
    fn record(&mut self, scene: &dyn LoadingView, thin: bool) -> Result<(), ObserverError> {
        if self.reference.is_empty() {
            self.reference = scene.particles().position.clone();
            self.start_time = Some(scene.time());
        }
        self.last_step = Some(scene.step_count());
        let t = scene.time() - self.start_time.unwrap_or(0.0);
        let frame = scene_frame(scene, &self.reference);
        if let Some((cap, kept)) = &mut self.memory {
            kept.push((t, frame));
            // frame k was taken at loading step k · every: keep the even k, double the period
            if thin && kept.len() > 2 * *cap {
                let mut k = 0..;
                kept.retain(|_| k.next().is_some_and(|k| k % 2 == 0));
                self.every *= 2;
            }
            return Ok(());
        }
        if self.frames.is_empty() {
            std::fs::create_dir_all(self.dir.join(&self.stem))?;
        }
        let name = frame_file(&self.stem, self.frames.len());
        let path = self.dir.join(&name);
        write_named(&path, frame_vtu(&frame).as_bytes())?;
        self.frames.push((t, name));
        self.written.push(path);
        Ok(())
    }
}

/// [`mesodem_core::write_atomic`] with an error that names the file.
fn write_named(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    mesodem_core::write_atomic(path, bytes).map_err(|e| OutputError::write(path, e))
}

/// The file of frame `k` of series `stem`, relative to the series' folder.
fn frame_file(stem: &str, k: usize) -> String {
    format!("{stem}/{stem}_{k:04}.vtu")
}

impl RunWatch for FrameRecorder {
    fn every(&self) -> u64 {
        self.every
    }

    fn observe(&mut self, view: &dyn LoadingView) -> Result<(), ObserverError> {
        self.record(view, true)
    }

    fn finish(&mut self, view: &dyn LoadingView) -> Result<(), ObserverError> {
        if self.last_step != Some(view.step_count()) {
            self.record(view, false)?;
        }
        if self.memory.is_some() {
            return Ok(());
        }
        let path = self.collection_path();
        write_named(&path, collection_pvd(&self.frames).as_bytes())?;
        self.written.push(path);
        Ok(())
    }
}

impl<S: SceneParts> Observer<S> for FrameRecorder {
    fn every(&self) -> u64 {
        self.every
    }

    fn observe(&mut self, scene: &S) -> Result<(), ObserverError> {
        RunWatch::observe(self, &SceneView(scene))
    }

    fn finish(&mut self, scene: &S) -> Result<(), ObserverError> {
        RunWatch::finish(self, &SceneView(scene))
    }
}

#[cfg(test)]
mod tests {
    use super::FrameRecorder;

    /// The period stays 1 while the frames at steps 0 … n number at most 2·frames, doubles at
    /// the first step past that, and never overflows.
    #[test]
    fn in_memory_period_halves_at_twice_the_frames() {
        assert_eq!(FrameRecorder::in_memory_period(0, 4), 1);
        assert_eq!(FrameRecorder::in_memory_period(7, 4), 1); // 8 frames
        assert_eq!(FrameRecorder::in_memory_period(8, 4), 2); // 9 on period 1: halved
        assert_eq!(FrameRecorder::in_memory_period(15, 4), 2);
        assert_eq!(FrameRecorder::in_memory_period(16, 4), 4);
        assert_eq!(FrameRecorder::in_memory_period(10, 0), 8); // 0 frames taken as 1
        assert_eq!(FrameRecorder::in_memory_period(u64::MAX, u64::MAX), 2);
        assert_eq!(FrameRecorder::in_memory_period(u64::MAX, 1), 1 << 63);
    }
}
