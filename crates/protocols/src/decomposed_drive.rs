//! The loading loop of the plain protocols ([`crate::loading_loop`]) on a decomposed scene,
//! and the checkpoints of a decomposed run (issue 30; docs/scale-out.md, "Implemented so
//! far").
//!
//! * Every sample gathers the breaks, the particles in global-id order and the contact forces
//!   once each ([`DecomposedScene::gather_cracks`], [`DecomposedScene::gather_particles`],
//!   [`DecomposedScene::gather_contact_forces`]); the measurement, the peak and the stop rule
//!   are computed from those on every rank, in that order, so every rank takes the same
//!   decisions.
//! * A checkpoint is the file of [`crate::checkpoint`] with the decomposed scene's global
//!   state ([`DecomposedScene::checkpoint`], which does not know the rank count) in place of
//!   the plain scene's: every rank gathers it, rank 0 writes it, and a run on any rank count
//!   resumes from it (every rank reads the file, so the ranks need one file system). Its
//!   progress is the plain loop's [`LoadingProgress`]. The step cadence is the same on every
//!   rank; a wall-clock cadence is rank 0's clock, sent to the others (one all-gather a step).
//!   A plain run's checkpoint does not decode as a decomposed one, nor the reverse (a typed
//!   [`CheckpointError::Decode`](crate::CheckpointError::Decode)).

use mesodem_core::{Particles, Vec2};
use mesodem_scene::decomposition::{ContactForce, DecomposedStateOf, RankLaw, RankWalls};
use mesodem_scene::{BodyForce, DecomposedScene, Loading, PartState, RankComm, Scene};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::marker::PhantomData;

use crate::checkpoint::{Cadence, LoadingProgress};
use crate::checkpoint_layouts::SavedSample;
use crate::harness::{Checkpointer, Harness};
use crate::loading_loop::{Driven, Ramp, Sample, SampledAt, StopRule};
use crate::measurements::force_network_of;
use crate::{CheckpointError, ProtocolError, RunConfig, StopReason};

/// A decomposed run's result and the global state it ended in (gathered in global-id order,
/// the same bits on every rank and for every rank count; its `rebuilds` count is
/// bookkeeping, one more after a restore).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DecomposedRun<R, St> {
    /// The protocol's result, the plain run's type.
    pub result: R,
    /// The final particles, contact states, walls, ledger and breaks.
    pub state: St,
}

/// The gathered contacts as (body 1, body 2, force on body 2).
pub(crate) fn pairs(forces: &[ContactForce]) -> impl Iterator<Item = (usize, usize, Vec2)> + '_ {
    forces
        .iter()
        .map(|c| (c.particles.0 as usize, c.particles.1 as usize, c.force))
}

/// The checkpoint writer of one stage of a decomposed run (module doc).
pub(crate) struct RankCheckpoints<'a> {
    ck: &'a Checkpointer,
    cadence: Cadence,
}

impl<'a> RankCheckpoints<'a> {
    /// The writer of `harness`'s checkpoints, its clock started now; `None` without them.
    pub fn of(harness: &'a Harness) -> Option<Self> {
        let ck = harness.checkpointer()?;
        Some(Self {
            ck,
            cadence: ck.cadence(),
        })
    }
}

/// The checkpoint of `harness` to resume from, with a decomposed scene state (every rank
/// reads the file); `None` without one.
#[allow(clippy::type_complexity)]
pub(crate) fn load<L, W, D, X, U>(
    harness: &Harness,
) -> Result<
    Option<(
        &Checkpointer,
        crate::Checkpoint<DecomposedStateOf<L, W, D>, X, U>,
    )>,
    ProtocolError,
>
where
    L: RankLaw,
    W: RankWalls + PartState,
    D: Loading + PartState,
    X: SavedSample,
    U: Serialize + DeserializeOwned,
{
    let Some(ck) = harness.checkpointer() else {
        return Ok(None);
    };
    Ok(ck.load()?.map(|c| (ck, c)))
}

