//! The flexure rig shared by the plain run ([`crate::flexure`]) and the decomposed one
//! ([`crate::decomposed_loading`]): the beam on its supports under its punches, the scene of
//! each stage, the seated beam's deflection gauges, one sample's load, deflections and
//! reactions, and the result's derived figures. Both runs take the same operations in the same
//! order.

use mesodem_contact::ContactLaw;
use mesodem_core::{Interval, InvalidValue, ParticleId, Particles, Vec2, WallId};
use mesodem_integrator::{Constraints, Dof, DofSet};
use mesodem_packing::Specimen;
use mesodem_scene::decomposition::{RankLaw, RankWalls};
use mesodem_scene::{
    BalanceParams, BodyForce, DecomposedScene, FlexureScene, Gravity, Loading, RankComm, Scene,
    SceneError, WallSet, Walls,
};

use crate::beam_theory::{flexural_strain, flexural_stress};
use crate::checkpoint::{LoadingProgress, SavableLaw};
use crate::flexure_config::{DeflectionReference, FlexureConfig, SupportKind};
use crate::harness::{Checkpointer, Harness};
use crate::loading_loop::{Driven, Sample};
use crate::measurements::secant;
use crate::strain_gauge::Gauge;
use crate::{
    Checkpoint, CheckpointError, FlexureResult, FlexureSample, FlexureStage, GaugeState,
    ProtocolError, Seating,
};

/// What the first scene of a flexure run is built from: the prepared beam's particles and
/// contact states and the wall set of supports and punches.
pub(crate) struct FlexureStart<S, WL> {
    pub particles: Particles,
    pub contacts: Vec<(u32, u32, S)>,
    pub walls: WallSet<WL>,
}

/// A flexure checkpoint of the seating stage: its checkpointer, scene state and cycles.
pub(crate) type SeatingResume<'h, St> = (&'h Checkpointer, St, u64);
/// A flexure checkpoint of the loading stage: its checkpointer, scene state, seating figures,
/// gauges and loading progress.
pub(crate) type LoadingResume<'h, St> = (
    &'h Checkpointer,
    St,
    Seating,
    [GaugeState; 3],
    Option<LoadingProgress<FlexureSample>>,
);

/// The checkpoint a flexure run resumes from, by stage (both `None` for a fresh start).
#[allow(clippy::type_complexity)]
pub(crate) fn split_resume<'h, St>(
    loaded: Option<(
        &'h Checkpointer,
        Checkpoint<St, FlexureSample, FlexureStage>,
    )>,
) -> (Option<SeatingResume<'h, St>>, Option<LoadingResume<'h, St>>) {
    match loaded {
        Some((
            ck,
            Checkpoint {
                scene,
                stage: FlexureStage::Seating { cycles },
                ..
            },
        )) => (Some((ck, scene, cycles)), None),
        Some((
            ck,
            Checkpoint {
                scene,
                stage: FlexureStage::Loading { seating, gauges },
                progress,
                ..
            },
        )) => (None, Some((ck, scene, seating, gauges, progress))),
        None => (None, None),
    }
}

/// The harness, the rig and the first scene's parts of a flexure run.
pub(crate) type OpenedRig<'c, L, WL> = (
    Harness,
    FlexureRig<'c, L>,
    FlexureStart<<L as ContactLaw>::State, WL>,
);

/// A scene the seating stage steps, plain or decomposed.
pub(crate) trait SeatingScene {
    /// One cycle (collective on a decomposed scene); the balanced ratio after it.
    fn cycle(&mut self) -> Result<f64, ProtocolError>;
}

impl<L: ContactLaw, W: Walls, G: BodyForce, D: Loading> SeatingScene for Scene<L, W, G, D> {
    fn cycle(&mut self) -> Result<f64, ProtocolError> {
        self.step()?;
        Ok(self.stats().ratio)
    }
}

impl<L: RankLaw, W: RankWalls, G: BodyForce + Clone, C: RankComm, D: Loading + Clone> SeatingScene
    for DecomposedScene<L, W, G, C, D>
{
    fn cycle(&mut self) -> Result<f64, ProtocolError> {
        self.step()?;
        Ok(self.stats().ratio)
    }
}

