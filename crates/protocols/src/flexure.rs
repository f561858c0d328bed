//! Four-point flexure (Yang et al. 2026, §4.3.2; ASTM C1609 third-point loading;
//! `docs/theory.md §"Four-point flexure"`).
//!
//! Two circular rigid supports under the beam, their centres `support_inset` (2.5 mm) from the
//! ends, and two circular punches on top at the third points of the span. The beam is seated
//! under gravity to the balanced ratio with the punches at rest, then the punches move down at
//! `punch_velocity` (5 mm/s). Measured: the total punch force P, the mid-span deflection δ from
//! a gauge of bottom mid-span particles (and, for the continuum check, δ relative to the
//! bottom particles above the supports), the support reactions. Flexural stress
//! σ = 3P(L − s)/(2bd²) = PL/(bd²) (ASTM C1609, Eq. 1) and equivalent strain
//! ε = 12dδ/(3L² − 4a²) = 108dδ/(23L²) (Euler–Bernoulli; DERIVED).
//! The test stops after a post-peak drop or at the deflection limit.

use mesodem_core::checks::{at_least, in_closed, in_open, positive};
use mesodem_core::{Interval, InvalidValue, Vec2};
use mesodem_packing::Specimen;
use mesodem_scene::{BalanceParams, FlexureScene, Gravity, Scene, SceneError, WallSet};
use serde::{Deserialize, Serialize};

use crate::beam_theory::{flexural_strain, flexural_stress};
use crate::checkpoint::{LoadingProgress, SavableLaw};
use crate::compression::validate_window;
pub use crate::flexure_config::{DeflectionReference, FlexureConfig, SUPPORT_FRICTION};
use crate::harness::{Harness, HarnessConfig};
use crate::loading_loop::{Observers, Ramp, Sample, StopRule, drive};
use crate::measurements::secant;
use crate::strain_gauge::Gauge;
use crate::trajectory_store::{ReuseError, ReuseRun, ServedRun, StrengthFamily, TrajectoryStore};
use crate::{
    Checkpoint, CheckpointError, CurvePoint, FlexureStage, GaugeState, Measurements,
    ProtocolConfig, ProtocolError, RunConfig,
};

impl ProtocolConfig for FlexureConfig {
    fn validate(&self) -> Result<(), ProtocolError> {
        in_closed("punch_velocity", self.punch_velocity, 1e-9, 1e3)?;
        in_closed("ramp_time", self.ramp_time, 0.0, 1.0)?;
        positive("support_inset", self.support_inset)?;
        positive("support_radius", self.support_radius)?;
        positive("punch_radius", self.punch_radius)?;
        in_open("load_span_fraction", self.load_span_fraction, 0.0, 1.0)?;
        positive("gauge_width", self.gauge_width)?;
        in_closed("gauge_depth_radii", self.gauge_depth_radii, 0.1, 10.0)?;
        in_open("post_peak_fraction", self.post_peak_fraction, 0.0, 1.0)?;
        in_closed(
            "max_deflection_over_span",
            self.max_deflection_over_span,
            1e-9,
            0.2,
        )?;
        in_closed("gravity", self.gravity, 0.0, 1e4)?;
        in_closed("seat_tolerance", self.seat_tolerance, 1e-300, 1.0)?;
        at_least("seat_max_cycles", self.seat_max_cycles as f64, 1.0)?;
        if let Some(a) = self.seat_damping {
            in_closed("seat_damping", a, 0.0, 0.999_999)?;
        }
        validate_window("modulus_window", self.modulus_window)?;
        self.run.validate()
    }
}

impl HarnessConfig for FlexureConfig {
    fn run_mut(&mut self) -> &mut RunConfig {
        &mut self.run
    }
}

/// Flexure-specific values of one curve point.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct FlexureSample {
    /// Total punch force P (N), positive pressing down on the beam.
    pub load: f64,
    /// Downward displacement of the mid-span gauge (m).
    pub deflection: f64,
    /// Mid-span deflection relative to the bottom particles above the supports (m).
    pub relative_deflection: f64,
    /// Upward reactions of the `[left, right]` supports on the beam (N).
    pub support_reactions: [f64; 2],
}

