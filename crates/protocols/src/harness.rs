//! The run harness of a protocol: one set-up for compression, tension and flexure. It checks
//! the configuration, fingerprints the run (protocol, configuration without the checkpoint
//! and thread settings, specimen, contact laws), prepares the specimen for a scene, and wires
//! the checkpoints: the one to resume from (loaded, checked, restored) and the writer the
//! loading loop calls. The file format is [`crate::checkpoint`].

use mesodem_core::Vec2;
use mesodem_packing::Specimen;
use mesodem_scene::SceneParts;
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::checkpoint::{
    CHECKPOINT_FORMAT_2, Checkpoint, CheckpointConfig, CheckpointError, CheckpointRef,
    LoadingProgress, encode, fnv1a64, layout_of, write_file,
};
use crate::checkpoint_layouts::SavedSample;
use crate::loading_loop::{Driven, Observers, Ramp, Sample, Saver, StopRule, drive};
use crate::saved_scene::SavedScene;
use crate::specimen_input::{SpecimenInput, prepare};
use crate::trajectory_store::{ReuseRun, ServedRun, StrengthFamily, TrajectoryStore, family_key};
use crate::{ProtocolConfig, ProtocolError, RunConfig};

/// A protocol configuration whose run settings the harness reads and fingerprints.
pub(crate) trait HarnessConfig: ProtocolConfig + Clone {
    /// The run settings.
    fn run_mut(&mut self) -> &mut RunConfig;

    /// Why a layout-2 checkpoint ([`crate::checkpoint::CHECKPOINT_FORMAT_2`]) cannot resume a run of this
    /// configuration; `None` (the default) where its samples, brought to the present layout,
    /// continue the run exactly.
    fn refuses_format_2(&self) -> Option<&'static str> {
        None
    }
}

/// The checkpointing of one protocol run (`None` inside: the run writes none).
pub(crate) struct Harness {
    checkpointer: Option<Checkpointer>,
}

impl Harness {
    /// The set-up every protocol shares: `config` validated, the run's checkpointer (its
    /// fingerprint covers `protocol`, `config` without the checkpoint and thread settings,
    /// the specimen and both laws) and the prepared `specimen`.
    pub fn open<C, S, P, L, WL>(
        protocol: &'static str,
        config: &C,
        specimen: &Specimen<S, P>,
        law: &L,
        wall_law: &WL,
    ) -> Result<(Self, SpecimenInput<S>), ProtocolError>
    where
        C: HarnessConfig,
        S: Clone + Serialize,
        L: Serialize,
        WL: Serialize,
    {
        config.validate()?;
        // the configuration as fingerprinted: without the checkpoint settings, one thread
        let mut identity = config.clone();
        let run = identity.run_mut();
        let checkpoint = run.checkpoint.clone();
        *run = run.identity();
        let laws = law_identity(checkpoint.as_ref(), law, wall_law)?;
        let checkpointer = Checkpointer::new(
            checkpoint.as_ref(),
            protocol,
            &(identity, specimen_identity(specimen), laws),
            config.refuses_format_2(),
        )?;
        let prep = prepare(specimen)?;
        Ok((Self { checkpointer }, prep))
    }

    /// The run's checkpointer, `None` when it writes no checkpoints.
    pub fn checkpointer(&self) -> Option<&Checkpointer> {
        self.checkpointer.as_ref()
    }

    /// The checkpoint to continue from, of a protocol whose checkpoint stage is `U`: `None`
    /// without one to resume; else its scene state restored into `scene`, and its stage and
    /// its loading progress, checked against the scene and the step cap `max_steps`.
    pub fn resume_stage<S, X, U>(
        &self,
        scene: &mut S,
        max_steps: u64,
    ) -> Result<Option<(U, LoadingProgress<X>)>, ProtocolError>
    where
        S: SavedScene,
        X: SavedSample,
        U: Serialize + DeserializeOwned,
    {
        let Some(ck) = &self.checkpointer else {
            return Ok(None);
        };
        let Some(c) = ck.load::<S::State, X, U>()? else {
            return Ok(None);
        };
        ck.restore(scene, c.scene)?;
        let progress = ck.check_progress(c.progress, scene, max_steps)?;
        Ok(Some((c.stage, progress)))
    }