/// The supports, punches, sizes and stage settings of one four-point flexure test.
pub(crate) struct FlexureRig<'c, L> {
    config: &'c FlexureConfig,
    law: L,
    gravity: Gravity,
    mean_radius: f64,
    /// Left and right support.
    pub supports: [WallId; 2],
    /// Left and right punch.
    pub punches: [WallId; 2],
    /// The disk held horizontally at the left support ([`SupportKind::PinAndRoller`]; `None`
    /// with frictional supports).
    pub pin: Option<ParticleId>,
    /// Support span L, punch spacing s and beam depth d (m).
    pub span: f64,
    pub load_span: f64,
    pub depth: f64,
    /// Disk thickness t (m).
    t: f64,
    /// Mid-span abscissa and the support centres' abscissae (m).
    xm: f64,
    xs: [f64; 2],
    /// Local damping of the seating stage and of the loading stage.
    pub seat_damping: f64,
    pub loading_damping: f64,
    /// `true` when the loading stage runs on a scene rebuilt with its own damping.
    pub rebuild: bool,
    /// The seating stage's balanced-state rule.
    pub balance: BalanceParams,
}

/// The seated beam's mid-span, left-support and right-support deflection gauges.
pub(crate) struct FlexureGauges {
    pub mid: Gauge,
    pub left: Gauge,
    pub right: Gauge,
}

impl FlexureGauges {
    /// The gauges as a checkpoint keeps them.
    pub fn states(&self) -> [GaugeState; 3] {
        [
            GaugeState::of(&self.mid),
            GaugeState::of(&self.left),
            GaugeState::of(&self.right),
        ]
    }

    /// The gauges of a checkpoint, after checking their ids against `count` particles.
    pub fn restore(states: [GaugeState; 3], count: usize) -> Result<Self, CheckpointError> {
        let [m, l, r] = states;
        Ok(Self {
            mid: m.gauge("mid-span", count)?,
            left: l.gauge("left support", count)?,
            right: r.gauge("right support", count)?,
        })
    }

    /// Members of the mid-span, left and right gauges.
    pub fn sizes(&self) -> [usize; 3] {
        [
            self.mid.members.len(),
            self.left.members.len(),
            self.right.members.len(),
        ]
    }
}

impl<'c, L: SavableLaw + Clone> FlexureRig<'c, L> {
    /// The harness, the rig and the first scene's parts of the beam `specimen` under `law`,
    /// supports and punches under `wall_law`.
    pub(crate) fn open<WL, P>(
        specimen: &Specimen<L::State, P>,
        law: L,
        wall_law: WL,
        config: &'c FlexureConfig,
    ) -> Result<OpenedRig<'c, L, WL>, ProtocolError>
    where
        WL: SavableLaw,
    {
        let (harness, prep) = Harness::open("flexure", config, specimen, &law, &wall_law)?;
        let run = &config.run;
        let Vec2 { x: width, y: depth } = prep.size();
        let span = width - 2.0 * config.support_inset;
        if span <= 0.0 {
            // the supports must lie inside the beam: 0 < support_inset < width / 2
            return Err(InvalidValue {
                name: "support_inset",
                value: config.support_inset,
                range: Interval::open(0.0, 0.5 * width),
            }
            .into());
        }
        let load_span = config.load_span_fraction * span;
        let xm = prep.centre().x;
        let t = prep.particles.thickness;

        let mut walls = WallSet::new(wall_law);
        let (rs, rp) = (config.support_radius, config.punch_radius);
        let pp = &prep.particles;
        // pin and roller: every circle on the centre of the disk it rests on
        let centred = config.supports == SupportKind::PinAndRoller;
        let place = |x, rc, side| resting_on(pp, x, rc, side, centred);
        let s = [
            place(prep.min.x + config.support_inset, rs, -1.0)?,
            place(prep.max.x - config.support_inset, rs, -1.0)?,
        ];
        let p = [
            place(xm - 0.5 * load_span, rp, 1.0)?,
            place(xm + 0.5 * load_span, rp, 1.0)?,
        ];
        let xs = [s[0].0.x, s[1].0.x];
        let (span, load_span) = if centred {
            (xs[1] - xs[0], p[1].0.x - p[0].0.x)
        } else {
            (span, load_span)
        };
        let pin = centred.then_some(s[0].1);
        let supports = [walls.add_circle(s[0].0, rs)?, walls.add_circle(s[1].0, rs)?];
        let punches = [walls.add_circle(p[0].0, rp)?, walls.add_circle(p[1].0, rp)?];
        let gravity = Gravity::new(Vec2::new(0.0, -config.gravity))?;
        let seat_damping = config.seat_damping.unwrap_or(run.damping);
        // a different seating damping rebuilds the scene after seating
        let rebuild = config
            .seat_damping
            .is_some_and(|a| (a - run.damping).abs() > f64::EPSILON);
        let loading_damping = if rebuild { run.damping } else { seat_damping };
        let balance = BalanceParams::new(config.seat_tolerance, config.seat_max_cycles)?;
        let rig = Self {
            config,
            law,
            gravity,
            mean_radius: prep.mean_radius,
            supports,
            punches,
            pin,
            span,
            load_span,
            depth,
            t,
            xm,
            xs,
            seat_damping,
            loading_damping,
            rebuild,
            balance,
        };
        let start = FlexureStart {
            particles: prep.particles,
            contacts: prep.contacts,
            walls,
        };
        Ok((harness, rig, start))
    }

