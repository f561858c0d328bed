//! The scene: particles, a contact law, the contact store and neighbour grid, and the optional
//! walls, body force and loading, stepped deterministically in parallel.

use mesodem_contact::{BreakMode, ContactKinematics, ContactLaw, InstallBond};
use mesodem_core::{ParticleId, Particles, Real, Vec2, WallId};
use mesodem_integrator::{
    Constraints, DofStiffness, EnergyLedger, INTEGRATOR_CHUNK, Integrator, IntegratorError,
    IntegratorParams, PartialSums, ParticleChunk, StepSums, TimeStepParams, WorkSums,
    stable_time_step,
};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::contact_store::{ContactSlot, ContactStore};
use crate::error::in_closed;
use crate::force_pass::{self, ContactSums, advance_contact, disk};
use crate::particle_order::{MIN_PARTICLES, ParticleOrder};
use crate::walls::moment_about;
use crate::{
    AppliedLoads, BodyForce, Loading, NeighbourGrid, Observer, SceneError, WallSet, Walls,
};

mod caller_order;
mod snapshot;

pub use snapshot::{PartState, SCENE_STATE_FORMAT, SceneState, SceneStateOf};

/// Run-time parameters of a scene.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SceneParams {
    /// Verlet skin (m), ≥ 0: candidate pairs are those within R_i + R_j + range + skin; the
    /// list is rebuilt when a particle (or wall) has moved more than skin/2.
    pub skin: Real,
    /// Detection range (m), ≥ 0: a contact forms when its gap ≤ range and is deleted when its
    /// gap > range and the law says it no longer persists.
    pub contact_range: Real,
    /// Worker threads (1 runs on the calling thread, without rayon).
    pub threads: usize,
    /// Integrator parameters (local damping, guard).
    pub integrator: IntegratorParams,
    /// Runaway guard: the run fails when the kinetic energy exceeds this factor times the
    /// energy put in (|K + U|_ref + |W_boundary| + |W_body|). `f64::INFINITY` disables it.
    pub kinetic_runaway: Real,
}

impl Default for SceneParams {
    fn default() -> Self {
        Self {
            skin: 0.0,
            contact_range: 0.0,
            threads: 1,
            integrator: IntegratorParams::default(),
            kinetic_runaway: 100.0,
        }
    }
}

/// Balanced-state solve parameters (flat-joint note §B.6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BalanceParams {
    /// Tolerance on the balanced ratio (default 1e-5, Yang et al. 2026).
    pub tol: Real,
    /// Cycle cap (default 1,000,000); reaching it is [`SceneError::NotBalanced`].
    pub max_cycles: u64,
}

impl Default for BalanceParams {
    fn default() -> Self {
        Self {
            tol: 1e-5,
            max_cycles: 1_000_000,
        }
    }
}

impl BalanceParams {
    /// Validated parameters.
    pub fn new(tol: Real, max_cycles: u64) -> Result<Self, SceneError> {
        in_closed("balance tolerance", tol, f64::MIN_POSITIVE, 1.0)?;
        if max_cycles == 0 {
            return Err(SceneError::InvalidParameter {
                name: "max cycles",
                value: 0.0,
                min: 1.0,
                max: u64::MAX as f64,
            });
        }
        Ok(Self { tol, max_cycles })
    }
}

/// Outcome of a balanced-state solve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BalanceReport {
    /// Cycles run.
    pub cycles: u64,
    /// Final balanced ratio.
    pub ratio: Real,
}

/// Figures of the last step.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct StepReport {
    /// Balanced ratio r = ⟨|F_unbal|⟩ over particles without constrained DOFs / ⟨|F_c|⟩ over
    /// active contacts (disk–disk and disk–wall); 0 when both are 0, ∞ when only the first is.
    pub ratio: Real,
    /// Mean unbalanced force (N).
    pub mean_unbalanced: Real,
    /// Mean contact-force magnitude (N).
    pub mean_contact_force: Real,
    /// Active disk–disk contacts.
    pub contacts: u64,
    /// Active disk–wall contacts.
    pub wall_contacts: u64,
    /// Elements broken during the step.
    pub breaks: u64,
    /// Half-step kinetic energy ½Σ m|v|² + Iω² (J).
    pub kinetic_energy: Real,
}