/// One rank's part of a decomposed run on a scene with parameters `L, W, G, C, D`: its
/// checkpoints (due, written, restored, checked) and its loading loop, under the bounds they
/// ask of those parameters, written once. A type without values: its functions are called as
/// `Rank::due(…)`, the parameters inferred from the scene.
pub(crate) struct Rank<L, W, G, C, D>(PhantomData<(L, W, G, C, D)>);

impl<L, W, G, C, D> Rank<L, W, G, C, D>
where
    L: RankLaw,
    W: RankWalls + PartState,
    G: BodyForce + Clone,
    C: RankComm,
    D: Loading + Clone + PartState,
{
    /// Whether a checkpoint of `ck` is due after step `k` of the stage, the same answer on
    /// every rank (collective when the cadence has a wall-clock part: rank 0's clock decides).
    pub fn due(
        ck: &mut RankCheckpoints<'_>,
        d: &mut DecomposedScene<L, W, G, C, D>,
        k: u64,
    ) -> Result<bool, ProtocolError> {
        let due = ck.cadence.due(k);
        if !ck.ck.timed() {
            return Ok(due);
        }
        Ok(d.any_rank(d.rank() == 0 && due)?)
    }

    /// Writes a checkpoint of `d`'s global state, `stage` and `progress` with `ck`
    /// (collective: every rank gathers, rank 0 writes; a failed write is an error on every
    /// rank).
    pub fn save<X: Serialize, U: Serialize>(
        ck: &RankCheckpoints<'_>,
        d: &mut DecomposedScene<L, W, G, C, D>,
        stage: &U,
        progress: Option<&LoadingProgress<X>>,
    ) -> Result<(), ProtocolError> {
        let state = d.checkpoint()?;
        let written = match d.rank() {
            0 => ck.ck.save(&state, stage, progress),
            _ => Ok(()),
        };
        if d.any_rank(written.is_err())? {
            return written.and(Err(ProtocolError::Io {
                path: ck.ck.path().display().to_string(),
                message: "rank 0 could not write the checkpoint".to_string(),
            }));
        }
        Ok(())
    }

    /// The decomposed scene of `scene`'s run restored from a checkpoint's `state` on `comm`'s
    /// ranks (any count), a state that does not fit being `ck`'s error.
    pub fn restore(
        ck: &Checkpointer,
        scene: &Scene<L, W, G, D>,
        state: DecomposedStateOf<L, W, D>,
        comm: C,
    ) -> Result<DecomposedScene<L, W, G, C, D>, ProtocolError> {
        DecomposedScene::restore(scene, state, comm)
            .map_err(|e| ck.error(CheckpointError::Scene(e)))
    }

    /// The loading stage to continue from a checkpoint's `progress`, checked against the
    /// restored `d` and the step cap (collective: it counts the breaks).
    pub fn check_progress<X>(
        ck: &Checkpointer,
        progress: Option<LoadingProgress<X>>,
        d: &mut DecomposedScene<L, W, G, C, D>,
        max_steps: u64,
    ) -> Result<LoadingProgress<X>, ProtocolError> {
        let cracks = d.gather_cracks()?.len() as u64;
        ck.check_progress_at(progress, d.step_count(), cracks, max_steps)
    }

    /// This rank's part of `scene` for a run whose checkpoint stage is `()` (compression,
    /// tension): restored, with its loading progress, from the run's checkpoint when there is
    /// one to resume (written on any rank count), else decomposed afresh. `scene` is dropped
    /// once its part is taken.
    #[allow(clippy::type_complexity)]
    pub fn decompose<X: SavedSample>(
        harness: &Harness,
        scene: Scene<L, W, G, D>,
        comm: C,
        max_steps: u64,
    ) -> Result<(DecomposedScene<L, W, G, C, D>, Option<LoadingProgress<X>>), ProtocolError> {
        Ok(match load::<L, W, D, X, ()>(harness)? {
            Some((ck, c)) => {
                let mut d = Self::restore(ck, &scene, c.scene, comm)?;
                let progress = Self::check_progress(ck, c.progress, &mut d, max_steps)?;
                (d, Some(progress))
            }
            None => (DecomposedScene::new(&scene, comm)?, None),
        })
    }

    /// The plain protocols' loading loop ([`crate::loading_loop`]'s `drive`, without observers
    /// or recorders) on a decomposed scene: `ramp` applies the speed fraction, `measure` takes a
    /// sample from the scene and the gathered particles and contact forces. With `resume` the
    /// loop continues after the checkpoint's step as the uninterrupted run would; with `save`
    /// it writes a checkpoint of its stage whenever the cadence says so. Collective.
    #[allow(clippy::too_many_arguments)]
    pub fn drive<X: Serialize, U: Serialize>(
        d: &mut DecomposedScene<L, W, G, C, D>,
        run: &RunConfig,
        rule: StopRule,
        resume: Option<LoadingProgress<X>>,
        mut save: Option<(RankCheckpoints<'_>, &U)>,
        mut ramp: Ramp<'_, DecomposedScene<L, W, G, C, D>>,
        mut measure: impl FnMut(
            &mut DecomposedScene<L, W, G, C, D>,
            &Particles,
            &[ContactForce],
        ) -> Result<Sample<X>, ProtocolError>,
    ) -> Result<Driven<X>, ProtocolError> {
        let resumed = resume.is_some();
        let mut pr = match resume {
            Some(p) => p,
            None => {
                d.reset_ledger();
                let cracks = d.gather_cracks()?.len() as u64;
                LoadingProgress::start(d.step_count(), d.time(), cracks)
            }
        };
        let mut stop = StopReason::MaxSteps;
        // a fresh run samples its initial state without a step; a resumed one steps first
        let mut step_first = resumed;
        loop {
            if step_first {
                let (t, dt) = (d.time() - pr.start_time, d.dt());
                ramp.before_step(d, t, dt)?;
                pr.steps += 1;
                d.step()?;
            }
            step_first = true;
            let k = pr.steps;
            let last = k == run.max_steps;
            if k.is_multiple_of(run.sample_every) || last {
                let cracks = d.gather_cracks()?;
                let fresh = cracks.get(pr.counted_cracks as usize..).unwrap_or_default();
                pr.count_breaks(fresh.iter().map(|c| c.crack.mode), cracks.len() as u64);
                let p = d.gather_particles()?;
                let forces = d.gather_contact_forces()?;
                let s = measure(d, &p, &forces)?;
                let at = SampledAt {
                    step: d.step_count() - pr.start_step,
                    time: d.time() - pr.start_time,
                    kinetic_energy: d.ledger().kinetic(),
                    stored_energy: d.ledger().stored(),
                };
                let network = || force_network_of(&p, pairs(&forces));
                if let Some(reason) = pr.record(&rule, s, at, network)? {
                    stop = reason;
                    break;
                }
            }
            if last {
                break;
            }
            if let Some((ck, stage)) = save.as_mut()
                && k > 0
                && Self::due(ck, d, k)?
            {
                Self::save(ck, d, *stage, Some(&pr))?;
            }
        }
        let start = pr.start_cracks as usize;
        let cracks = d
            .gather_cracks()?
            .into_iter()
            .skip(start)
            .map(|c| c.crack)
            .collect();
        let p = d.gather_particles()?;
        let network_final = force_network_of(&p, pairs(&d.gather_contact_forces()?));
        let steps = d.step_count() - pr.start_step;
        Ok(pr.finish(
            stop,
            run.max_steps,
            steps,
            d.dt(),
            cracks,
            network_final,
            d.ledger(),
        ))
    }
}