/// Seating stage figures.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Seating {
    /// Cycles run.
    pub cycles: u64,
    /// Final balanced ratio.
    pub ratio: f64,
    /// Support reactions after seating (N), which carry the beam's weight.
    pub support_reactions: [f64; 2],
}

/// Result of a four-point flexure test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlexureResult {
    /// The configuration used.
    pub config: FlexureConfig,
    /// Flexural stress–equivalent strain curve.
    pub curve: Vec<CurvePoint>,
    /// Load, deflections and reactions, one per curve point.
    pub samples: Vec<FlexureSample>,
    /// Peak (the flexural strength), flexural modulus, cracks, networks, energies.
    pub measurements: Measurements,
    /// Elastic load–deflection slope P/δ over the modulus window (N/m), with δ per
    /// `deflection_reference`.
    pub stiffness: Option<f64>,
    /// Elastic slope P/δ_rel with the deflection relative to the supports (N/m).
    pub relative_stiffness: Option<f64>,
    /// Support span L (m).
    pub span: f64,
    /// Punch spacing s (m).
    pub load_span: f64,
    /// Beam depth d (the outline height, m).
    pub depth: f64,
    /// Seating stage.
    pub seating: Seating,
    /// Particles in the mid-span, left and right support gauges.
    pub gauge_sizes: [usize; 3],
}

/// Runs the four-point flexure test on the beam `specimen` under `law`; supports and punches
/// use `wall_law`. With `config.run.checkpoint` it writes checkpoints during seating and
/// loading and, with `resume`, continues from an existing one (bitwise the uninterrupted
/// result; see [`crate::checkpoint`]).
pub fn run_flexure<L, WL, P>(
    specimen: &Specimen<L::State, P>,
    law: L,
    wall_law: WL,
    config: &FlexureConfig,
) -> Result<FlexureResult, ProtocolError>
where
    L: SavableLaw + Clone,
    WL: SavableLaw + Clone,
{
    run_flexure_observed(specimen, law, wall_law, config, &mut [])
}

/// [`run_flexure`] with `observers` called during the loading stage: each sees loading step 0
/// and every multiple of its period, and `finish` once at the end (frame writers for
/// ParaView, recorders). They never change the result. Seating is not observed.
pub fn run_flexure_observed<L, WL, P>(
    specimen: &Specimen<L::State, P>,
    law: L,
    wall_law: WL,
    config: &FlexureConfig,
    observers: &mut Observers<'_, FlexureScene<L, WL>>,
) -> Result<FlexureResult, ProtocolError>
where
    L: SavableLaw + Clone,
    WL: SavableLaw + Clone,
{
    flexure(specimen, law, wall_law, config, observers, None)
}

/// [`run_flexure`] served by `store` (exact trajectory reuse,
/// [`crate::trajectory_store`]): a run the store can restart skips its seating (the seating
/// and gauges are the earlier run's: every decision before the snapshot was the same) and
/// continues from the latest admitted loading snapshot; every run is recorded for the next.
/// The result is bitwise the one [`run_flexure`] gives. `observers` as in
/// [`run_flexure_observed`] (a restart is taken only where they miss no step).
pub fn run_flexure_reusing<L, WL, P>(
    specimen: &Specimen<L::State, P>,
    law: L,
    wall_law: WL,
    config: &FlexureConfig,
    store: &mut TrajectoryStore,
    observers: &mut Observers<'_, FlexureScene<L, WL>>,
) -> Result<FlexureResult, ProtocolError>
where
    L: StrengthFamily + Clone,
    WL: SavableLaw + Clone + 'static,
{
    type State<L, WL> = <FlexureScene<L, WL> as crate::saved_scene::SavedScene>::State;
    let mut reuse = Harness::served_run::<_, _, _, _, _, State<L, WL>, FlexureSample>(
        store, "flexure", config, specimen, &law, &wall_law,
    )?;
    flexure(specimen, law, wall_law, config, observers, Some(&mut reuse))
}