    /// The loading progress to continue from, for a protocol whose checkpoint stage is `()`:
    /// that of the checkpoint to resume ([`Harness::resume_stage`]), the trajectory store
    /// `reuse`, if any, then neither restarting nor recording the run; without one, the
    /// restart of the store where it has one ([`ServedRun::restart`], recorded from there
    /// on), else `None`.
    pub fn resume<S, X>(
        &self,
        scene: &mut S,
        max_steps: u64,
        reuse: Option<&mut (dyn ServedRun<S, X> + '_)>,
        observers: &mut Observers<'_, S>,
    ) -> Result<Option<LoadingProgress<X>>, ProtocolError>
    where
        S: SavedScene,
        X: SavedSample,
    {
        match (self.resume_stage::<S, X, ()>(scene, max_steps)?, reuse) {
            (Some(((), p)), reuse) => {
                if let Some(r) = reuse {
                    r.skip();
                }
                Ok(Some(p))
            }
            (None, Some(r)) => crate::trajectory_store::start(r, scene, observers),
            (None, None) => Ok(None),
        }
    }

    /// The loading stage of a protocol whose checkpoint stage is `()` (tension, Brazilian):
    /// [`Harness::resume`] served by `reuse` (a trajectory store; `None`: every step
    /// computed), then [`drive`] with this run's checkpoint writer and the store's recorder.
    #[allow(clippy::too_many_arguments)]
    pub fn drive<S, X>(
        &self,
        scene: &mut S,
        run: &RunConfig,
        rule: StopRule,
        ramp: Ramp<'_, S>,
        observers: &mut Observers<'_, S>,
        mut reuse: Option<&mut dyn ServedRun<S, X>>,
        measure: impl FnMut(&S) -> Result<Sample<X>, ProtocolError>,
    ) -> Result<Driven<X>, ProtocolError>
    where
        S: SavedScene,
        X: SavedSample,
    {
        let resume = self.resume(scene, run.max_steps, reuse.as_deref_mut(), observers)?;
        let save = self.saver(&());
        let recorder = reuse.map(|r| r.recorder());
        drive(
            scene, run, rule, resume, save, ramp, observers, recorder, measure,
        )
    }

    /// The run of `law` served by `store`, opened on the run family of `config` on
    /// `specimen`: the configuration without checkpoint and threads, the specimen, `law`
    /// without its strengths, the wall law and the snapshot type of the scene `Sc` with its
    /// samples `X` ([`crate::trajectory_store`]). A store that holds another family is
    /// refused.
    pub fn served_run<'s, Sc: SavedScene, X>(
        store: &'s mut TrajectoryStore,
        protocol: &'static str,
        config: &(impl HarnessConfig + Serialize),
        specimen: &Specimen<impl Serialize, impl Sized>,
        law: &impl StrengthFamily,
        wall_law: &impl Serialize,
    ) -> Result<ReuseRun<'s>, ProtocolError> {
        let mut identity = config.clone();
        let run = identity.run_mut();
        *run = run.identity();
        let key = family_key(
            protocol,
            &(
                identity,
                specimen_identity(specimen),
                law.without_strengths(),
                wall_law,
                std::any::type_name::<(Sc::State, X)>(),
            ),
        )?;
        ReuseRun::open(store, key, law.strengths())
    }

    /// The checkpoint writer of the loading loop (`None` without checkpoints): every
    /// `every_steps` steps the scene's snapshot, `stage` and the progress.
    pub fn saver<'a, S, X, U>(&'a self, stage: &'a U) -> Option<Saver<'a, S, X>>
    where
        S: SavedScene,
        X: Serialize,
        U: Serialize,
    {
        let ck = self.checkpointer.as_ref()?;
        Some(Saver {
            cadence: ck.cadence(),
            write: Box::new(move |s: &S, p: &LoadingProgress<X>| {
                ck.save(&s.saved_state(), stage, Some(p))
            }),
        })
    }
}