    /// The beam's scene with `particles`, `contacts` and `walls` under gravity and local
    /// damping `damping`, its pin held horizontally ([`FlexureRig::pin_constraint`]).
    pub(crate) fn build<WL: SavableLaw>(
        &self,
        particles: Particles,
        contacts: Vec<(u32, u32, L::State)>,
        walls: WallSet<WL>,
        damping: f64,
    ) -> Result<FlexureScene<L, WL>, ProtocolError> {
        let constraints = self.pin_constraint(particles.len())?;
        let b = Scene::builder(particles, self.law.clone())
            .walls(walls)
            .gravity(self.gravity)
            .constraints(constraints)
            .contacts(contacts);
        Ok(self
            .config
            .run
            .configure(b, self.mean_radius, damping)?
            .build()?)
    }

    /// The DOF constraints of the beam's `count` disks: the pin's horizontal velocity held at
    /// zero, v_x = 0, its vertical motion and rotation free ([`SupportKind::PinAndRoller`]);
    /// none with frictional supports. Its reaction R_x balances the horizontal forces of the
    /// walls on the beam at rest, ΣF_x = R_x + Σ_walls F_x = 0.
    pub(crate) fn pin_constraint(&self, count: usize) -> Result<Constraints, ProtocolError> {
        let mut c = Constraints::new();
        if let Some(id) = self.pin {
            let dofs = DofSet {
                x: Dof::Fixed,
                ..DofSet::default()
            };
            c.set(id, dofs, count).map_err(SceneError::from)?;
        }
        Ok(c)
    }

    /// The seating stage after `done` cycles of `scene` (0 for a fresh start, else a
    /// checkpoint's, [`FlexureRig::seated_cycles`]): `save` is called after each cycle that
    /// does not balance. The cycles
    /// and the ratio at balance, or [`SceneError::NotBalanced`] at the cycle cap.
    pub(crate) fn seat<S: SeatingScene>(
        &self,
        scene: &mut S,
        done: u64,
        mut save: impl FnMut(&mut S, u64) -> Result<(), ProtocolError>,
    ) -> Result<(u64, f64), ProtocolError> {
        let balance = self.balance;
        let mut ratio = f64::NAN;
        for cycles in done + 1..=balance.max_cycles {
            ratio = scene.cycle()?;
            if ratio < balance.tol {
                return Ok((cycles, ratio));
            }
            save(scene, cycles)?;
        }
        Err(SceneError::NotBalanced {
            cycles: balance.max_cycles,
            ratio,
            tol: balance.tol,
        }
        .into())
    }

