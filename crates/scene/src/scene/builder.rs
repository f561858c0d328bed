//! Building a scene: the optional parts change the builder's type, everything is validated
//! once in [`SceneBuilder::build`].

use mesodem_contact::ContactLaw;
use mesodem_core::checks::{in_closed, non_negative};
use mesodem_core::{Interval, InvalidValue, Particles, Real, Vec2};
use mesodem_integrator::{Constraints, EnergyLedger, Integrator, IntegratorParams, TimeStepParams};

use super::{Scene, SceneParams, StepStats};
use crate::contact_store::ContactStore;
use crate::particle_order::ParticleOrder;
use crate::{AppliedLoads, BodyForce, Loading, NeighbourGrid, SceneError, Walls};

/// Builder methods that each set the [`SceneParams`] field of their name: `name: Type;`
/// after the method's doc comment.
macro_rules! param_setters {
    ($($(#[$doc:meta])* $field:ident: $ty:ty;)*) => {$(
        $(#[$doc])*
        pub fn $field(mut self, $field: $ty) -> Self {
            self.base.params.$field = $field;
            self
        }
    )*};
}

/// Builder of a [`Scene`]; the optional parts change its type.
#[must_use]
pub struct SceneBuilder<L: ContactLaw, W: Walls = (), G: BodyForce = (), D: Loading = ()> {
    base: BuilderBase<L>,
    walls: W,
    gravity: G,
    loading: D,
}

/// What a [`SceneBuilder`] holds whatever the types of its optional parts.
struct BuilderBase<L: ContactLaw> {
    particles: Particles,
    law: L,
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
            base: BuilderBase {
                particles,
                law,
                params: SceneParams::default(),
                skin: None,
                dt: None,
                safety: TimeStepParams::default(),
                constraints: Constraints::new(),
                seeded: None,
            },
            walls: (),
            gravity: (),
            loading: (),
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
            base,
            walls,
            gravity,
            loading,
        } = self;
        let (walls, gravity, loading) = f(walls, gravity, loading);
        SceneBuilder {
            base,
            walls,
            gravity,
            loading,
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
        self.base.dt = Some(dt);
        self
    }

    /// Safety factor of the stable time step computed at build (default 0.8).
    pub fn time_step_safety(mut self, params: TimeStepParams) -> Self {
        self.base.safety = params;
        self
    }

    /// Verlet skin (m). Default: 0.1 × the mean radius.
    pub fn skin(mut self, skin: Real) -> Self {
        self.base.skin = Some(skin);
        self
    }

    param_setters! {
        /// Detection range (m), default 0.
        contact_range: Real;
        /// Worker threads, default 1.
        threads: usize;
        /// Integrator parameters (local damping, guard).
        integrator: IntegratorParams;
        /// Kinetic-energy runaway factor (default 100; ∞ disables).
        kinetic_runaway: Real;
    }

    /// Initial DOF constraints (fixed particles, gauges).
    pub fn constraints(mut self, constraints: Constraints) -> Self {
        self.base.constraints = constraints;
        self
    }

    /// Starts from existing contacts `(i, j, state)` (i < j, strictly increasing), e.g. the
    /// joints of a saved specimen; checked by [`SceneBuilder::build`].
    pub fn contacts(mut self, contacts: Vec<(u32, u32, L::State)>) -> Self {
        self.base.seeded = Some(contacts);
        self
    }

    /// Validates everything and builds the scene.
    pub fn build(self) -> Result<Scene<L, W, G, D>, SceneError> {
        let SceneBuilder {
            base:
                BuilderBase {
                    particles,
                    law,
                    mut params,
                    skin,
                    dt,
                    safety,
                    constraints,
                    seeded,
                },
            walls,
            gravity,
            loading,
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
            return Err(InvalidValue {
                name: "particle store consistency",
                value: f64::NAN,
                range: Interval::closed(1.0, 1.0),
            }
            .into());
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
        params.skin = non_negative("skin", skin.unwrap_or(0.1 * mean_r))?;
        non_negative("contact range", params.contact_range)?;
        in_closed("threads", params.threads as f64, 1.0, 1024.0)?;
        if params.kinetic_runaway.is_nan() || params.kinetic_runaway <= 1.0 {
            // (1, ∞]: ∞ is admissible here (it disables the guard)
            return Err(InvalidValue {
                name: "kinetic runaway factor",
                value: params.kinetic_runaway,
                range: Interval::open_closed(1.0, f64::INFINITY),
            }
            .into());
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
            witness: None,
            integrator_sums: Vec::new(),
            applied: AppliedLoads::default(),
            applied_before: Vec::new(),
            ledger: EnergyLedger::new(),
            stats: StepStats::default(),
            cracks: Vec::new(),
            rebuilds: 0,
            dirty: true,
        };
        scene.set_threads(params.threads)?;
        if let Some(c) = seeded {
            scene.contacts.seed(c, n, &scene.order)?;
        }
        scene.wall_prev_velocity = scene.walls.ids().map(|w| scene.walls.velocity(w)).collect();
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