/// The body of the flexure runs, served by `reuse` when given.
fn flexure<L, WL, P>(
    specimen: &Specimen<L::State, P>,
    law: L,
    wall_law: WL,
    config: &FlexureConfig,
    observers: &mut Observers<'_, FlexureScene<L, WL>>,
    mut reuse: Option<&mut dyn ServedRun<FlexureScene<L, WL>, FlexureSample, FlexureStage>>,
) -> Result<FlexureResult, ProtocolError>
where
    L: SavableLaw + Clone,
    WL: SavableLaw + Clone,
{
    let (harness, prep) = Harness::open("flexure", config, specimen, &law, &wall_law)?;
    let run = &config.run;
    let width = prep.max.x - prep.min.x;
    let depth = prep.max.y - prep.min.y;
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
    let xm = 0.5 * (prep.min.x + prep.max.x);
    let t = prep.particles.thickness;

    let mut walls = WallSet::new(wall_law);
    let (rs, rp) = (config.support_radius, config.punch_radius);
    let xs = [
        prep.min.x + config.support_inset,
        prep.max.x - config.support_inset,
    ];
    let pp = &prep.particles;
    let ys = [
        touching_centre(pp, xs[0], rs, -1.0)?,
        touching_centre(pp, xs[1], rs, -1.0)?,
    ];
    let xp = [xm - 0.5 * load_span, xm + 0.5 * load_span];
    let yp = [
        touching_centre(pp, xp[0], rp, 1.0)?,
        touching_centre(pp, xp[1], rp, 1.0)?,
    ];
    let supports = [
        walls.add_circle(Vec2::new(xs[0], ys[0]), rs)?,
        walls.add_circle(Vec2::new(xs[1], ys[1]), rs)?,
    ];
    let punches = [
        walls.add_circle(Vec2::new(xp[0], yp[0]), rp)?,
        walls.add_circle(Vec2::new(xp[1], yp[1]), rp)?,
    ];
    let gravity = Gravity::new(Vec2::new(0.0, -config.gravity))?;
    let seat_damping = config.seat_damping.unwrap_or(run.damping);
    // a different seating damping rebuilds the scene after seating
    let rebuild = config
        .seat_damping
        .is_some_and(|a| (a - run.damping).abs() > f64::EPSILON);
    let loading_damping = if rebuild { run.damping } else { seat_damping };
    let mean_radius = prep.mean_radius;
    let build = |particles, contacts, walls, damping| -> Result<_, ProtocolError> {
        let b = Scene::builder(particles, law.clone())
            .walls(walls)
            .gravity(gravity)
            .contacts(contacts);
        Ok(run.configure(b, mean_radius, damping)?.build()?)
    };
    let balance = BalanceParams::new(config.seat_tolerance, config.seat_max_cycles)?;
    let reactions = |s: &FlexureScene<L, WL>, ids: &[mesodem_core::WallId; 2]| {
        let w = s.walls();
        let f = |k: usize| w.reaction(ids[k]).map_or(0.0, |(f, _)| f.y);
        [f(0), f(1)]
    };
    let ck = harness.checkpointer();
    let loaded = match &ck {
        Some(ck) => ck
            .load::<_, FlexureSample, FlexureStage>()?
            .map(|c| (ck, c)),
        None => None,
    };

    let (seating_resume, loading_resume) = match loaded {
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
    };

    // a checkpoint to resume comes first; a run that resumes one is not served
    let file_resume = seating_resume.is_some() || loading_resume.is_some();
    let restart = match &reuse {
        Some(r) if !file_resume => r.can_restart(observers),
        _ => false,
    };
    if let (Some(r), true) = (reuse.as_mut(), file_resume) {
        r.skip();
    }
    let (mut scene, seating, [mid, left, right], resume) = match loading_resume {
        None if restart => {
            let mut scene = build(prep.particles, prep.contacts, walls, loading_damping)?;
            ReuseRun::watch(&mut scene);
            let restarted = match reuse.as_mut() {
                Some(r) => r.restart(&mut scene, observers)?,
                None => None,
            };
            let Some((progress, FlexureStage::Loading { seating, gauges })) = restarted else {
                return Err(ProtocolError::Reuse(ReuseError::LostRestart));
            };
            let n = scene.particles().len();
            let [m, l, r] = gauges;
            let store_error = |e| ProtocolError::Checkpoint {
                path: "(trajectory store)".to_string(),
                source: e,
            };
            let gauges = [
                m.gauge("mid-span", n).map_err(store_error)?,
                l.gauge("left support", n).map_err(store_error)?,
                r.gauge("right support", n).map_err(store_error)?,
            ];
            (scene, seating, gauges, Some(progress))
        }
        Some((ck, state, seating, gauges, progress)) => {
            let mut scene = build(prep.particles, prep.contacts, walls, loading_damping)?;
            ck.restore(&mut scene, state)?;
            let n = scene.particles().len();
            let [m, l, r] = gauges;
            let gauges = [
                m.gauge("mid-span", n),
                l.gauge("left support", n),
                r.gauge("right support", n),
            ];
            let [m, l, r] = gauges.map(|g| g.map_err(|e| ck.error(e)));
            let progress = ck.check_progress(progress, &scene, run.max_steps)?;
            (scene, seating, [m?, l?, r?], Some(progress))
        }
        None => {
            let mut scene = build(prep.particles, prep.contacts, walls, seat_damping)?;
            if reuse.is_some() {
                ReuseRun::watch(&mut scene);
            }
            let mut done = 0;
            if let Some((ck, state, cycles)) = seating_resume {
                ck.restore(&mut scene, state)?;
                if cycles != scene.step_count() || cycles >= balance.max_cycles {
                    return Err(ck.error(CheckpointError::Inconsistent {
                        what: "seating cycles",
                        value: cycles,
                        limit: scene.step_count().min(balance.max_cycles - 1),
                    }));
                }
                done = cycles;
            }
            // the balanced-state solve of `Scene::solve_balanced`, step for step, with
            // checkpoints
            let mut seat = None;
            let mut cadence = ck.as_ref().map(|c| c.cadence());
            for cycles in done + 1..=balance.max_cycles {
                scene.step()?;
                let ratio = scene.report().ratio;
                if ratio < balance.tol {
                    seat = Some((cycles, ratio));
                    break;
                }
                if let (Some(ck), Some(cadence)) = (&ck, cadence.as_mut())
                    && cadence.due(cycles)
                {
                    let stage = FlexureStage::Seating { cycles };
                    ck.save(
                        &scene.snapshot(),
                        &stage,
                        None::<&LoadingProgress<FlexureSample>>,
                    )?;
                }
            }
            let Some((cycles, ratio)) = seat else {
                return Err(SceneError::NotBalanced {
                    cycles: balance.max_cycles,
                    ratio: scene.report().ratio,
                    tol: balance.tol,
                }
                .into());
            };
            let support_reactions = reactions(&scene, &supports).map(|f| -f);
            if rebuild {
                if let Some(r) = reuse.as_mut() {
                    // the seating's decisions, before its scene is replaced
                    r.carry(&mut scene)?;
                }
                let dt = scene.dt();
                let particles = scene.particles().clone();
                let contacts = scene.contacts().to_states();
                let walls = scene.walls().clone();
                scene = build(particles, contacts, walls, run.damping)?;
                scene.set_time_step(dt)?;
                if reuse.is_some() {
                    ReuseRun::watch(&mut scene);
                }
            }
            for &p in &punches {
                scene
                    .walls_mut()
                    .set_velocity(p, Vec2::new(0.0, -config.punch_velocity))?;
            }
            let p = scene.particles();
            let depth_reach = config.gauge_depth_radii * prep.mean_radius;
            let half = 0.5 * config.gauge_width;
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
            let gauges = [
                gauge_at("mid-span", xm)?,
                gauge_at("left support", xs[0])?,
                gauge_at("right support", xs[1])?,
            ];
            let seating = Seating {
                cycles,
                ratio,
                support_reactions,
            };
            (scene, seating, gauges, None)
        }
    };
    let gauge_sizes = [mid.members.len(), left.members.len(), right.members.len()];

    let stage = FlexureStage::Loading {
        seating,
        gauges: [
            GaugeState::of(&mid),
            GaugeState::of(&left),
            GaugeState::of(&right),
        ],
    };
    let save = harness.saver(&stage);
    if let Some(r) = reuse.as_mut()
        && !restart
        && !file_resume
    {
        r.record_from(&mut scene, &stage)?;
    }

    let limit = config.max_deflection_over_span * span;
    let rule = StopRule::axial(config.post_peak_fraction, Some(limit));
    let reference = config.deflection_reference;
    let mut speed = |s: &mut FlexureScene<L, WL>, f: f64| -> Result<(), ProtocolError> {
        for &p in &punches {
            s.set_wall_velocity(p, Vec2::new(0.0, -f * config.punch_velocity))?;
        }
        Ok(())
    };
    let ramp = Ramp {
        time: config.ramp_time,
        set: &mut speed,
        control: None,
    };
    let mut driven = drive(
        &mut scene,
        run,
        rule,
        resume,
        save,
        ramp,
        observers,
        reuse.map(|r| r.recorder()),
        |s| {
            let pf = reactions(s, &punches);
            let load = pf[0] + pf[1];
            let sr = reactions(s, &supports).map(|f| -f);
            let p = s.particles();
            let d_abs = -mid.mean_displacement(p).y;
            let d_sup = -0.5 * (left.mean_displacement(p).y + right.mean_displacement(p).y);
            let d_rel = d_abs - d_sup;
            let d = match reference {
                DeflectionReference::Absolute => d_abs,
                DeflectionReference::Supports => d_rel,
            };
            Ok(Sample {
                strain: flexural_strain(d, span, load_span, depth),
                stress: flexural_stress(load, span, load_span, t, depth),
                limit_measure: d,
                lateral_measure: 0.0,
                extra: FlexureSample {
                    load,
                    deflection: d_abs,
                    relative_deflection: d_rel,
                    support_reactions: sr,
                },
            })
        },
    )?;

    let (mut stiffness, mut relative_stiffness) = (None, None);
    if let Some(w) = driven.secant_modulus(config.modulus_window) {
        let load = driven.series(|e| e.load);
        let d_abs = driven.series(|e| e.deflection);
        let d_rel = driven.series(|e| e.relative_deflection);
        let d = match reference {
            DeflectionReference::Absolute => &d_abs,
            DeflectionReference::Supports => &d_rel,
        };
        stiffness = secant(d, &load, w);
        relative_stiffness = secant(&d_rel, &load, w);
    }
    Ok(FlexureResult {
        config: config.clone(),
        curve: driven.curve,
        samples: driven.extras,
        measurements: driven.measurements,
        stiffness,
        relative_stiffness,
        span,
        load_span,
        depth,
        seating,
        gauge_sizes,
    })
}

/// Height of the centre of a circle of radius `rc` at abscissa `xc` that touches the particles
/// from below (`side` = −1) or above (`side` = +1) without overlapping any of them: the circle
/// rests on the particle that first meets it.
fn touching_centre(
    p: &mesodem_core::Particles,
    xc: f64,
    rc: f64,
    side: f64,
) -> Result<f64, ProtocolError> {
    let mut best: Option<f64> = None;
    for (x, &r) in p.position.iter().zip(&p.radius) {
        let reach = rc + r;
        let dx = x.x - xc;
        if dx.abs() >= reach {
            continue;
        }
        let y = x.y + side * (reach * reach - dx * dx).sqrt();
        best = Some(best.map_or(y, |b| if side > 0.0 { b.max(y) } else { b.min(y) }));
    }
    best.ok_or(ProtocolError::EmptyGauge {
        gauge: "support or punch: no particle beneath or above it",
    })
}