    /// The seating cycles of a checkpoint, which must be its scene's step count `steps` and
    /// below the cycle cap.
    pub(crate) fn seated_cycles(&self, cycles: u64, steps: u64) -> Result<u64, CheckpointError> {
        let max = self.balance.max_cycles;
        if cycles != steps || cycles >= max {
            return Err(CheckpointError::Inconsistent {
                what: "seating cycles",
                value: cycles,
                limit: steps.min(max - 1),
            });
        }
        Ok(cycles)
    }

    /// The velocity of each punch at the fraction `f` of its full downward speed (m/s).
    pub(crate) fn punch_velocity(&self, f: f64) -> Vec2 {
        Vec2::new(0.0, -f * self.config.punch_velocity)
    }

    /// Sets the punches to the fraction `f` of their full speed through `set` (a wall id and
    /// its velocity).
    pub(crate) fn set_speed(
        &self,
        f: f64,
        mut set: impl FnMut(WallId, Vec2) -> Result<(), SceneError>,
    ) -> Result<(), ProtocolError> {
        for &p in &self.punches {
            set(p, self.punch_velocity(f))?;
        }
        Ok(())
    }

    /// The gauges of the seated beam `p`: the particles whose lowest point lies within
    /// `gauge_depth_radii` mean radii of the lowest point in each gauge's window.
    pub(crate) fn gauges(&self, p: &Particles) -> Result<FlexureGauges, ProtocolError> {
        let depth_reach = self.config.gauge_depth_radii * self.mean_radius;
        let half = 0.5 * self.config.gauge_width;
        // the bottom is taken within each gauge's window: a seated random beam is not
        // level, and one low grain elsewhere would leave a gauge empty
        let gauge_at = |name, xc: f64| {
            let inside = |x: Vec2| (x.x - xc).abs() <= half;
            let bottom = p
                .position
                .iter()
                .zip(&p.radius)
                .filter(|(x, _)| inside(**x))
                .fold(f64::INFINITY, |m, (x, r)| m.min(x.y - r));
            Gauge::select(name, p, |x, r| inside(x) && x.y - r <= bottom + depth_reach)
        };
        Ok(FlexureGauges {
            mid: gauge_at("mid-span", self.xm)?,
            left: gauge_at("left support", self.xs[0])?,
            right: gauge_at("right support", self.xs[1])?,
        })
    }

    /// The y reactions of the walls `ids` (forces of the particles on them, N).
    pub(crate) fn reactions<WL: ContactLaw>(walls: &WallSet<WL>, ids: &[WallId; 2]) -> [f64; 2] {
        let f = |k: usize| walls.reaction(ids[k]).map_or(0.0, |(f, _)| f.y);
        [f(0), f(1)]
    }

    /// The upward reactions of the supports on the beam (N).
    pub(crate) fn support_reactions<WL: ContactLaw>(&self, walls: &WallSet<WL>) -> [f64; 2] {
        Self::reactions(walls, &self.supports).map(|f| -f)
    }

    /// One sample from the walls' reactions and the particles `p` (in caller order).
    pub(crate) fn sample<WL: ContactLaw>(
        &self,
        walls: &WallSet<WL>,
        p: &Particles,
        g: &FlexureGauges,
    ) -> Sample<FlexureSample> {
        let pf = Self::reactions(walls, &self.punches);
        let load = pf[0] + pf[1];
        let sr = self.support_reactions(walls);
        let d_abs = -g.mid.mean_displacement(p).y;
        let d_sup = -0.5 * (g.left.mean_displacement(p).y + g.right.mean_displacement(p).y);
        let d_rel = d_abs - d_sup;
        let d = match self.config.deflection_reference {
            DeflectionReference::Absolute => d_abs,
            DeflectionReference::Supports => d_rel,
        };
        let (span, load_span, depth) = (self.span, self.load_span, self.depth);
        Sample {
            strain: flexural_strain(d, span, load_span, depth),
            stress: flexural_stress(load, span, load_span, self.t, depth),
            limit_measure: d,
            lateral_measure: 0.0,
            stop: None,
            extra: FlexureSample {
                load,
                deflection: d_abs,
                relative_deflection: d_rel,
                support_reactions: sr,
            },
        }
    }

