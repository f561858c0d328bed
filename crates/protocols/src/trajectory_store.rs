//! Exact reuse of a run's trajectory by a run under other bond strengths (issue 27, point 2).
//!
//! Runs of a calibration differ only in the strengths (σ_t, c, φ) of the same specimen, test
//! and settings. The strengths enter a run only through the comparisons a
//! [`StrengthWitness`] records (the flat joint's screen, its break tests and their mode). A
//! run A records, for every interval of `every_steps` loading steps, the witness of its
//! decisions and, at the interval's end, a snapshot of the scene and the loading progress (the
//! same pair a checkpoint holds). A later run B restarts from the last snapshot before which
//! every interval, and the stage before loading, is admitted by B's strengths
//! ([`StrengthWitness::admits`]): up to there, every decision B would take is the one A took,
//! on the same state, so B's state is A's bit for bit, and restoring A's snapshot into B's
//! scene (built with B's law) and stepping on is B's run from scratch. The check is sound
//! only, so a B it refuses just recomputes more.
//!
//! B's trajectory is recorded in turn: its intervals before the restart are A's (A's witnesses
//! stay valid: they were taken under A's strengths and are checked as such), the rest its own.
//! The store keeps the last few trajectories and restarts from the one that saves the most.
//! A trajectory holds at most [`MAX_STOPS`] snapshots: a long run thins its own, merging the
//! decisions of each dropped interval into the next, so memory stays bounded and every check
//! still covers every step before the snapshot it admits.
//!
//! A store serves one family: the same protocol, configuration (checkpoint and thread
//! settings aside), specimen, wall law, and contact law up to its strengths
//! ([`StrengthFamily::without_strengths`]). A run of another family is refused
//! ([`ReuseError::OtherFamily`]).

use std::any::Any;
use std::sync::Arc;

use mesodem_contact::{FlatJoint, FlatJointedMaterial, JointStrengths, StrengthWitness};
use mesodem_scene::SceneParts;

use crate::ProtocolError;
use crate::checkpoint::{LoadingProgress, SavableLaw, fnv1a64};
use crate::loading_loop::Observers;
use crate::loading_recorder::Recorder;
pub use crate::reuse_error::ReuseError;
use crate::saved_scene::SavedScene;

/// A contact law whose runs a [`TrajectoryStore`] can reuse: its strengths, and the law
/// without them that every member of its family shares. Its update must note each
/// strength-dependent decision in [`mesodem_contact::ContactLaw::respond_witnessed`].
pub trait StrengthFamily: SavableLaw + 'static {
    /// The strengths as the update compares them.
    fn strengths(&self) -> JointStrengths;
    /// The law with its strengths set to zero.
    #[must_use]
    fn without_strengths(&self) -> Self;
}

impl<const N: usize> StrengthFamily for FlatJoint<N> {
    fn strengths(&self) -> JointStrengths {
        FlatJoint::strengths(self)
    }
    fn without_strengths(&self) -> Self {
        FlatJoint::without_strengths(self)
    }
}

impl<const N: usize> StrengthFamily for FlatJointedMaterial<N> {
    fn strengths(&self) -> JointStrengths {
        FlatJointedMaterial::strengths(self)
    }
    fn without_strengths(&self) -> Self {
        FlatJointedMaterial::without_strengths(self)
    }
}

/// The decisions of one interval of a run and the strengths they were taken under.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Interval {
    under: JointStrengths,
    witness: StrengthWitness,
}

impl Interval {
    fn admits(&self, b: &JointStrengths) -> bool {
        self.witness.admits(&self.under, b)
    }
}

/// A snapshot after loading step `step`, with the decisions since the previous one (under
/// one set of strengths, or several where thinning merged intervals of different runs).
struct Stop {
    step: u64,
    intervals: Vec<Interval>,
    /// The scene state and loading progress, `(S::State, LoadingProgress<X>)`.
    snapshot: Arc<dyn Any + Send + Sync>,
}

