//! The scene: particles, a contact law, the contact store and neighbour grid, and the optional
//! walls, body force and loading, stepped deterministically in parallel.
//!
//! One job per file: `params` (run-time parameters), `builder` (building and
//! validating), `neighbours` (contact detection), `stiffness` (stable time step), `step` (one
//! step), `balance` (runs and the balanced-state solve), `caller_order` (the caller's view of
//! the reordered particles) and `snapshot` (save and restore).

use mesodem_contact::{ContactLaw, StrengthWitness};
use mesodem_core::checks::in_closed;
use mesodem_core::{Particles, Real, Vec2, WallId};
use mesodem_integrator::{Constraints, EnergyLedger, Integrator, PartialSums};

use crate::contact_store::ContactStore;
use crate::force_pass::{ChunkWitness, ContactSums};
use crate::particle_order::ParticleOrder;
use crate::{AppliedLoads, BodyForce, Loading, NeighbourGrid, SceneError, WallSet, Walls};

mod balance;
mod builder;
mod caller_order;
mod neighbours;
mod params;
mod snapshot;
pub(crate) mod step;
mod stiffness;

pub use balance::BalanceOutcome;
pub use builder::SceneBuilder;
pub(crate) use params::worker_pool;
pub use params::{BalanceParams, SceneParams};
pub use snapshot::{SCENE_STATE_FORMAT, SceneState, SceneStateOf};
pub use step::{Crack, StepStats};

/// Particles + contact law `L` + contact store + neighbour grid, with optional walls `W`, body
/// force `G` and loading `D`; `()` means absent and costs nothing.
///
/// The scene stores its particles in its own order, along a Morton curve, and reorders them
/// when that order has decayed (see [`crate::particle_order`]). Every public API speaks in
/// the caller's ids: [`Scene::particles`], the contact stores, constraints, loads, cracks,
/// snapshots and errors.
pub struct Scene<L: ContactLaw, W: Walls = (), G: BodyForce = (), D: Loading = ()> {
    /// Particles in the internal order.
    particles: Particles,
    /// Internal ↔ caller permutation.
    order: ParticleOrder,
    /// The particles in caller order, built on demand when the order is not the identity.
    view: std::sync::OnceLock<Particles>,
    /// The last view's buffers, reused by the next.
    spare: std::sync::Mutex<Particles>,
    /// `view` was handed out mutably and is newer than `particles`.
    view_newer: bool,
    /// `constraints` in internal ids (when the order is not the identity) and its scratch.
    work_constraints: Constraints,
    remap_scratch: Vec<(u32, u32)>,
    law: L,
    walls: W,
    gravity: G,
    loading: D,
    constraints: Constraints,
    integrator: Integrator,
    params: SceneParams,
    pool: Option<std::sync::Arc<rayon::ThreadPool>>,
    dt: Real,
    time: Real,
    step: u64,
    contacts: ContactStore<L::State>,
    wall_contacts: ContactStore<<W::Law as ContactLaw>::State>,
    grid: NeighbourGrid,
    candidates: Vec<(u32, u32)>,
    reference: Vec<Vec2>,
    wall_travel: Vec<Real>,
    wall_prev_velocity: Vec<Vec2>,
    wall_reaction: Vec<(Vec2, Real)>,
    chunk_sums: Vec<ContactSums>,
    /// The strength-dependent decisions noted since the last [`Scene::take_witness`], while
    /// witnessing ([`Scene::witness_strengths`]).
    witness: Option<ChunkWitness>,
    integrator_sums: Vec<PartialSums>,
    applied: AppliedLoads,
    applied_before: Vec<(Vec2, Real)>,
    ledger: EnergyLedger,
    stats: StepStats,
    cracks: Vec<Crack>,
    rebuilds: u64,
    dirty: bool,
}

/// Any scene, as one bound: a helper generic over `S: SceneParts` takes `&mut S` and reaches
/// the scene through [`SceneParts::scene_mut`], instead of repeating the four bounds
/// `L: ContactLaw, W: Walls, G: BodyForce, D: Loading` of [`Scene`]'s law and parts.
pub trait SceneParts {
    /// The contact law.
    type L: ContactLaw;
    /// The walls (`()`: none).
    type W: Walls;
    /// The body force (`()`: none).
    type G: BodyForce;
    /// The loading (`()`: none).
    type D: Loading;
    /// The scene.
    fn scene(&self) -> &Scene<Self::L, Self::W, Self::G, Self::D>;
    /// The scene, mutable.
    fn scene_mut(&mut self) -> &mut Scene<Self::L, Self::W, Self::G, Self::D>;
}