/// The checkpointing of one run: its configuration, protocol name and fingerprint.
pub(crate) struct Checkpointer {
    config: CheckpointConfig,
    protocol: &'static str,
    fingerprint: u64,
    /// Why a layout-2 checkpoint cannot resume this run, if it cannot.
    format_2_refused: Option<&'static str>,
}

impl Checkpointer {
    /// `None` when `checkpoint` is `None`. `identity` is everything the fingerprint covers,
    /// serialized by the caller (configuration without checkpoint and threads, specimen);
    /// `format_2_refused` is why a layout-2 checkpoint cannot resume the run, if it cannot
    /// ([`HarnessConfig::refuses_format_2`]).
    pub fn new<I: Serialize>(
        checkpoint: Option<&CheckpointConfig>,
        protocol: &'static str,
        identity: &I,
        format_2_refused: Option<&'static str>,
    ) -> Result<Option<Self>, ProtocolError> {
        let Some(config) = checkpoint else {
            return Ok(None);
        };
        let bytes = postcard::to_stdvec(&(protocol, identity)).map_err(|e| {
            self_error(
                config,
                CheckpointError::Decode {
                    message: e.to_string(),
                },
            )
        })?;
        Ok(Some(Self {
            config: config.clone(),
            protocol,
            fingerprint: fnv1a64(&bytes),
            format_2_refused,
        }))
    }

    /// When checkpoints are due (steps, and wall time when set), its clock started now.
    pub fn cadence(&self) -> crate::checkpoint::Cadence {
        crate::checkpoint::Cadence::of(&self.config)
    }

    /// This run's checkpoint file.
    pub fn path(&self) -> &std::path::Path {
        &self.config.path
    }

    /// `true` when checkpoints are also due by wall time (`every_seconds`).
    pub fn timed(&self) -> bool {
        self.config.every_seconds.is_some()
    }

    /// `error` about this run's checkpoint file.
    pub fn error(&self, source: CheckpointError) -> ProtocolError {
        self_error(&self.config, source)
    }

    /// The checkpoint to resume from: `None` unless `resume` is set and the file exists. It
    /// must be this run's: its protocol, its layout (a layout-2 file is refused where the
    /// run's configuration refuses it, [`HarnessConfig::refuses_format_2`]) and its
    /// fingerprint.
    pub fn load<St, X, U>(&self) -> Result<Option<Checkpoint<St, X, U>>, ProtocolError>
    where
        St: Serialize + DeserializeOwned,
        X: SavedSample,
        U: Serialize + DeserializeOwned,
    {
        if !self.config.resume {
            return Ok(None);
        }
        let path = &self.config.path;
        let bytes = match std::fs::read(path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => {
                return Err(ProtocolError::Io {
                    path: path.display().to_string(),
                    message: e.to_string(),
                });
            }
        };
        let c = Checkpoint::<St, X, U>::from_bytes(&bytes).map_err(|e| self.error(e))?;
        if c.protocol != self.protocol {
            return Err(self.error(CheckpointError::OtherRun {
                what: "protocol",
                found: c.protocol,
                expected: self.protocol.to_string(),
            }));
        }
        if let (Some(CHECKPOINT_FORMAT_2), Some(why)) = (layout_of(&bytes), self.format_2_refused) {
            return Err(self.error(CheckpointError::Superseded {
                found: CHECKPOINT_FORMAT_2,
                why,
            }));
        }
        if c.fingerprint != self.fingerprint {
            return Err(self.error(CheckpointError::OtherRun {
                what: "fingerprint",
                found: format!("{:#018x}", c.fingerprint),
                expected: format!("{:#018x}", self.fingerprint),
            }));
        }
        Ok(Some(c))
    }

    /// Writes a checkpoint of `scene`, `stage` and `progress`.
    pub fn save<St: Serialize, X: Serialize, U: Serialize>(
        &self,
        scene: &St,
        stage: &U,
        progress: Option<&LoadingProgress<X>>,
    ) -> Result<(), ProtocolError> {
        let bytes = encode(&CheckpointRef {
            protocol: self.protocol,
            fingerprint: self.fingerprint,
            scene,
            stage,
            progress,
        })
        .map_err(|e| self.error(e))?;
        write_file(&self.config.path, &bytes)
    }