/// One broken flat-joint element (or bond) during a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Crack {
    /// Step at which it broke.
    pub step: u64,
    /// The two particles.
    pub particles: (ParticleId, ParticleId),
    /// Contact point (m).
    pub point: Vec2,
    /// Element index.
    pub element: usize,
    /// Tension or shear.
    pub mode: BreakMode,
}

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
    integrator_sums: Vec<PartialSums>,
    applied: AppliedLoads,
    applied_before: Vec<(Vec2, Real)>,
    ledger: EnergyLedger,
    report: StepReport,
    cracks: Vec<Crack>,
    rebuilds: u64,
    dirty: bool,
}

/// Builder of a [`Scene`]; the optional parts change its type.
#[must_use]
pub struct SceneBuilder<L: ContactLaw, W: Walls = (), G: BodyForce = (), D: Loading = ()> {
    particles: Particles,
    law: L,
    walls: W,
    gravity: G,
    loading: D,
    params: SceneParams,
    skin: Option<Real>,
    dt: Option<Real>,
    safety: TimeStepParams,
    constraints: Constraints,
    seeded: Option<Vec<(u32, u32, L::State)>>,
}

impl<L: ContactLaw> Scene<L> {
    /// Starts a scene of `particles` under `law`, with no walls, body force or loading.
    pub fn builder(particles: Particles, law: L) -> SceneBuilder<L> {
        SceneBuilder {
            particles,
            law,
            walls: (),
            gravity: (),
            loading: (),
            params: SceneParams::default(),
            skin: None,
            dt: None,
            safety: TimeStepParams::default(),
            constraints: Constraints::new(),
            seeded: None,
        }
    }
}

impl<L: ContactLaw, W: Walls, G: BodyForce, D: Loading> SceneBuilder<L, W, G, D> {
    /// The same builder with its optional parts replaced by `f(walls, gravity, loading)`.
    fn map_parts<W2: Walls, G2: BodyForce, D2: Loading>(
        self,
        f: impl FnOnce(W, G, D) -> (W2, G2, D2),
    ) -> SceneBuilder<L, W2, G2, D2> {
        let SceneBuilder {
            particles,
            law,
            walls,
            gravity,
            loading,
            params,
            skin,
            dt,
            safety,
            constraints,
            seeded,
        } = self;
        let (walls, gravity, loading) = f(walls, gravity, loading);
        SceneBuilder {
            particles,
            law,
            walls,
            gravity,
            loading,
            params,
            skin,
            dt,
            safety,
            constraints,
            seeded,
        }
    }

    /// Adds walls.
    pub fn walls<W2: Walls>(self, walls: W2) -> SceneBuilder<L, W2, G, D> {
        self.map_parts(|_, g, d| (walls, g, d))
    }

    /// Adds a body force.
    pub fn gravity<G2: BodyForce>(self, gravity: G2) -> SceneBuilder<L, W, G2, D> {
        self.map_parts(|w, _, d| (w, gravity, d))
    }

    /// Adds loading.
    pub fn loading<D2: Loading>(self, loading: D2) -> SceneBuilder<L, W, G, D2> {
        self.map_parts(|w, g, _| (w, g, loading))
    }

    /// Fixed time step (s). Default: the stable step at build time with safety 0.8.
    pub fn time_step(mut self, dt: Real) -> Self {
        self.dt = Some(dt);
        self
    }

    /// Safety factor of the stable time step computed at build (default 0.8).
    pub fn time_step_safety(mut self, params: TimeStepParams) -> Self {
        self.safety = params;
        self
    }

    /// Verlet skin (m). Default: 0.1 × the mean radius.
    pub fn skin(mut self, skin: Real) -> Self {
        self.skin = Some(skin);
        self
    }

