//! Checkpoints of a decomposed run that do not know the rank count (issue 30, point 3;
//! docs/scale-out.md, "Implemented so far").
//!
//! [`DecomposedScene::checkpoint`] gathers the global state in global-id order: the
//! particles, every stateful disk–disk pair once (its owner of record's copy), the stateful
//! disk–wall pairs, the replicated DOF constraints with the owners' reactions, the walls' and
//! the loading's state, time, step, ledger, step stats and cracks. [`DecomposedScene::restore`]
//! cuts it into the restoring communicator's slabs or cells (its rank count and grid, which
//! need not be the writer's) and starts with a neighbour rebuild.
//!
//! Why the rebuild at restore changes no bit: the neighbour lists are a superset of the
//! contacts that can act before the next rebuild (the skin rule), a candidate pair out of reach
//! writes an exact zero slot, and an owned particle's sum starts from +0, so adding or leaving
//! out such a slot leaves its force unchanged; the partition changes nothing either (module
//! doc of [`crate::decomposition`]). So a run checkpointed on P ranks and resumed on Q, slabs
//! or cells on either side, gives bitwise the uninterrupted run's particles, forces, wall
//! reactions, ledger and cracks; only the rebuild count (bookkeeping) may differ.

use mesodem_contact::ContactLaw;
use mesodem_core::{Particles, Real, Vec2};
use mesodem_integrator::{Constraints, EnergyLedger, Reaction};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use super::decomposed_scene::{DecomposedCrack, Global};
use super::wire::{decode, encode};
use super::{DecomposedScene, RankComm, RankLaw, RankWalls};
use crate::{BodyForce, Loading, PartState, Scene, SceneError, StepStats, Walls};

/// Version of the [`DecomposedState`] layout written by this crate.
pub const DECOMPOSED_STATE_FORMAT: u32 = 1;

/// The global run-time state of a decomposed run, independent of its rank count (module
/// doc). Usually named through [`DecomposedStateOf`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DecomposedState<S, WS, WP, DP> {
    /// Layout version ([`DECOMPOSED_STATE_FORMAT`]).
    pub format: u32,
    /// Particles in global-id order, with the last step's forces.
    pub particles: Particles,
    /// Stateful disk–disk pairs `(body 1, body 2, state)`, body 1 the smaller id, increasing.
    pub contacts: Vec<(u32, u32, S)>,
    /// Stateful disk–wall pairs `(wall, particle, state)`, increasing.
    pub wall_contacts: Vec<(u32, u32, WS)>,
    /// DOF constraints in global ids.
    pub constraints: Constraints,
    /// Reactions of the constrained particles in the last step, by global id.
    pub reactions: Vec<(u32, Reaction)>,
    /// The walls' state.
    pub walls: WP,
    /// The loading's state.
    pub loading: DP,
    /// Velocity of each wall over the last step (m/s).
    pub wall_prev_velocity: Vec<Vec2>,
    /// Time step (s).
    pub dt: Real,
    /// Simulated time (s).
    pub time: Real,
    /// Steps taken.
    pub step: u64,
    /// Energy ledger since the decomposition.
    pub ledger: EnergyLedger,
    /// Figures of the last step.
    #[serde(rename = "report")]
    pub stats: StepStats,
    /// Every break since the decomposition, in [`DecomposedScene::gather_cracks`] order.
    pub cracks: Vec<DecomposedCrack>,
    /// Neighbour rebuilds so far.
    pub rebuilds: u64,
}

impl<S, WS, WP, DP> DecomposedState<S, WS, WP, DP> {
    /// The state without the partition's bookkeeping: the ranks that owned each break's
    /// particles cleared to 0 and the rebuild count to 0 (a restore adds one). What is left
    /// is the same bits for every rank count, restores or not.
    #[must_use]
    pub fn partition_free(mut self) -> Self {
        for c in &mut self.cracks {
            c.ranks = (0, 0);
        }
        self.rebuilds = 0;
        self
    }
}

/// The [`DecomposedState`] of a `DecomposedScene<L, W, _, _, D>`.
pub type DecomposedStateOf<L, W, D> = DecomposedState<
    <L as ContactLaw>::State,
    <<W as Walls>::Law as ContactLaw>::State,
    <W as PartState>::State,
    <D as PartState>::State,
>;

/// Concatenates every rank's list (collective).
fn gather_all<T: Serialize + DeserializeOwned, C: RankComm>(
    comm: &mut C,
    rank: usize,
    mine: &[T],
) -> Result<Vec<T>, SceneError> {
    let mut out = Vec::new();
    for bytes in comm.all_gather(&encode(rank, &mine)?)? {
        out.extend(decode::<Vec<T>>(rank, &bytes)?);
    }
    Ok(out)
}

impl<L: ContactLaw, W: Walls, G: BodyForce, C: RankComm, D: Loading>
    DecomposedScene<L, W, G, C, D>
{
    /// `true` on every rank when `flag` is `true` on any (collective): one decision for all
    /// ranks from a local one, such as a wall-clock checkpoint cadence or a failed write.
    pub fn any_rank(&mut self, flag: bool) -> Result<bool, SceneError> {
        let all = self.comm.all_gather(&[u8::from(flag)])?;
        Ok(all.iter().any(|b| b.first().is_some_and(|&x| x != 0)))
    }
}

impl<
    L: RankLaw,
    W: RankWalls + PartState,
    G: BodyForce + Clone,
    C: RankComm,
    D: Loading + Clone + PartState,