    /// Restores `state` into `scene` (a typed error if it does not fit).
    pub fn restore<S: SavedScene>(
        &self,
        scene: &mut S,
        state: S::State,
    ) -> Result<(), ProtocolError> {
        scene
            .restore_saved(state)
            .map_err(|e| self.error(CheckpointError::Scene(e)))
    }

    /// Checks restored loading `progress` against the scene it continues and the step cap.
    pub fn check_progress<X, S: SceneParts>(
        &self,
        progress: Option<LoadingProgress<X>>,
        scene: &S,
        max_steps: u64,
    ) -> Result<LoadingProgress<X>, ProtocolError> {
        let scene = scene.scene();
        let (step_count, cracks) = (scene.step_count(), scene.cracks().len() as u64);
        self.check_progress_at(progress, step_count, cracks, max_steps)
    }

    /// Checks restored loading `progress` against the step cap and the scene it continues, at
    /// step `step_count` with `cracks` breaks so far (a plain or a decomposed scene).
    pub fn check_progress_at<X>(
        &self,
        progress: Option<LoadingProgress<X>>,
        step_count: u64,
        cracks: u64,
        max_steps: u64,
    ) -> Result<LoadingProgress<X>, ProtocolError> {
        let bad =
            |what, value, limit| self.error(CheckpointError::Inconsistent { what, value, limit });
        let p = progress.ok_or_else(|| bad("loading progress present", 0, 1))?;
        if p.steps >= max_steps {
            return Err(bad("loading steps", p.steps, max_steps - 1));
        }
        if p.start_step.checked_add(p.steps) != Some(step_count) {
            return Err(bad(
                "loading start step + loading steps",
                p.start_step.saturating_add(p.steps),
                step_count,
            ));
        }
        if p.counted_cracks > cracks {
            return Err(bad("counted cracks", p.counted_cracks, cracks));
        }
        if p.start_cracks > p.counted_cracks {
            return Err(bad(
                "cracks before loading",
                p.start_cracks,
                p.counted_cracks,
            ));
        }
        let n = p.curve.len() as u64;
        if p.samples.len() as u64 != n {
            return Err(bad("samples", p.samples.len() as u64, n));
        }
        if let Some(peak) = p.peak
            && peak.index as u64 >= n
        {
            return Err(bad("peak index", peak.index as u64, n.saturating_sub(1)));
        }
        if !p.start_time.is_finite() {
            return Err(bad("start time (finite)", u64::MAX, 0));
        }
        Ok(p)
    }
}

/// The contact laws as they enter a checkpoint fingerprint: `law` and `wall_law` in postcard
/// (empty without a checkpoint, where no fingerprint is made).
pub(crate) fn law_identity<A: Serialize, B: Serialize>(
    checkpoint: Option<&CheckpointConfig>,
    law: &A,
    wall_law: &B,
) -> Result<Vec<u8>, ProtocolError> {
    let Some(config) = checkpoint else {
        return Ok(Vec::new());
    };
    postcard::to_stdvec(&(law, wall_law)).map_err(|e| {
        self_error(
            config,
            CheckpointError::Decode {
                message: e.to_string(),
            },
        )
    })
}

/// The part of a specimen a checkpoint fingerprint covers: particles, contacts, outline.
pub(crate) fn specimen_identity<S, P>(
    specimen: &mesodem_packing::Specimen<S, P>,
) -> (
    &mesodem_core::Particles,
    &[mesodem_packing::SpecimenContact<S>],
    Vec2,
    Vec2,
) {
    (
        &specimen.particles,
        &specimen.contacts,
        specimen.min,
        specimen.max,
    )
}

fn self_error(config: &CheckpointConfig, source: CheckpointError) -> ProtocolError {
    ProtocolError::Checkpoint {
        path: config.path.display().to_string(),
        source,
    }
}
