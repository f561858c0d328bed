//! [`DecomposedScene`]: one rank's part of a scene split into slabs or cells, built from a
//! plain [`Scene`], with its accessors. The step is in `decomposed_step`, the neighbour
//! rebuild (migration, ghost lists) in `decomposed_rebuild`, the collective gathers of the
//! results in `decomposed_gathers`.

use std::ops::Range;
use std::sync::Arc;

use mesodem_contact::ContactLaw;
use mesodem_core::{Particles, Real, Vec2};
use mesodem_integrator::{Constraints, EnergyLedger, Integrator, Reaction};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use super::ghost_layer::GhostRule;
use super::grid_comm::check_grid;
use super::rank_contacts::{ABSENT, RankContacts, WallPair};
use super::wire::ParticleRecord;
use super::{Cells, RankComm, Slabs, ThreadComm};
use crate::scene::worker_pool;
use crate::{
    AppliedLoads, BodyForce, Crack, Loading, NeighbourGrid, Scene, SceneError, SceneParams,
    StepStats, Walls,
};

/// A contact law a decomposed scene can run: cloned onto every rank, its contact states sent
/// between ranks. Every cloneable law with serializable states is one.
pub trait RankLaw: ContactLaw<State: Serialize + DeserializeOwned> + Clone {}

impl<L: ContactLaw<State: Serialize + DeserializeOwned> + Clone> RankLaw for L {}

/// Walls a decomposed scene can run: cloned onto every rank, their contacts' states sent
/// between ranks. Every cloneable wall set whose law has serializable states is one.
pub trait RankWalls: Walls<Law: ContactLaw<State: Serialize + DeserializeOwned>> + Clone {}

impl<W: Walls<Law: ContactLaw<State: Serialize + DeserializeOwned>> + Clone> RankWalls for W {}

/// The force on body 2 of one disk–disk contact ([`DecomposedScene::gather_contact_forces`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContactForce {
    /// Global ids of body 1 and body 2 (body 1 the smaller).
    pub particles: (u32, u32),
    /// Force on body 2 (N).
    pub force: Vec2,
}

/// A break counted by its owner of record (the rank owning the lower-id particle), with the
/// ranks that owned its two particles when it broke.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DecomposedCrack {
    /// The break, in global ids (as [`Scene::cracks`] lists it).
    pub crack: Crack,
    /// The ranks owning body 1 and body 2 at that step.
    pub ranks: (u32, u32),
}

/// The global state a decomposition starts from: particles in global-id order, the
/// stateful disk–disk pairs `(a, b, state)` (a < b, increasing), the stateful disk–wall pairs
/// `(wall, particle, state)`, the DOF constraints and the walls' velocities over the last step.
pub(super) struct Global<'a, S, WS> {
    pub particles: &'a Particles,
    pub contacts: Vec<(u32, u32, S)>,
    pub wall_contacts: Vec<(u32, u32, WS)>,
    pub constraints: Constraints,
    pub wall_prev_velocity: Vec<Vec2>,
}

/// One rank's part of a scene decomposed into slabs along x or a grid of cells (module doc of
/// [`crate::decomposition`]): the particles it owns, the ghosts it holds of its neighbours',
/// their contacts, and a replica of the walls and the body force.
///
/// Every rank builds it from the same [`Scene`] ([`DecomposedScene::new`]) and steps it in
/// lock-step with the others ([`DecomposedScene::step`] is collective). The walls, the energy
/// ledger and the step stats are the same bits on every rank; particle results are gathered
/// with [`DecomposedScene::gather_particles`]. For any rank count the particles, forces, wall
/// reactions, ledger and cracks are bitwise those of one rank.
pub struct DecomposedScene<
    L: ContactLaw,
    W: Walls = (),
    G: BodyForce = (),
    C: RankComm = ThreadComm,
    D: Loading = (),