/// One recorded run: the decisions before loading, what the protocol fixed before loading
/// (`U`: the flexure's seating and gauges, `()` elsewhere), the scene as loading starts
/// (`S::State`, shown to observers of a restarted run) and its snapshots in step order.
struct Trajectory {
    /// Snapshots are taken every `stride · every_steps` loading steps (doubled by thinning).
    stride: u64,
    before_loading: Interval,
    stage: Arc<dyn Any + Send + Sync>,
    start: Arc<dyn Any + Send + Sync>,
    stops: Vec<Arc<Stop>>,
}

/// Snapshots a trajectory keeps at most: on reaching it, every other one is dropped (its
/// decisions merged into the next) and the cadence doubles, so a long run holds between
/// `MAX_STOPS / 2` and `MAX_STOPS` snapshots.
pub const MAX_STOPS: usize = 16;

impl Trajectory {
    /// Keeps every second stop, each with the decisions of the one dropped before it, and
    /// doubles the stride. The stops lie at 1, 2, 3, … strides, so those kept at 2, 4, 6, …
    /// are the multiples of the new stride.
    fn thin(&mut self) {
        let stops = std::mem::take(&mut self.stops);
        self.stops = stops
            .chunks(2)
            .map(|pair| {
                let last = &pair[pair.len() - 1];
                let mut intervals: Vec<Interval> = Vec::new();
                for i in pair.iter().flat_map(|s| &s.intervals) {
                    match intervals.iter_mut().find(|j| j.under == i.under) {
                        Some(j) => j.witness.merge(&i.witness),
                        None => intervals.push(*i),
                    }
                }
                Arc::new(Stop {
                    step: last.step,
                    intervals,
                    snapshot: last.snapshot.clone(),
                })
            })
            .collect();
        self.stride *= 2;
    }
}

/// What the store did for one run: where it restarted and how long the run was.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RunReuse {
    /// Loading step the run restarted after (0: from the start).
    pub restart_step: u64,
    /// Loading steps of the run.
    pub loading_steps: u64,
}

/// Totals over the runs a store served: loading steps run and not recomputed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct ReuseTotals {
    /// Runs served.
    pub runs: u64,
    /// Loading steps of all runs.
    pub loading_steps: u64,
    /// Loading steps taken from an earlier run instead of recomputed.
    pub reused_steps: u64,
}

impl ReuseTotals {
    /// Reused steps over all steps (0 without steps).
    #[must_use]
    pub fn fraction_saved(&self) -> f64 {
        if self.loading_steps == 0 {
            0.0
        } else {
            self.reused_steps as f64 / self.loading_steps as f64
        }
    }

    /// The sum of two totals.
    #[must_use]
    pub fn plus(&self, o: &Self) -> Self {
        Self {
            runs: self.runs + o.runs,
            loading_steps: self.loading_steps + o.loading_steps,
            reused_steps: self.reused_steps + o.reused_steps,
        }
    }

    /// These totals with one more run of `loading_steps`, `reused_steps` of them reused.
    #[must_use]
    pub fn with_run(&self, loading_steps: u64, reused_steps: u64) -> Self {
        self.plus(&Self {
            runs: 1,
            loading_steps,
            reused_steps,
        })
    }
}

/// Snapshots and witnesses of earlier runs of one family, in memory (module docs).
pub struct TrajectoryStore {
    every_steps: u64,
    capacity: usize,
    family: Option<u64>,
    trajectories: Vec<Trajectory>,
    last: Option<RunReuse>,
    totals: ReuseTotals,
}

impl std::fmt::Debug for TrajectoryStore {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TrajectoryStore")
            .field("every_steps", &self.every_steps)
            .field("capacity", &self.capacity)
            .field("family", &self.family)
            .field("trajectories", &self.trajectories.len())
            .field("last", &self.last)
            .field("totals", &self.totals)
            .finish()
    }
}

