//! Save and restore the complete run-time state of a scene (checkpoint and restart).
//!
//! A [`SceneState`] holds everything that decides the next steps: the particles, the DOF
//! constraints with their last reactions, both contact stores in storage order (candidate
//! pairs without a state included: the order fixes every floating-point sum) with the slots of
//! the last force pass, the walls' and the loading's own state, the neighbour-list bookkeeping
//! (reference positions, wall travel since the last rebuild, the rebuild flag and count), the
//! time step, time and step count, the energy ledger, the last step's stats and the crack list.
//!
//! It leaves out what the construction fixes (the contact laws, the body force, the integrator
//! and scene parameters, which it only compares) and what is rebuilt from what it holds (the
//! CSR adjacency, scratch buffers, the thread pool). Restoring into a scene built the same way
//! and stepping on gives bitwise the same trajectory as the scene the state was taken from, for
//! any thread count.

use mesodem_contact::ContactLaw;
use mesodem_core::{Particles, Real, Vec2};
use mesodem_integrator::{Constraints, EnergyLedger};
use serde::{Deserialize, Serialize};

use super::{Crack, Scene, SceneParams, StepStats};
use crate::contact_store::StoreState;
use crate::particle_order::ParticleOrder;
use crate::{BodyForce, Loading, PartState, SceneError, Walls};

/// Version of the [`SceneState`] layout written by this crate.
pub const SCENE_STATE_FORMAT: u32 = 1;

/// The run-time state of a scene with disk–disk contact states `S`, disk–wall states `WS`,
/// wall state `WP` and loading state `DP` (see the module docs for what it holds). Usually
/// named through [`SceneStateOf`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneState<S, WS, WP, DP> {
    /// Layout version ([`SCENE_STATE_FORMAT`]).
    pub format: u32,
    /// Particles: positions, velocities, rotations, spins, last forces, fixed properties.
    pub particles: Particles,
    /// DOF constraints and their reactions from the last step.
    pub constraints: Constraints,
    /// Scene parameters (compared on restore; the thread count is not).
    pub params: SceneParams,
    /// Time step (s).
    pub dt: Real,
    /// Simulated time (s).
    pub time: Real,
    /// Steps taken.
    pub step: u64,
    /// Disk–disk contact store in storage order.
    pub contacts: StoreState<S>,
    /// Disk–wall contact store in storage order; pairs are (wall, particle).
    pub wall_contacts: StoreState<WS>,
    /// The walls' state.
    pub walls: WP,
    /// The loading's state.
    pub loading: DP,
    /// Positions at the last neighbour rebuild (empty before the first).
    pub reference: Vec<Vec2>,
    /// Distance each wall travelled since the last rebuild (m).
    pub wall_travel: Vec<Real>,
    /// Velocity of each wall over the last step (m/s).
    pub wall_prev_velocity: Vec<Vec2>,
    /// Energy ledger.
    pub ledger: EnergyLedger,
    /// Figures of the last step.
    #[serde(rename = "report")]
    pub stats: StepStats,
    /// Every element broken so far.
    pub cracks: Vec<Crack>,
    /// Neighbour-list rebuilds so far.
    pub rebuilds: u64,
    /// `true` when the next step must rebuild the neighbour list.
    pub rebuild_pending: bool,
    /// The scene's storage order: the caller id of each internal particle (empty: the
    /// identity; a self-describing format-1 state written before the scene kept its own order
    /// reads as empty, which is what it was). Particles, constraints, contact pairs and reference positions above are in
    /// caller ids; the contact stores are in the storage order this fixes.
    #[serde(default)]
    pub storage_order: Vec<u32>,
    /// Locality baseline of the storage order (decides the next reorder).
    #[serde(default)]
    pub order_baseline: Real,
}

/// The [`SceneState`] of a `Scene<L, W, _, D>`.
pub type SceneStateOf<L, W, D> = SceneState<
    <L as ContactLaw>::State,
    <<W as Walls>::Law as ContactLaw>::State,
    <W as PartState>::State,
    <D as PartState>::State,
>;

fn all_finite(v: impl IntoIterator<Item = Real>) -> bool {
    v.into_iter().all(Real::is_finite)
}

fn same_bits(a: &[Real], b: &[Real]) -> Option<usize> {
    a.iter()
        .zip(b)
        .position(|(x, y)| x.to_bits() != y.to_bits())
}