> {
    pub(super) comm: C,
    pub(super) rank: usize,
    /// The domains of the ranks.
    pub(super) cells: Cells,
    pub(super) rule: GhostRule,
    pub(super) law: L,
    pub(super) walls: W,
    pub(super) gravity: G,
    /// The loading (grips), replicated: every rank sets the same constraints.
    pub(super) loading: D,
    /// DOF constraints in global ids, replicated (the reactions are not: see `reactions`).
    pub(super) constraints: Constraints,
    /// Reactions of the owned constrained particles in the last step, by global id.
    pub(super) reactions: Vec<(u32, Reaction)>,
    /// Scratch for the loading's applied loads (refused when any).
    pub(super) applied: AppliedLoads,
    pub(super) integrator: Integrator,
    pub(super) params: SceneParams,
    pub(super) pool: Option<Arc<rayon::ThreadPool>>,
    pub(super) dt: Real,
    pub(super) time: Real,
    pub(super) step: u64,
    /// Particles of the whole specimen.
    pub(super) global_count: usize,
    /// Owned particles (local 0..n_own, in increasing global id), then the ghosts of each
    /// neighbour in turn (in increasing rank), in the order the neighbour sends them.
    pub(super) local: Particles,
    /// Global id of each local particle.
    pub(super) gid: Vec<u32>,
    /// The rank owning each local particle.
    pub(super) home: Vec<u32>,
    pub(super) n_own: usize,
    /// Global id → local index ([`ABSENT`] when not on this rank).
    pub(super) local_of: Vec<u32>,
    /// Neighbours, face and corner, in increasing rank ([`Cells::neighbours`]).
    pub(super) neighbours: Vec<usize>,
    /// Per neighbour: the owned particles (local indices) it holds as ghosts.
    pub(super) send_lists: Vec<Vec<u32>>,
    /// Per neighbour: where its ghosts sit among the local particles.
    pub(super) ghost_ranges: Vec<Range<usize>>,
    /// Owners of non-owned particles that stateful pairs refer to, known at construction
    /// (global id, rank), for the first rebuild.
    pub(super) initial_foreign: Vec<(u32, u32)>,
    pub(super) contacts: RankContacts<L::State, <W::Law as ContactLaw>::State>,
    pub(super) grid: NeighbourGrid,
    pub(super) candidates: Vec<(u32, u32)>,
    /// Positions of the owned particles at the last rebuild.
    pub(super) reference: Vec<Vec2>,
    pub(super) wall_travel: Vec<Real>,
    pub(super) wall_prev_velocity: Vec<Vec2>,
    pub(super) rebuild_pending: bool,
    pub(super) ledger: EnergyLedger,
    pub(super) stats: StepStats,
    /// The breaks this rank is owner of record of.
    pub(super) cracks: Vec<DecomposedCrack>,
    pub(super) rebuilds: u64,
    /// Particles this rank received from its neighbours so far.
    pub(super) arrivals: u64,
}