impl TrajectoryStore {
    /// A store snapshotting every `every_steps` loading steps and keeping the last
    /// `trajectories` runs (their snapshots shared where one run restarted from another).
    pub fn new(every_steps: u64, trajectories: usize) -> Result<Self, ReuseError> {
        if every_steps == 0 {
            return Err(ReuseError::Empty {
                what: "every_steps",
            });
        }
        if trajectories == 0 {
            return Err(ReuseError::Empty {
                what: "trajectories",
            });
        }
        Ok(Self {
            every_steps,
            capacity: trajectories,
            family: None,
            trajectories: Vec::new(),
            last: None,
            totals: ReuseTotals::default(),
        })
    }

    /// The snapshot cadence in loading steps.
    #[must_use]
    pub fn every_steps(&self) -> u64 {
        self.every_steps
    }

    /// What the store did for the last run it served.
    #[must_use]
    pub fn last_run(&self) -> Option<RunReuse> {
        self.last
    }

    /// What the store did for the last run it served, taken (`None` afterwards, until it
    /// serves another).
    pub fn take_last_run(&mut self) -> Option<RunReuse> {
        self.last.take()
    }

    /// Totals over every run served.
    #[must_use]
    pub fn totals(&self) -> ReuseTotals {
        self.totals
    }

    /// Forgets every trajectory and the family (the totals stay).
    pub fn clear(&mut self) {
        self.family = None;
        self.trajectories.clear();
    }

    /// The run of family `key` under `strengths` is starting: checks the family.
    fn open(&mut self, key: u64) -> Result<(), ReuseError> {
        match self.family {
            Some(k) if k != key => Err(ReuseError::OtherFamily {
                expected: k,
                found: key,
            }),
            _ => {
                self.family = Some(key);
                Ok(())
            }
        }
    }

    /// The latest stop that every interval up to it, and the stage before loading, admit
    /// for `b`, over all trajectories: (trajectory, stops kept).
    fn restart_for(&self, b: &JointStrengths) -> Option<(usize, usize)> {
        let mut best: Option<(usize, usize, u64)> = None;
        for (t, tr) in self.trajectories.iter().enumerate().rev() {
            if !tr.before_loading.admits(b) {
                continue;
            }
            let kept = tr
                .stops
                .iter()
                .take_while(|s| s.intervals.iter().all(|i| i.admits(b)))
                .count();
            if kept == 0 {
                continue;
            }
            let step = tr.stops[kept - 1].step;
            if best.is_none_or(|(_, _, s)| step > s) {
                best = Some((t, kept, step));
            }
        }
        best.map(|(t, k, _)| (t, k))
    }
}

/// The fingerprint of a run family: `protocol` and `identity` (configuration without
/// checkpoint and threads, specimen, the law without strengths, the wall law), in postcard.
pub(crate) fn family_key<I: serde::Serialize>(
    protocol: &'static str,
    identity: &I,
) -> Result<u64, ProtocolError> {
    let bytes = postcard::to_stdvec(&(protocol, identity)).map_err(|e| {
        ProtocolError::Reuse(ReuseError::Fingerprint {
            message: e.to_string(),
        })
    })?;
    Ok(fnv1a64(&bytes))
}

/// One run served by a store: restart on entry, snapshots during loading, totals at the end.
pub(crate) struct ReuseRun<'s> {
    store: &'s mut TrajectoryStore,
    strengths: JointStrengths,
    /// The decisions of scenes this run replaced before loading ([`ServedRun::carry`]).
    carried: StrengthWitness,
    /// Index of this run's trajectory in the store, once loading started.
    recording: Option<usize>,
    restart_step: u64,
}

impl<'s> ReuseRun<'s> {
    /// The run of family `key` under `strengths`.
    pub fn open(
        store: &'s mut TrajectoryStore,
        key: u64,
        strengths: JointStrengths,
    ) -> Result<Self, ProtocolError> {
        store.open(key).map_err(ProtocolError::Reuse)?;
        Ok(Self {
            store,
            strengths,
            carried: StrengthWitness::default(),
            recording: None,
            restart_step: 0,
        })
    }

    /// Starts witnessing on a scene just built (before it takes any step).
    pub fn watch<S: SceneParts>(scene: &mut S) {
        scene.scene_mut().witness_strengths(true);
    }