impl<L: ContactLaw, W: Walls, G: BodyForce, D: Loading> SceneParts for Scene<L, W, G, D> {
    type L = L;
    type W = W;
    type G = G;
    type D = D;
    fn scene(&self) -> &Self {
        self
    }
    fn scene_mut(&mut self) -> &mut Self {
        self
    }
}

impl<L: ContactLaw, WL: ContactLaw, G: BodyForce, D: Loading> Scene<L, WallSet<WL>, G, D> {
    /// Sets the velocity of wall `id` (m/s) without forcing a neighbour rebuild: the walls'
    /// travel since the last rebuild already triggers one when needed (a loading ramp changes
    /// the speed every step).
    pub fn set_wall_velocity(&mut self, id: WallId, velocity: Vec2) -> Result<(), SceneError> {
        self.walls.set_velocity(id, velocity)
    }
}

impl<L: ContactLaw, W: Walls, G: BodyForce, D: Loading> Scene<L, W, G, D> {
    // ---------------------------------------------------------------- accessors

    /// Starts (`true`) or stops noting the strength-dependent decisions of the disk–disk
    /// contact updates ([`ContactLaw::respond_witnessed`]; the walls' law is not witnessed).
    /// Noting changes no result; without it the contact pass is the plain one.
    pub fn witness_strengths(&mut self, on: bool) {
        match (on, self.witness.is_some()) {
            (true, false) => self.witness = Some(ChunkWitness::default()),
            (false, true) => self.witness = None,
            _ => {}
        }
    }

    /// The decisions noted since witnessing started, the last take or the last restore, and
    /// a fresh start; `None` when not witnessing.
    pub fn take_witness(&mut self) -> Option<StrengthWitness> {
        self.witness.as_mut().map(|w| std::mem::take(&mut w.total))
    }

    /// The contact law.
    pub fn law(&self) -> &L {
        &self.law
    }

    /// The walls.
    pub fn walls(&self) -> &W {
        &self.walls
    }

    /// Mutable walls (velocities). Forces a neighbour rebuild.
    pub fn walls_mut(&mut self) -> &mut W {
        self.dirty = true;
        &mut self.walls
    }

    /// The body force.
    pub fn gravity(&self) -> &G {
        &self.gravity
    }

    /// The loading.
    pub fn loading(&self) -> &D {
        &self.loading
    }

    /// Mutable loading.
    pub fn loading_mut(&mut self) -> &mut D {
        &mut self.loading
    }

    /// DOF constraints and their reactions from the last step.
    pub fn constraints(&self) -> &Constraints {
        &self.constraints
    }

    /// Mutable DOF constraints.
    pub fn constraints_mut(&mut self) -> &mut Constraints {
        &mut self.constraints
    }

    /// Disk–disk contacts (pairs, states, last slots).
    pub fn contacts(&self) -> &ContactStore<L::State> {
        &self.contacts
    }

    /// Disk–wall contacts; pairs are (wall, particle).
    pub fn wall_contacts(&self) -> &ContactStore<<W::Law as ContactLaw>::State> {
        &self.wall_contacts
    }

    /// Energy ledger since the build or the last [`Scene::reset_ledger`].
    pub fn ledger(&self) -> &EnergyLedger {
        &self.ledger
    }

    /// Restarts the ledger at the next step.
    pub fn reset_ledger(&mut self) {
        self.ledger.reset();
    }

    /// Figures of the last step (balanced ratio, mean forces, counts).
    pub fn stats(&self) -> &StepStats {
        &self.stats
    }

    /// Every element broken so far, in the order found (step, then store order).
    pub fn cracks(&self) -> &[Crack] {
        &self.cracks
    }

    /// Steps taken.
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

    /// Velocity of each wall over the last step (the first half of the next step's wall
    /// work), for the decomposed scene built from this one.
    pub(crate) fn wall_prev_velocity(&self) -> &[Vec2] {
        &self.wall_prev_velocity
    }

    /// Neighbour-list rebuilds so far.
    pub fn rebuilds(&self) -> u64 {
        self.rebuilds
    }

    /// Run-time parameters.
    pub fn params(&self) -> &SceneParams {
        &self.params
    }

    /// Worker threads.
    pub fn threads(&self) -> usize {
        self.params.threads
    }

    /// Sets the worker-thread count (1 runs without rayon); results do not depend on it.
    pub fn set_threads(&mut self, threads: usize) -> Result<(), SceneError> {
        self.pool = worker_pool(threads)?;
        self.params.threads = threads;
        Ok(())
    }

    /// Sets the time step (s, finite and > 0).
    pub fn set_time_step(&mut self, dt: Real) -> Result<(), SceneError> {
        self.dt = in_closed("time step", dt, f64::MIN_POSITIVE, f64::MAX)?;
        Ok(())
    }
}