impl<L: RankLaw, W: RankWalls, G: BodyForce + Clone, C: RankComm, D: Loading + Clone>
    DecomposedScene<L, W, G, C, D>
{
    /// This rank's part of `scene`, split into the grid of `comm` ([`RankComm::grid`]):
    /// `comm.ranks()` slabs of equal particle counts ([`Slabs::equal_counts`]) for a plain
    /// communicator, Pₓ × P_y cells ([`Cells::equal_counts`]) for a [`super::GridComm`];
    /// every rank must call it with the same scene. The particles'
    /// ids in `scene` are their global ids. The decomposed run takes over the scene's
    /// particles, contact states, DOF constraints, walls, body force, loading, parameters,
    /// time step, time and step count; it starts a fresh energy ledger and crack list.
    ///
    /// Errors: [`SceneError::RankCount`], [`SceneError::EmptySlab`],
    /// [`SceneError::SlabTooNarrow`] (an interior slab narrower than 2 R_max + range + skin);
    /// for cells [`SceneError::CellGrid`] (a grid that is not one cell per rank),
    /// [`SceneError::EmptyCell`], [`SceneError::CellTooNarrow`] (an interior column or row
    /// narrower than the same reach).
    pub fn new(scene: &Scene<L, W, G, D>, comm: C) -> Result<Self, SceneError> {
        Self::assemble(
            scene,
            comm,
            Global {
                particles: scene.particles(),
                contacts: scene.contacts().to_states(),
                wall_contacts: scene.wall_contacts().to_states(),
                constraints: scene.constraints().clone(),
                wall_prev_velocity: scene.wall_prev_velocity().to_vec(),
            },
        )
    }

    /// This rank's part of the global state `g`, with the law, walls, body force, loading
    /// and parameters of `scene`.
    pub(super) fn assemble(
        scene: &Scene<L, W, G, D>,
        comm: C,
        g: Global<'_, L::State, <W::Law as ContactLaw>::State>,
    ) -> Result<Self, SceneError> {
        let (rank, ranks) = (comm.rank(), comm.ranks());
        if rank >= ranks {
            return Err(SceneError::RankCount {
                ranks,
                limit: rank + 1,
                reason: "the communicator's size must exceed this rank's index",
            });
        }
        let all = g.particles;
        let n = all.len();
        if let Some(&last) = g.constraints.ids().last()
            && last as usize >= n
        {
            return Err(SceneError::UnknownParticle {
                particle: mesodem_core::ParticleId(last),
                count: n,
            });
        }
        let grid = comm.grid();
        check_grid(grid, ranks)?;
        let cells = Cells::equal_counts(&all.position, grid)?;
        let params = *scene.params();
        let r_max = all.radius.iter().fold(0.0, |m: Real, &r| m.max(r));
        let rule = GhostRule {
            r_max,
            margin: params.skin + params.contact_range,
        };
        cells.check_width(rule.reach())?;
        let owner = |g: u32| cells.owner(all.position[g as usize]);
        let mut local = Particles::new(all.thickness);
        let mut gid = Vec::new();
        for g in 0..n as u32 {
            if owner(g) == rank {
                ParticleRecord::of(all, g as usize, g).push_to(&mut local);
                gid.push(g);
            }
        }
        let n_own = gid.len();
        let mut contacts = RankContacts::default();
        let mut foreign = Vec::new();
        for (a, b, state) in g.contacts {
            let (oa, ob) = (owner(a), owner(b));
            if oa != rank && ob != rank {
                continue;
            }
            for (g, o) in [(a, oa), (b, ob)] {
                if o != rank {
                    foreign.push((g, o as u32));
                }
            }
            contacts.disk.push((a, b), Some(state));
        }
        foreign.sort_unstable();
        foreign.dedup();
        for (wall, g, state) in g.wall_contacts {
            if owner(g) == rank {
                contacts.wall.push(WallPair {
                    gid: g,
                    wall,
                    local: ABSENT,
                    state: Some(state),
                    slot: crate::ContactSlot::default(),
                });
            }
        }
        contacts.wall.sort_by_key(|p| (p.gid, p.wall));
        let neighbours = cells.neighbours(rank);
        let walls = scene.walls().clone();
        let nw = walls.count();
        let mut local_of = vec![ABSENT; n];
        for (k, &g) in gid.iter().enumerate() {
            local_of[g as usize] = k as u32;
        }
        let reactions = g
            .constraints
            .iter()
            .filter(|(id, _, _)| owner(id.0) == rank)
            .map(|(id, _, r)| (id.0, r))
            .collect();
        let mut s = Self {
            comm,
            rank,
            cells,
            rule,
            law: scene.law().clone(),
            walls,
            gravity: scene.gravity().clone(),
            loading: scene.loading().clone(),
            constraints: g.constraints,
            reactions,
            applied: AppliedLoads::default(),
            integrator: Integrator::new(params.integrator)?,
            params,
            pool: None,
            dt: scene.dt(),
            time: scene.time(),
            step: scene.step_count(),
            global_count: n,
            home: vec![rank as u32; n_own],
            local,
            gid,
            n_own,
            local_of,
            send_lists: vec![Vec::new(); neighbours.len()],
            ghost_ranges: vec![n_own..n_own; neighbours.len()],
            neighbours,
            initial_foreign: foreign,
            contacts,
            grid: NeighbourGrid::new(),
            candidates: Vec::new(),
            reference: Vec::new(),
            wall_travel: vec![0.0; nw],
            wall_prev_velocity: g.wall_prev_velocity,
            rebuild_pending: true,
            ledger: EnergyLedger::new(),
            stats: StepStats::default(),
            cracks: Vec::new(),
            rebuilds: 0,
            arrivals: 0,
        };
        s.set_threads(params.threads)?;
        Ok(s)
    }
}