    /// The deflection limit of the stop rule (m).
    pub(crate) fn deflection_limit(&self) -> f64 {
        self.config.max_deflection_over_span * self.span
    }

    /// The result: the elastic load–deflection slopes over the modulus window.
    pub(crate) fn finish(
        &self,
        mut driven: Driven<FlexureSample>,
        seating: Seating,
        gauge_sizes: [usize; 3],
    ) -> FlexureResult {
        let config = self.config;
        let (mut stiffness, mut relative_stiffness) = (None, None);
        if let Some(w) = driven.secant_modulus(config.modulus_window) {
            let load = driven.series(|e| e.load);
            let d_abs = driven.series(|e| e.deflection);
            let d_rel = driven.series(|e| e.relative_deflection);
            let d = match config.deflection_reference {
                DeflectionReference::Absolute => &d_abs,
                DeflectionReference::Supports => &d_rel,
            };
            stiffness = secant(d, &load, w);
            relative_stiffness = secant(&d_rel, &load, w);
        }
        FlexureResult {
            config: config.clone(),
            curve: driven.curve,
            samples: driven.extras,
            measurements: driven.measurements,
            stiffness,
            relative_stiffness,
            span: self.span,
            load_span: self.load_span,
            depth: self.depth,
            seating,
            gauge_sizes,
        }
    }
}

/// The centre of a circle of radius `rc` near the abscissa `x0` that touches the particles
/// from below (`side` = −1) or above (`side` = +1) without overlapping any of them, and the
/// particle it rests on. Not `centred`: at `x0` ([`touching_centre`]). `centred`: moved
/// horizontally onto the centre of the disk it rests on, so that the contact normal is
/// vertical. A fixed frictionless circle that touches a disk a distance Δx off the disk's
/// centre line pushes along the tilted normal, F_x/F_y = Δx/√((r_c + r)² − Δx²), a thrust
/// no roller has. The circle moves to the abscissa of the disk it rests on, then to that of
/// the disk it rests on there, until it rests on the same disk twice; each move lowers
/// (raises) the circle strictly, so the walk ends within as many moves as there are
/// particles.
fn resting_on(
    p: &Particles,
    x0: f64,
    rc: f64,
    side: f64,
    centred: bool,
) -> Result<(Vec2, ParticleId), ProtocolError> {
    let (mut x, (mut y, mut k)) = (x0, touching_centre(p, x0, rc, side)?);
    if centred {
        for _ in 0..p.len() {
            x = p.position[k.index()].x;
            let (y_there, met) = touching_centre(p, x, rc, side)?;
            y = y_there;
            if met == k {
                break;
            }
            k = met;
        }
    }
    Ok((Vec2::new(x, y), k))
}

/// Height of the centre of a circle of radius `rc` at abscissa `xc` that touches the particles
/// from below (`side` = −1) or above (`side` = +1) without overlapping any of them, and the
/// particle it rests on: the one that first meets it (the first in id order on a tie).
fn touching_centre(
    p: &Particles,
    xc: f64,
    rc: f64,
    side: f64,
) -> Result<(f64, ParticleId), ProtocolError> {
    let mut best: Option<(f64, usize)> = None;
    for (k, (x, &r)) in p.position.iter().zip(&p.radius).enumerate() {
        let reach = rc + r;
        let dx = x.x - xc;
        if dx.abs() >= reach {
            continue;
        }
        let y = x.y + side * (reach * reach - dx * dx).sqrt();
        let further = |b: f64| if side > 0.0 { y > b } else { y < b };
        if best.is_none_or(|(b, _)| further(b)) {
            best = Some((y, k));
        }
    }
    best.map(|(y, k)| (y, ParticleId(k as u32)))
        .ok_or(ProtocolError::EmptyGauge {
            gauge: "support or punch: no particle beneath or above it",
        })
}