    /// The restart for this run's strengths that `observers` allow: (trajectory, stops
    /// kept), its snapshots of the types `S`, `X`, `U` take.
    fn plan<S: SavedScene<State: 'static>, X: 'static, U: 'static>(
        &self,
        observers: &Observers<'_, S>,
    ) -> Option<(usize, usize)> {
        let (t, kept) = self.store.restart_for(&self.strengths)?;
        let tr = &self.store.trajectories[t];
        let last = &tr.stops[kept - 1];
        let fits = last.snapshot.is::<(S::State, LoadingProgress<X>)>()
            && tr.stage.is::<U>()
            && tr.start.is::<S::State>();
        let seen = observers.iter().all(|o| o.every().max(1) > last.step);
        (fits && seen).then_some((t, kept))
    }

    /// Adds `t` to the store as this run's trajectory (the oldest dropped beyond capacity).
    fn push(&mut self, t: Trajectory) {
        if self.store.trajectories.len() == self.store.capacity {
            self.store.trajectories.remove(0);
        }
        self.store.trajectories.push(t);
        self.recording = Some(self.store.trajectories.len() - 1);
    }
}

fn witness_of<S: SceneParts>(scene: &mut S) -> Result<StrengthWitness, ProtocolError> {
    scene
        .scene_mut()
        .take_witness()
        .ok_or(ProtocolError::Reuse(ReuseError::NotWitnessed))
}