    /// Detection range (m), default 0.
    pub fn contact_range(mut self, range: Real) -> Self {
        self.params.contact_range = range;
        self
    }

    /// Worker threads, default 1.
    pub fn threads(mut self, threads: usize) -> Self {
        self.params.threads = threads;
        self
    }

    /// Integrator parameters (local damping, guard).
    pub fn integrator(mut self, params: IntegratorParams) -> Self {
        self.params.integrator = params;
        self
    }

    /// Kinetic-energy runaway factor (default 100; ∞ disables).
    pub fn kinetic_runaway(mut self, factor: Real) -> Self {
        self.params.kinetic_runaway = factor;
        self
    }

    /// Initial DOF constraints (fixed particles, gauges).
    pub fn constraints(mut self, constraints: Constraints) -> Self {
        self.constraints = constraints;
        self
    }

    /// Starts from existing contacts `(i, j, state)` (i < j, strictly increasing), e.g. the
    /// joints of a saved specimen; checked by [`SceneBuilder::build`].
    pub fn contacts(mut self, contacts: Vec<(u32, u32, L::State)>) -> Self {
        self.seeded = Some(contacts);
        self
    }

    /// Validates everything and builds the scene.
    pub fn build(self) -> Result<Scene<L, W, G, D>, SceneError> {
        let SceneBuilder {
            particles,
            law,
            walls,
            gravity,
            loading,
            mut params,
            skin,
            dt,
            safety,
            constraints,
            seeded,
        } = self;
        let n = particles.len();
        if n > (u32::MAX >> 1) as usize {
            return Err(SceneError::TooMany {
                what: "particles",
                count: n,
                limit: (u32::MAX >> 1) as usize,
            });
        }
        if !particles.is_consistent() {
            return Err(SceneError::InvalidParameter {
                name: "particle store consistency",
                value: f64::NAN,
                min: 1.0,
                max: 1.0,
            });
        }
        if let Some((id, _, _)) = constraints.iter().last()
            && id.index() >= n
        {
            return Err(SceneError::UnknownParticle {
                particle: id,
                count: n,
            });
        }
        let mean_r = if n > 0 {
            particles.radius.iter().sum::<Real>() / n as Real
        } else {
            0.0
        };
        params.skin = in_closed("skin", skin.unwrap_or(0.1 * mean_r), 0.0, f64::MAX)?;
        in_closed("contact range", params.contact_range, 0.0, f64::MAX)?;
        in_closed("threads", params.threads as f64, 1.0, 1024.0)?;
        if params.kinetic_runaway.is_nan() || params.kinetic_runaway <= 1.0 {
            return Err(SceneError::InvalidParameter {
                name: "kinetic runaway factor",
                value: params.kinetic_runaway,
                min: 1.0,
                max: f64::INFINITY,
            });
        }
        let integrator = Integrator::new(params.integrator)?;
        let nw = walls.count();
        let mut scene = Scene {
            particles,
            order: ParticleOrder::identity(n),
            view: std::sync::OnceLock::new(),
            spare: std::sync::Mutex::new(Particles::default()),
            view_newer: false,
            work_constraints: Constraints::new(),
            remap_scratch: Vec::new(),
            law,
            walls,
            gravity,
            loading,
            constraints,
            integrator,
            params,
            pool: None,
            dt: 1.0,
            time: 0.0,
            step: 0,
            contacts: ContactStore::new(),
            wall_contacts: ContactStore::new(),
            grid: NeighbourGrid::new(),
            candidates: Vec::new(),
            reference: Vec::new(),
            wall_travel: vec![0.0; nw],
            wall_prev_velocity: Vec::new(),
            wall_reaction: vec![(Vec2::ZERO, 0.0); nw],
            chunk_sums: Vec::new(),
            integrator_sums: Vec::new(),
            applied: AppliedLoads::default(),
            applied_before: Vec::new(),
            ledger: EnergyLedger::new(),
            report: StepReport::default(),
            cracks: Vec::new(),
            rebuilds: 0,
            dirty: true,
        };
        scene.set_threads(params.threads)?;
        if let Some(c) = seeded {
            scene.contacts.seed(c, n, &scene.order)?;
        }
        scene.wall_prev_velocity = (0..nw).map(|w| scene.walls.velocity(w)).collect();
        match dt {
            Some(dt) => scene.set_time_step(dt)?,
            None => {
                let dt = scene.stable_time_step(&safety)?;
                scene.set_time_step(dt)?;
            }
        }
        Ok(scene)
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
    pub fn report(&self) -> &StepReport {
        &self.report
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
        in_closed("threads", threads as f64, 1.0, 1024.0)?;
        self.pool = if threads > 1 {
            Some(std::sync::Arc::new(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .map_err(|e| SceneError::ThreadPool {
                        threads,
                        message: e.to_string(),
                    })?,
            ))
        } else {
            None
        };
        self.params.threads = threads;
        Ok(())
    }

    /// Sets the time step (s, finite and > 0).
    pub fn set_time_step(&mut self, dt: Real) -> Result<(), SceneError> {
        self.dt = in_closed("time step", dt, f64::MIN_POSITIVE, f64::MAX)?;
        Ok(())
    }

    // ---------------------------------------------------------------- time step

    /// Per-particle stiffness sums over the current (and just-detected) contacts:
    /// k = Σ max(K_n, K_s), k_rot = Σ (K_rot + K_s·|branch|²).
    /// The result is indexed by the caller's ids.
    pub fn stiffness_per_particle(&mut self) -> Vec<DofStiffness> {
        self.sync_particles();
        self.refresh_neighbours(0.0);
        let n = self.particles.len();
        let mut k = vec![DofStiffness::default(); n];
        let range = self.params.contact_range;
        let p = &self.particles;
        for (&(i, j), st) in self.contacts.local.iter().zip(&self.contacts.states) {
            let (i, j) = (i as usize, j as usize);
            let kin = ContactKinematics::disk_disk(&disk(p, i), &disk(p, j), p.thickness, self.dt);
            let s = match st {
                Some(s) => self.law.stiffness(&kin, s),
                None if kin.gap <= range => self.law.stiffness(&kin, &self.law.new_state(&kin)),
                None => continue,
            };
            let kt = s.normal.max(s.shear);
            k[i].translational += kt;
            k[j].translational += kt;
            k[i].rotational += s.rotational + s.shear * kin.branch1.length_squared();
            k[j].rotational += s.rotational + s.shear * kin.branch2.length_squared();
        }
        if W::PRESENT {
            for (&(w, i), st) in self
                .wall_contacts
                .local
                .iter()
                .zip(&self.wall_contacts.states)
            {
                let i = i as usize;
                let x = self.walls.closest_point(w as usize, p.position[i]);
                let kin = ContactKinematics::disk_wall(
                    &disk(p, i),
                    x,
                    self.walls.velocity(w as usize),
                    0.0,
                    p.thickness,
                    self.dt,
                );
                let wl = self.walls.law();
                let s = match st {
                    Some(s) => wl.stiffness(&kin, s),
                    None if kin.gap <= range => wl.stiffness(&kin, &wl.new_state(&kin)),
                    None => continue,
                };
                k[i].translational += s.normal.max(s.shear);
                k[i].rotational += s.rotational + s.shear * kin.branch1.length_squared();
            }
        }
        if self.order.is_identity() {
            return k;
        }
        (0..n)
            .map(|id| k[self.order.internal(id) as usize])
            .collect()
    }

    /// Stable time step Δt = s·min(√(m/k), √(I/k_rot)) over the current contacts.
    pub fn stable_time_step(&mut self, params: &TimeStepParams) -> Result<Real, SceneError> {
        let k = self.stiffness_per_particle();
        Ok(stable_time_step(self.particles(), &k, params)?)
    }

    // ---------------------------------------------------------------- contacts

    /// Calls `f` on every disk–disk pair with gap ≤ `gap` (m), creating the candidate pairs
    /// first (so `gap` may exceed the skin). `f` may create, replace or clear the state.
    /// Returns the number of pairs visited.
    pub fn modify_contacts_within(
        &mut self,
        gap: Real,
        mut f: impl FnMut(&L, &ContactKinematics, &mut Option<L::State>),
    ) -> Result<usize, SceneError> {
        let gap = in_closed("installation gap", gap, 0.0, f64::MAX)?;
        self.sync_particles();
        self.dirty = true;
        self.refresh_neighbours(gap);
        let p = &self.particles;
        let mut count = 0;
        for (&(i, j), st) in self
            .contacts
            .local
            .iter()
            .zip(self.contacts.states.iter_mut())
        {
            let kin = ContactKinematics::disk_disk(
                &disk(p, i as usize),
                &disk(p, j as usize),
                p.thickness,
                self.dt,
            );
            if kin.gap <= gap {
                f(&self.law, &kin, st);
                count += 1;
            }
        }
        self.contacts.refresh_flags();
        Ok(count)
    }

    /// Installs a bonded joint on every disk–disk contact with gap ≤ `gap` (material genesis,
    /// flat-joint note §A.9); contacts formed later get the law's `new_state` (linear).
    pub fn install_bonds_within(&mut self, gap: Real) -> Result<usize, SceneError>
    where
        L: InstallBond,
    {
        self.modify_contacts_within(gap, |law, kin, st| *st = Some(law.install(kin)))
    }

    /// Rebuilds the candidate lists when needed (or forced by `extra` > 0, the margin wanted
    /// beyond skin + range).
    fn refresh_neighbours(&mut self, extra: Real) {
        let n = self.particles.len();
        let half = 0.5 * self.params.skin;
        let mut rebuild = self.dirty || extra > 0.0 || self.reference.len() != n;
        if !rebuild {
            let d2 = force_pass::max_displacement2(
                self.pool.as_deref(),
                &self.particles.position,
                &self.reference,
            );
            let wall = self.wall_travel.iter().fold(0.0, |m: Real, &d| m.max(d));
            rebuild = d2.is_nan() || d2 > half * half || wall.is_nan() || wall > half;
        }
        if !rebuild {
            return;
        }
        let margin = (self.params.skin + self.params.contact_range).max(extra);
        self.grid.pairs(
            &self.particles.position,
            &self.particles.radius,
            margin,
            &mut self.candidates,
        );
        if n >= MIN_PARTICLES && self.reorder_if_decayed() {
            self.grid.pairs(
                &self.particles.position,
                &self.particles.radius,
                margin,
                &mut self.candidates,
            );
        }
        let p = &self.particles;
        self.contacts.merge(&self.candidates, n, &self.order);
        if W::PRESENT {
            self.candidates.clear();
            for w in 0..self.walls.count() {
                for i in 0..n {
                    let x = self.walls.closest_point(w, p.position[i]);
                    let reach = p.radius[i] + margin;
                    if (x - p.position[i]).length_squared() <= reach * reach {
                        self.candidates.push((w as u32, i as u32));
                    }
                }
            }
            self.wall_contacts
                .merge_without_adjacency(&self.candidates, n, &self.order);
            self.wall_travel.fill(0.0);
        }
        self.reference.clear();
        self.reference.extend_from_slice(&p.position);
        self.rebuilds += 1;
        self.dirty = false;
    }

    // ---------------------------------------------------------------- stepping

    /// One step: neighbours, contact forces (parallel), per-particle sums (parallel, fixed
    /// order), walls, loading, integration, walls advance, ledger, guard.
    pub fn step(&mut self) -> Result<(), SceneError> {
        match self.pool.clone() {
            // one hand-off to the pool per step: the parallel passes inside run on its
            // workers directly instead of waking them four times (the chunks, hence the
            // results, are the same)
            Some(pool) => pool.install(|| self.step_in_order()),
            None => self.step_in_order(),
        }
    }

    /// The body of [`Scene::step`].
    fn step_in_order(&mut self) -> Result<(), SceneError> {
        self.sync_particles();
        self.invalidate_view();
        let n = self.particles.len();
        if let Some((id, _, _)) = self.constraints.iter().last()
            && id.index() >= n
        {
            return Err(SceneError::UnknownParticle {
                particle: id,
                count: n,
            });
        }
        self.refresh_neighbours(0.0);
        let dt = self.dt;
        let range = self.params.contact_range;
        let pool = self.pool.as_deref();
        let mut sums = force_pass::contact_pass(
            pool,
            &self.law,
            &self.particles,
            dt,
            range,
            &mut self.contacts,
            &mut self.chunk_sums,
        );
        let disk_contacts = sums.active;
        let disk_breaks = sums.breaks;
        {
            let p = &mut self.particles;
            force_pass::sum_pass(pool, &self.contacts, &mut p.force, &mut p.torque);
        }
        let mut boundary = WorkSums::ZERO;
        if W::PRESENT {
            boundary += self.wall_pass(&mut sums);
        }
        if disk_breaks > 0 {
            self.log_cracks();
        }
        if D::PRESENT {
            self.applied.loads.clear();
            self.loading
                .apply(self.time, &mut self.constraints, &mut self.applied);
            self.applied_before.clear();
            let p = &mut self.particles;
            for l in &self.applied.loads {
                if l.particle.index() >= n {
                    return Err(SceneError::UnknownParticle {
                        particle: l.particle,
                        count: n,
                    });
                }
                let i = self.order.internal(l.particle.index()) as usize;
                p.force[i] += l.force;
                p.torque[i] += l.torque;
                self.applied_before.push((p.velocity[i], p.spin[i]));
            }
        }
        let g = if G::PRESENT {
            Some(self.gravity.acceleration())
        } else {
            None
        };
        let step_sums = self.integrate(dt, g).map_err(|e| match e {
            IntegratorError::Diverged {
                particle,
                quantity,
                value,
            } => SceneError::Diverged {
                step: self.step,
                particle: ParticleId(self.order.caller(particle.index())),
                quantity,
                value,
            },
            other => SceneError::from(other),
        })?;
        if D::PRESENT {
            let p = &self.particles;
            for (l, &(v0, w0)) in self.applied.loads.iter().zip(&self.applied_before) {
                let i = self.order.internal(l.particle.index()) as usize;
                boundary += WorkSums::of(l.force.x, v0.x, p.velocity[i].x, dt);
                boundary += WorkSums::of(l.force.y, v0.y, p.velocity[i].y, dt);
                boundary += WorkSums::of(l.torque, w0, p.spin[i], dt);
            }
        }
        if W::PRESENT {
            for w in 0..self.walls.count() {
                let v = self.walls.velocity(w);
                self.wall_travel[w] += v.length() * dt;
                self.wall_prev_velocity[w] = v;
            }
            self.walls.advance(dt);
        }
        let entry = step_sums.energy(sums.stored, sums.friction, sums.breakage, boundary);
        self.ledger.record(&entry);
        let mean_unbalanced = step_sums.mean_unbalanced();
        let mean_contact_force = if sums.active > 0 {
            sums.force / sums.active as Real
        } else {
            0.0
        };
        let ratio = if mean_contact_force > 0.0 {
            mean_unbalanced / mean_contact_force
        } else if mean_unbalanced > 0.0 {
            Real::INFINITY
        } else {
            0.0
        };
        self.report = StepReport {
            ratio,
            mean_unbalanced,
            mean_contact_force,
            contacts: disk_contacts,
            wall_contacts: sums.active - disk_contacts,
            breaks: sums.breaks,
            kinetic_energy: step_sums.kinetic_half,
        };
        // energy put in so far, including this step's pending half-step terms (a start from rest
        // under gravity gains ½m(gΔt)² before the trapezoidal work has counted anything)
        let input = self.ledger.reference().abs()
            + self.ledger.boundary_work().abs()
            + self.ledger.body_work().abs()
            + entry.boundary.q.abs()
            + entry.boundary.p.abs()
            + entry.body.q.abs()
            + entry.body.p.abs();
        if input > 0.0 && step_sums.kinetic_half > self.params.kinetic_runaway * input {
            return Err(SceneError::Diverged {
                step: self.step,
                particle: self.most_kinetic(),
                quantity: "kinetic energy",
                value: step_sums.kinetic_half,
            });
        }
        self.step += 1;
        self.time += dt;
        Ok(())
    }

    /// Integration: the integrator's own chunked loop on one thread; with a pool the same
    /// chunks run in parallel and are folded in the same order, so the sums are bitwise equal.
    /// Constraints are handed over in internal ids when the order is not the identity, and
    /// their reactions copied back.
    fn integrate(&mut self, dt: Real, g: Option<Vec2>) -> Result<StepSums, IntegratorError> {
        if self.order.is_identity() {
            let mut c = std::mem::take(&mut self.constraints);
            let r = self.integrate_with(&mut c, dt, g);
            self.constraints = c;
            return r;
        }
        let mut work = std::mem::take(&mut self.work_constraints);
        self.constraints
            .remap_into(self.order.ranks(), &mut self.remap_scratch, &mut work);
        let r = self.integrate_with(&mut work, dt, g);
        self.constraints
            .copy_reactions_from(&work, self.order.ranks());
        self.work_constraints = work;
        r
    }

    fn integrate_with(
        &mut self,
        constraints: &mut Constraints,
        dt: Real,
        g: Option<Vec2>,
    ) -> Result<StepSums, IntegratorError> {
        let Some(pool) = self.pool.as_deref() else {
            return self
                .integrator
                .step(&mut self.particles, dt, g, constraints);
        };
        self.integrator.check(&self.particles, dt, constraints)?;
        let c = INTEGRATOR_CHUNK;
        self.integrator_sums.clear();
        self.integrator_sums
            .resize(self.particles.len().div_ceil(c), PartialSums::default());
        let ids = constraints.ids();
        let integrator = &self.integrator;
        let Particles {
            position,
            velocity,
            rotation,
            spin,
            force,
            torque,
            mass,
            inertia,
            radius,
            ..
        } = &mut self.particles;
        let out = &mut self.integrator_sums;
        pool.install(|| {
            position
                .par_chunks_mut(c)
                .zip(velocity.par_chunks_mut(c))
                .zip(rotation.par_chunks_mut(c))
                .zip(spin.par_chunks_mut(c))
                .zip(out.par_iter_mut())
                .enumerate()
                .for_each(|(k, ((((x, v), r), w), out))| {
                    let (a, b) = (k * c, k * c + x.len());
                    let mut chunk = ParticleChunk {
                        offset: a,
                        position: x,
                        velocity: v,
                        rotation: r,
                        spin: w,
                        force: &force[a..b],
                        torque: &torque[a..b],
                        mass: &mass[a..b],
                        inertia: &inertia[a..b],
                        radius: &radius[a..b],
                    };
                    *out = integrator.step_free_chunk(&mut chunk, ids, dt, g);
                });
        });
        let mut total = PartialSums::default();
        for s in &self.integrator_sums {
            total.add(s);
        }
        total.add(
            &self
                .integrator
                .step_constrained(&mut self.particles, constraints, dt, g),
        );
        self.integrator.finish(&self.particles, dt, total)
    }

    /// Disk–wall contacts, in store order on the calling thread; returns the walls' work terms.
    fn wall_pass(&mut self, sums: &mut ContactSums) -> WorkSums {
        let dt = self.dt;
        let range = self.params.contact_range;
        self.wall_reaction.fill((Vec2::ZERO, 0.0));
        let law = self.walls.law();
        let p = &mut self.particles;
        let store = &mut self.wall_contacts;
        for ((&(w, i), st), slot) in store
            .local
            .iter()
            .zip(store.states.iter_mut())
            .zip(store.slots.iter_mut())
        {
            let (w, i) = (w as usize, i as usize);
            let x = self.walls.closest_point(w, p.position[i]);
            if st.is_none() {
                let reach = p.radius[i] + range;
                if (x - p.position[i]).length_squared() > reach * reach {
                    *slot = ContactSlot::default();
                    continue;
                }
            }
            let kin = ContactKinematics::disk_wall(
                &disk(p, i),
                x,
                self.walls.velocity(w),
                0.0,
                p.thickness,
                dt,
            );
            let active = sums.active;
            advance_contact(law, &kin, || kin, st, slot, range, sums);
            if sums.active == active {
                continue;
            }
            p.force[i] -= slot.force;
            p.torque[i] += slot.torque1;
            let r = &mut self.wall_reaction[w];
            r.0 += slot.force;
            // couple on the wall = torque2 − branch2 × F, moment about the reference point
            let couple = slot.torque2 - mesodem_core::cross(kin.branch2, slot.force);
            r.1 += moment_about(self.walls.reference_point(w), kin.point, slot.force, couple);
        }
        let mut work = WorkSums::ZERO;
        for w in 0..self.walls.count() {
            let (f, m) = self.wall_reaction[w];
            self.walls.set_reaction(w, f, m);
            // the wall pushes the particles with −f while moving at v(t−½Δt), then v(t+½Δt)
            let (v0, v1) = (self.wall_prev_velocity[w], self.walls.velocity(w));
            work += WorkSums::of(-f.x, v0.x, v1.x, dt);
            work += WorkSums::of(-f.y, v0.y, v1.y, dt);
        }
        work
    }

    fn log_cracks(&mut self) {
        let p = &self.particles;
        let c = &self.contacts;
        for ((&(i, j), &(a, b)), slot) in c.pairs.iter().zip(&c.local).zip(&c.slots) {
            if slot.events.is_empty() {
                continue;
            }
            let kin = ContactKinematics::disk_disk(
                &disk(p, a as usize),
                &disk(p, b as usize),
                p.thickness,
                self.dt,
            );
            for (element, mode) in slot.events.iter() {
                self.cracks.push(Crack {
                    step: self.step,
                    particles: (ParticleId(i), ParticleId(j)),
                    point: kin.point,
                    element,
                    mode,
                });
            }
        }
    }

    fn most_kinetic(&self) -> ParticleId {
        let p = &self.particles;
        let mut best = (0usize, -1.0);
        for i in 0..p.len() {
            let e = 0.5
                * (p.mass[i] * p.velocity[i].length_squared()
                    + p.inertia[i] * p.spin[i] * p.spin[i]);
            if e > best.1 {
                best = (i, e);
            }
        }
        ParticleId(self.order.caller(best.0))
    }

    /// Runs `steps` steps, calling each observer after every step whose count is a multiple of
    /// its period.
    pub fn run(
        &mut self,
        steps: u64,
        observers: &mut [&mut dyn Observer<Self>],
    ) -> Result<(), SceneError> {
        for _ in 0..steps {
            self.step()?;
            self.notify(observers)?;
        }
        Ok(())
    }

    fn notify(&self, observers: &mut [&mut dyn Observer<Self>]) -> Result<(), SceneError> {
        for o in observers.iter_mut() {
            if self.step.is_multiple_of(o.every().max(1)) {
                o.observe(self).map_err(|e| SceneError::Observer {
                    step: self.step,
                    message: e.to_string(),
                })?;
            }
        }
        Ok(())
    }

    /// Cycles until the balanced ratio (see [`StepReport::ratio`]) is below `params.tol`, or
    /// fails with [`SceneError::NotBalanced`] at the cycle cap.
    pub fn solve_balanced(
        &mut self,
        params: &BalanceParams,
        observers: &mut [&mut dyn Observer<Self>],
    ) -> Result<BalanceReport, SceneError> {
        let params = BalanceParams::new(params.tol, params.max_cycles)?;
        for cycles in 1..=params.max_cycles {
            self.step()?;
            self.notify(observers)?;
            if self.report.ratio < params.tol {
                return Ok(BalanceReport {
                    cycles,
                    ratio: self.report.ratio,
                });
            }
        }
        Err(SceneError::NotBalanced {
            cycles: params.max_cycles,
            ratio: self.report.ratio,
            tol: params.tol,
        })
    }
}