> DecomposedScene<L, W, G, C, D>
{
    /// The global state (collective; every rank gets the same bits, whatever the rank count).
    pub fn checkpoint(&mut self) -> Result<DecomposedStateOf<L, W, D>, SceneError> {
        let particles = self.gather_particles()?;
        let d = &self.contacts.disk;
        let mine: Vec<(u32, u32, L::State)> = d
            .stateful()
            .filter(|&(_, g, _)| self.owns(g.0))
            .map(|(_, g, s)| (g.0, g.1, s.clone()))
            .collect();
        let mut contacts = gather_all(&mut self.comm, self.rank, &mine)?;
        contacts.sort_by_key(|c| (c.0, c.1));
        let mine: Vec<(u32, u32, <W::Law as ContactLaw>::State)> = self
            .contacts
            .wall
            .iter()
            .filter_map(|p| p.state.clone().map(|s| (p.wall, p.gid, s)))
            .collect();
        let mut wall_contacts = gather_all(&mut self.comm, self.rank, &mine)?;
        wall_contacts.sort_by_key(|c| (c.0, c.1));
        let mut reactions = gather_all(&mut self.comm, self.rank, &self.reactions)?;
        reactions.sort_by_key(|r| r.0);
        let cracks = self.gather_cracks()?;
        Ok(DecomposedState {
            format: DECOMPOSED_STATE_FORMAT,
            particles,
            contacts,
            wall_contacts,
            constraints: self.constraints.clone(),
            reactions,
            walls: self.walls.state(),
            loading: self.loading.state(),
            wall_prev_velocity: self.wall_prev_velocity.clone(),
            dt: self.dt,
            time: self.time,
            step: self.step,
            ledger: self.ledger,
            stats: self.stats,
            cracks,
            rebuilds: self.rebuilds,
        })
    }

    /// This rank's part of `state` on `comm` (any rank count and grid), with the laws, walls' shapes,
    /// body force, loading's members and parameters of `scene`, the scene the checkpointed
    /// run was decomposed from, built the same way (collective only in its first step).
    ///
    /// Errors: [`SceneError::SnapshotFormat`]; [`SceneError::InvalidSnapshot`] for a state
    /// that does not fit `scene` (particle count or arrays, pair ids, constraints); the part
    /// restores' errors; those of [`DecomposedScene::new`].
    pub fn restore(
        scene: &Scene<L, W, G, D>,
        state: DecomposedStateOf<L, W, D>,
        comm: C,
    ) -> Result<Self, SceneError> {
        if state.format != DECOMPOSED_STATE_FORMAT {
            return Err(SceneError::SnapshotFormat {
                found: state.format,
                supported: DECOMPOSED_STATE_FORMAT,
            });
        }
        let n = scene.particles().len();
        let p = &state.particles;
        SceneError::check_count("particle count", p.len(), n)?;
        let invalid = |what, index| Err(SceneError::InvalidSnapshot { what, index });
        if !p.is_consistent() {
            return invalid(
                "particle arrays differ in length or hold non-finite values",
                0,
            );
        }
        let increasing = |a: (u32, u32), b: (u32, u32)| a < b;
        for (k, c) in state.contacts.iter().enumerate() {
            let prev = k
                .checked_sub(1)
                .map(|j| (state.contacts[j].0, state.contacts[j].1));
            if c.0 >= c.1 || c.1 as usize >= n || prev.is_some_and(|q| !increasing(q, (c.0, c.1))) {
                return invalid("contact pair out of range or order", k);
            }
        }
        let nw = scene.walls().count();
        for (k, c) in state.wall_contacts.iter().enumerate() {
            let prev = k
                .checked_sub(1)
                .map(|j| (state.wall_contacts[j].0, state.wall_contacts[j].1));
            if c.0 as usize >= nw
                || c.1 as usize >= n
                || prev.is_some_and(|q| !increasing(q, (c.0, c.1)))
            {
                return invalid("wall contact out of range or order", k);
            }
        }
        state.constraints.validate(n)?;
        mesodem_core::checks::in_closed("time step", state.dt, Real::MIN_POSITIVE, Real::MAX)?;
        mesodem_core::checks::finite("time", state.time)?;
        if let Some(k) = state
            .reactions
            .iter()
            .enumerate()
            .position(|(k, r)| r.0 as usize >= n || (k > 0 && state.reactions[k - 1].0 >= r.0))
        {
            return invalid("constraint reaction out of range or order", k);
        }
        SceneError::check_count("wall velocity count", state.wall_prev_velocity.len(), nw)?;
        let mut s = Self::assemble(
            scene,
            comm,
            Global {
                particles: &state.particles,
                contacts: state.contacts,
                wall_contacts: state.wall_contacts,
                constraints: state.constraints,
                wall_prev_velocity: state.wall_prev_velocity,
            },
        )?;
        s.walls.restore_state(state.walls)?;
        s.loading.restore_state(state.loading)?;
        let cells = &s.cells;
        let (rank, positions) = (s.rank, &state.particles.position);
        s.reactions = state
            .reactions
            .into_iter()
            .filter(|r| cells.owner(positions[r.0 as usize]) == rank)
            .collect();
        s.dt = state.dt;
        s.time = state.time;
        s.step = state.step;
        s.ledger = state.ledger;
        s.stats = state.stats;
        s.rebuilds = state.rebuilds;
        // the breaks so far are listed by rank 0 (gather_cracks keeps their order)
        if rank == 0 {
            s.cracks = state.cracks;
        }
        Ok(s)
    }
}