/// A run served by a store, as the protocols see it (a trait object, so that their own
/// generic code needs none of the bounds the store's snapshots do). `U` is what the protocol
/// fixes before loading and a restart must give back (the flexure's seating and gauges).
pub(crate) trait ServedRun<S, X, U = ()> {
    /// Notes the decisions of `scene`, about to be replaced before loading, as decisions
    /// before loading (the flexure's seating scene when the loading scene is rebuilt).
    fn carry(&mut self, scene: &mut S) -> Result<(), ProtocolError>;
    /// When an earlier trajectory admits this run's strengths: its latest admitted snapshot
    /// restored into `scene` (built as for loading), with its progress and stage. The
    /// `observers` must see every loading step that is a multiple of their period: the
    /// restart is taken only when none falls at or before the snapshot but step 0, which
    /// they are shown here on the trajectory's loading-start scene (its ledger reset, as the
    /// loading loop does). `None`: no restart, `scene` untouched.
    fn restart(
        &mut self,
        scene: &mut S,
        observers: &mut Observers<'_, S>,
    ) -> Result<Option<(LoadingProgress<X>, U)>, ProtocolError>;
    /// Whether [`ServedRun::restart`] would restart (before any scene is built for it).
    fn can_restart(&self, observers: &Observers<'_, S>) -> bool;
    /// No restart: the run is recorded from `scene`, as loading starts, with `stage`.
    fn record_from(&mut self, scene: &mut S, stage: &U) -> Result<(), ProtocolError>;
    /// A run that resumes from a checkpoint file: not recorded (its earlier decisions are
    /// unknown), nothing reused.
    fn skip(&mut self);
    /// The recorder the loading loop calls.
    fn recorder(&mut self) -> &mut dyn Recorder<S, X>;
}

/// At the start of loading of a protocol that fixes nothing before it (`U = ()`): the
/// restart of [`ServedRun::restart`] if there is one, else recording from `scene`.
pub(crate) fn start<S, X>(
    run: &mut dyn ServedRun<S, X>,
    scene: &mut S,
    observers: &mut Observers<'_, S>,
) -> Result<Option<LoadingProgress<X>>, ProtocolError> {
    match run.restart(scene, observers)? {
        Some((p, ())) => Ok(Some(p)),
        None => {
            run.record_from(scene, &())?;
            Ok(None)
        }
    }
}

impl<S, X, U> ServedRun<S, X, U> for ReuseRun<'_>
where
    S: SavedScene<State: Clone + Send + Sync + 'static>,
    X: Clone + Send + Sync + 'static,
    U: Clone + Send + Sync + 'static,
{
    fn carry(&mut self, scene: &mut S) -> Result<(), ProtocolError> {
        let w = witness_of(scene)?;
        self.carried.merge(&w);
        Ok(())
    }

    fn can_restart(&self, observers: &Observers<'_, S>) -> bool {
        self.plan::<S, X, U>(observers).is_some()
    }

    fn restart(
        &mut self,
        scene: &mut S,
        observers: &mut Observers<'_, S>,
    ) -> Result<Option<(LoadingProgress<X>, U)>, ProtocolError> {
        let Some((t, kept)) = self.plan::<S, X, U>(observers) else {
            return Ok(None);
        };
        let tr = &self.store.trajectories[t];
        let last = &tr.stops[kept - 1];
        let (Some((state, p)), Some(stage), Some(start)) = (
            last.snapshot
                .downcast_ref::<(S::State, LoadingProgress<X>)>(),
            tr.stage.downcast_ref::<U>(),
            tr.start.downcast_ref::<S::State>(),
        ) else {
            return Ok(None);
        };
        if !observers.is_empty() {
            scene.restore_saved(start.clone())?;
            scene.scene_mut().reset_ledger();
            for o in observers.iter_mut() {
                o.observe(scene).map_err(|e| {
                    ProtocolError::Scene(mesodem_scene::SceneError::Observer {
                        step: 0,
                        message: e.to_string(),
                    })
                })?;
            }
        }
        scene.restore_saved(state.clone())?;
        let out = (p.clone(), stage.clone());
        self.restart_step = last.step;
        // this run's trajectory: the earlier one's up to the restart (its decisions are this
        // run's), then its own
        let mine = Trajectory {
            stride: tr.stride,
            before_loading: tr.before_loading,
            stage: tr.stage.clone(),
            start: tr.start.clone(),
            stops: tr.stops[..kept].to_vec(),
        };
        self.push(mine);
        Ok(Some(out))
    }

    fn record_from(&mut self, scene: &mut S, stage: &U) -> Result<(), ProtocolError> {
        let mut witness = witness_of(scene)?;
        witness.merge(&self.carried);
        let start: Arc<dyn Any + Send + Sync> = Arc::new(scene.saved_state());
        let stage: Arc<dyn Any + Send + Sync> = Arc::new(stage.clone());
        self.push(Trajectory {
            stride: 1,
            before_loading: Interval {
                under: self.strengths,
                witness,
            },
            stage,
            start,
            stops: Vec::new(),
        });
        Ok(())
    }

    fn skip(&mut self) {
        self.recording = None;
    }

    fn recorder(&mut self) -> &mut dyn Recorder<S, X> {
        self
    }
}

impl<S, X> Recorder<S, X> for ReuseRun<'_>
where
    S: SavedScene<State: Clone + Send + Sync + 'static>,
    X: Clone + Send + Sync + 'static,
{
    fn after_step(
        &mut self,
        k: u64,
        scene: &mut S,
        progress: &LoadingProgress<X>,
    ) -> Result<(), ProtocolError> {
        let Some(t) = self.recording else {
            return Ok(());
        };
        let every = self.store.every_steps * self.store.trajectories[t].stride;
        if k == 0 || !k.is_multiple_of(every) {
            return Ok(());
        }
        let witness = witness_of(scene)?;
        let snapshot: Arc<dyn Any + Send + Sync> =
            Arc::new((scene.saved_state(), progress.clone()));
        let tr = &mut self.store.trajectories[t];
        tr.stops.push(Arc::new(Stop {
            step: k,
            intervals: vec![Interval {
                under: self.strengths,
                witness,
            }],
            snapshot,
        }));
        if tr.stops.len() >= MAX_STOPS {
            tr.thin();
        }
        Ok(())
    }

    fn finish(&mut self, steps: u64) {
        let run = RunReuse {
            restart_step: self.restart_step,
            loading_steps: steps,
        };
        self.store.last = Some(run);
        let t = &mut self.store.totals;
        t.runs += 1;
        t.loading_steps += steps;
        t.reused_steps += self.restart_step;
    }
}