impl<L, W, G, D> Scene<L, W, G, D>
where
    L: ContactLaw,
    W: Walls + PartState,
    G: BodyForce,
    D: Loading + PartState,
{
    /// The complete run-time state (a copy), to be saved and later given to
    /// [`Scene::restore`].
    #[must_use]
    pub fn snapshot(&self) -> SceneStateOf<L, W, D> {
        let particles = self.particles().clone();
        let n = particles.len();
        // particles added through `particles_mut` since the last step join at the end
        let mut storage_order = self.order.order().to_vec();
        storage_order.extend(storage_order.len() as u32..n as u32);
        let reference = if self.order.is_identity() || self.reference.len() != self.order.len() {
            self.reference.clone()
        } else {
            self.order.permute_positions(&self.reference, false)
        };
        SceneState {
            format: SCENE_STATE_FORMAT,
            particles,
            constraints: self.constraints.clone(),
            params: self.params,
            dt: self.dt,
            time: self.time,
            step: self.step,
            contacts: self.contacts.to_store_state(),
            wall_contacts: self.wall_contacts.to_store_state(),
            walls: self.walls.state(),
            loading: self.loading.state(),
            reference,
            wall_travel: self.wall_travel.clone(),
            wall_prev_velocity: self.wall_prev_velocity.clone(),
            ledger: self.ledger,
            stats: self.stats,
            cracks: self.cracks.clone(),
            rebuilds: self.rebuilds,
            rebuild_pending: self.dirty,
            storage_order,
            order_baseline: self.order.baseline,
        }
    }

    /// Continues from `state`, taken by [`Scene::snapshot`] of a scene built the same way:
    /// same particle count and fixed properties (thickness, radii, masses, inertias, phases,
    /// bitwise), same parameters except the thread count (kept from this scene), walls and
    /// loading of the same layout. Every index and length is checked first, so a corrupt
    /// state is a [`SceneError::SnapshotFormat`], [`SceneError::SnapshotMismatch`],
    /// [`SceneError::InvalidSnapshot`] or an integrator error, never a panic later; on error
    /// the scene is unchanged.
    pub fn restore(&mut self, state: SceneStateOf<L, W, D>) -> Result<(), SceneError> {
        self.check_state(&state)?;
        let SceneState {
            particles,
            constraints,
            dt,
            time,
            step,
            contacts,
            wall_contacts,
            walls,
            loading,
            reference,
            wall_travel,
            wall_prev_velocity,
            ledger,
            stats,
            cracks,
            rebuilds,
            rebuild_pending,
            storage_order,
            order_baseline,
            ..
        } = state;
        let n = particles.len();
        let nw = self.walls.count();
        let mut order = if storage_order.is_empty() {
            ParticleOrder::identity(n)
        } else {
            ParticleOrder::from_order(storage_order)
        };
        order.baseline = order_baseline;
        // stores are checked against a scratch copy first, so a failure leaves self unchanged
        let mut disk = crate::ContactStore::new();
        disk.restore(contacts, n, n, true, true, &order)?;
        let mut wall = crate::ContactStore::new();
        wall.restore(wall_contacts, n, nw, false, false, &order)?;
        let old_walls = self.walls.state();
        self.walls.restore_state(walls)?;
        if let Err(e) = self.loading.restore_state(loading) {
            // `old_walls` was taken from these walls, so it fits
            let _ = self.walls.restore_state(old_walls);
            return Err(e);
        }
        self.view_newer = false;
        self.invalidate_view();
        order.gather(&particles, &mut self.particles);
        self.reference = if order.is_identity() || reference.is_empty() {
            reference
        } else {
            order.permute_positions(&reference, true)
        };
        self.order = order;
        self.constraints = constraints;
        self.dt = dt;
        self.time = time;
        self.step = step;
        self.contacts = disk;
        self.wall_contacts = wall;
        self.wall_travel = wall_travel;
        self.wall_prev_velocity = wall_prev_velocity;
        self.ledger = ledger;
        self.stats = stats;
        self.cracks = cracks;
        self.rebuilds = rebuilds;
        self.dirty = rebuild_pending;
        if let Some(w) = &mut self.witness {
            // the decisions noted so far belong to the trajectory left
            w.total = mesodem_contact::StrengthWitness::default();
        }
        Ok(())
    }

    fn check_state(&self, s: &SceneStateOf<L, W, D>) -> Result<(), SceneError> {
        if s.format != SCENE_STATE_FORMAT {
            return Err(SceneError::SnapshotFormat {
                found: s.format,
                supported: SCENE_STATE_FORMAT,
            });
        }
        let mismatch = |what, snapshot: f64, scene: f64| {
            Err(SceneError::SnapshotMismatch {
                what,
                snapshot,
                scene,
            })
        };
        let invalid = |what, index| Err(SceneError::InvalidSnapshot { what, index });
        let (p, q) = (&s.particles, self.particles());
        let n = q.len();
        SceneError::check_count("particle count", p.len(), n)?;
        if !p.is_consistent() {
            return invalid(
                "particle arrays differ in length or hold non-finite values",
                0,
            );
        }
        if p.thickness.to_bits() != q.thickness.to_bits() {
            return mismatch("thickness", p.thickness, q.thickness);
        }
        for (what, a, b) in [
            (
                "particle radius differs from the scene's",
                &p.radius,
                &q.radius,
            ),
            ("particle mass differs from the scene's", &p.mass, &q.mass),
            (
                "particle inertia differs from the scene's",
                &p.inertia,
                &q.inertia,
            ),
        ] {
            if let Some(k) = same_bits(a, b) {
                return invalid(what, k);
            }
        }
        if let Some(k) = p.phase.iter().zip(&q.phase).position(|(a, b)| a != b) {
            return invalid("particle phase differs from the scene's", k);
        }
        if !all_finite(
            p.force
                .iter()
                .flat_map(|f| [f.x, f.y])
                .chain(p.torque.iter().copied()),
        ) {
            return invalid("non-finite particle force or torque", 0);
        }
        let (a, b) = (&s.params, &self.params);
        for (what, x, y) in [
            ("skin", a.skin, b.skin),
            ("contact range", a.contact_range, b.contact_range),
            (
                "kinetic runaway factor",
                a.kinetic_runaway,
                b.kinetic_runaway,
            ),
            (
                "local damping",
                a.integrator.damping.alpha(),
                b.integrator.damping.alpha(),
            ),
            (
                "max step displacement",
                a.integrator.guard.max_step_displacement,
                b.integrator.guard.max_step_displacement,
            ),
        ] {
            if x.to_bits() != y.to_bits() {
                return mismatch(what, x, y);
            }
        }
        if !(s.dt.is_finite() && s.dt > 0.0) {
            return invalid("time step must be finite and > 0", 0);
        }
        if !s.time.is_finite() {
            return invalid("non-finite time", 0);
        }
        s.constraints.validate(n)?;
        if !(s.storage_order.is_empty()
            || (s.storage_order.len() == n && ParticleOrder::is_permutation(&s.storage_order)))
        {
            return invalid("storage order is not a permutation of the particles", 0);
        }
        if !(s.order_baseline.is_finite() && s.order_baseline >= 0.0) {
            return invalid("storage order baseline must be finite and >= 0", 0);
        }
        if !(s.reference.is_empty() || s.reference.len() == n) {
            return mismatch("reference positions", s.reference.len() as f64, n as f64);
        }
        if !all_finite(s.reference.iter().flat_map(|x| [x.x, x.y])) {
            return invalid("non-finite reference position", 0);
        }
        let nw = self.walls.count();
        for (what, len) in [
            ("wall travel entries", s.wall_travel.len()),
            ("wall velocity entries", s.wall_prev_velocity.len()),
        ] {
            SceneError::check_count(what, len, nw)?;
        }
        if !all_finite(
            s.wall_travel
                .iter()
                .copied()
                .chain(s.wall_prev_velocity.iter().flat_map(|v| [v.x, v.y])),
        ) {
            return invalid("non-finite wall travel or velocity", 0);
        }
        let l = &s.ledger;
        if !all_finite([
            l.kinetic(),
            l.stored(),
            l.reference(),
            l.boundary_work(),
            l.body_work(),
            l.damping_dissipation(),
            l.friction_dissipation(),
            l.breakage_dissipation(),
        ]) {
            return invalid("non-finite energy ledger", 0);
        }
        Ok(())
    }
}