impl<L: ContactLaw, W: Walls, G: BodyForce, C: RankComm, D: Loading>
    DecomposedScene<L, W, G, C, D>
{
    /// This rank.
    pub fn rank(&self) -> usize {
        self.rank
    }

    /// Number of ranks.
    pub fn ranks(&self) -> usize {
        self.cells.ranks()
    }

    /// The columns of the grid: the slabs along x when it has one row.
    pub fn slabs(&self) -> &Slabs {
        self.cells.columns()
    }

    /// The domains of the ranks (slabs are the grid of one row).
    pub fn cells(&self) -> &Cells {
        &self.cells
    }

    /// This rank's neighbours, face and corner, in increasing rank.
    pub fn neighbours(&self) -> &[usize] {
        &self.neighbours
    }

    /// Particles of the whole specimen.
    pub fn global_count(&self) -> usize {
        self.global_count
    }

    /// This rank's particles: the owned ones first ([`DecomposedScene::owned_count`] of them,
    /// in increasing global id), then the ghosts. A ghost's force is not its owner's.
    pub fn local_particles(&self) -> &Particles {
        &self.local
    }

    /// Global id of each of [`DecomposedScene::local_particles`].
    pub fn local_ids(&self) -> &[u32] {
        &self.gid
    }

    /// `true` when this rank owns global particle `g` (the owner of record of the pairs
    /// whose body 1 it is).
    pub(super) fn owns(&self, g: u32) -> bool {
        self.local_of
            .get(g as usize)
            .is_some_and(|&l| (l as usize) < self.n_own)
    }

    /// Particles this rank owns.
    pub fn owned_count(&self) -> usize {
        self.n_own
    }

    /// Ghosts this rank holds.
    pub fn ghost_count(&self) -> usize {
        self.local.len() - self.n_own
    }

    /// The ghosts this rank holds of each neighbour since the last rebuild: `(neighbour,
    /// ghosts)`, in increasing rank (empty before the first step).
    pub fn ghost_counts(&self) -> Vec<(usize, usize)> {
        self.neighbours
            .iter()
            .zip(&self.ghost_ranges)
            .map(|(&q, r)| (q, r.len()))
            .collect()
    }

    /// Particles this rank has received from its neighbours at rebuilds so far.
    pub fn arrivals(&self) -> u64 {
        self.arrivals
    }

    /// The contact law.
    pub fn law(&self) -> &L {
        &self.law
    }

    /// The walls, with the reactions of the last step reduced over all ranks (the same on
    /// every rank).
    pub fn walls(&self) -> &W {
        &self.walls
    }

    /// Mutable walls (velocities); forces a neighbour rebuild. Every rank must make the same
    /// change before the same step.
    pub fn walls_mut(&mut self) -> &mut W {
        self.rebuild_pending = true;
        &mut self.walls
    }

    /// The body force.
    pub fn gravity(&self) -> &G {
        &self.gravity
    }

    /// The loading (grips), the same on every rank.
    pub fn loading(&self) -> &D {
        &self.loading
    }

    /// Mutable loading (grip velocities). Every rank must make the same change before the
    /// same step.
    pub fn loading_mut(&mut self) -> &mut D {
        &mut self.loading
    }

    /// The DOF constraints in global ids, the same on every rank; their reactions are those
    /// of the decomposition's start ([`DecomposedScene::total_reaction`] gives the current
    /// ones).
    pub fn constraints(&self) -> &Constraints {
        &self.constraints
    }

    /// Energy ledger since the decomposition or the last [`DecomposedScene::reset_ledger`]
    /// (the same on every rank).
    pub fn ledger(&self) -> &EnergyLedger {
        &self.ledger
    }

    /// Starts the energy ledger afresh, as [`Scene::reset_ledger`]. Every rank must call it
    /// before the same step.
    pub fn reset_ledger(&mut self) {
        self.ledger.reset();
    }

    /// Figures of the last step (the same on every rank).
    pub fn stats(&self) -> &StepStats {
        &self.stats
    }

    /// The breaks this rank is owner of record of, in the order found
    /// ([`DecomposedScene::gather_cracks`] collects all of them).
    pub fn cracks(&self) -> &[DecomposedCrack] {
        &self.cracks
    }

    /// Steps taken (including the scene's before the decomposition).
    pub fn step_count(&self) -> u64 {
        self.step
    }

    /// Simulated time (s).
    pub fn time(&self) -> Real {
        self.time
    }

    /// Time step (s).
    pub fn dt(&self) -> Real {
        self.dt
    }

    /// Neighbour rebuilds so far (the same on every rank).
    pub fn rebuilds(&self) -> u64 {
        self.rebuilds
    }

    /// Run-time parameters (those of the scene it was built from).
    pub fn params(&self) -> &SceneParams {
        &self.params
    }

    /// The communicator, this rank's part given up (to decompose another scene on the same
    /// ranks).
    pub fn into_comm(self) -> C {
        self.comm
    }

    /// Sets this rank's worker-thread count (1 runs without rayon); results do not depend
    /// on it.
    pub fn set_threads(&mut self, threads: usize) -> Result<(), SceneError> {
        self.pool = worker_pool(threads)?;
        self.params.threads = threads;
        Ok(())
    }
}

impl<L: ContactLaw, WL: ContactLaw, G: BodyForce, C: RankComm, D: Loading>
    DecomposedScene<L, crate::WallSet<WL>, G, C, D>
{
    /// Sets the velocity of wall `id` (m/s) without forcing a neighbour rebuild, as
    /// [`Scene::set_wall_velocity`] does (the walls' travel triggers one when needed). Every
    /// rank must make the same change before the same step.
    pub fn set_wall_velocity(
        &mut self,
        id: mesodem_core::WallId,
        velocity: Vec2,
    ) -> Result<(), SceneError> {
        self.walls.set_velocity(id, velocity)
    }
}
