//! Stage 2 of the genesis: relaxation inside rigid, frictionless walls with the linear law and
//! high local damping (fistPkg calming, density scaling, grain scaling to the packing
//! pressure, balanced states; `docs/theory.md §"Genesis"`), and the balance helpers the later
//! stages share.

use std::time::Instant;

use mesodem_contact::{FlatJointedMaterial, LinearLaw, MaterialContact};
use mesodem_core::{Particles, Vec2};
use mesodem_integrator::{IntegratorParams, TimeStepParams};
use mesodem_scene::{BalanceParams, Scene, SceneBuilder, SceneError, WallSet, Walls};

use super::{GenesisParams, GenesisStageRecord, scene_err};
use crate::error::PackingError;

/// Largest overlap over the smaller diameter that the calming stage accepts (fistPkg: 0.25).
const CALM_OVERLAP: f64 = 0.25;

/// Balanced ratio of the intermediate states of grain scaling: loose, since only the full
/// balance that follows decides the pressure.
const SCALING_BALANCE: f64 = 1e-2;

/// Verlet skin of the genesis scenes over the mean radius: the packing creeps through its
/// rearrangements for thousands of cycles, and a wider skin than the scene default (0.1)
/// saves most neighbour rebuilds for a few more candidate pairs.
const GENESIS_SKIN: f64 = 0.5;

/// Time-step safety factor of the static stages. The density scaling (`equalise_masses`) gives
/// every particle m_i ≥ 2k_i τ², so by Gershgorin's theorem the largest translational eigenvalue of M⁻¹K is
/// at most 2k_i/m_i ≤ 1/τ² and central differences are stable up to Δt = 2τ; the stiffness
/// estimate with s = 1 gives Δt ≈ 1.2–1.4 τ, a margin of 1.4 for contacts that appear before
/// the next re-estimate. (The protocols keep the general 0.8.)
const GENESIS_STEP: TimeStepParams = TimeStepParams { safety: 1.0 };

/// Extra grain-scaling rounds allowed when the full balance moves the pressure off target.
const PRESSURE_ROUNDS: usize = 3;
/// The packing after stage 2: its scene (particles, contacts, the box walls), the mean wall
/// pressure reached (Pa) and the force floor F_ref of the balanced ratio (N).
pub(super) struct Relaxed {
    pub scene: Scene<FlatJointedMaterial, WallSet<LinearLaw>>,
    pub pressure: f64,
    pub floor: f64,
}

/// Relaxes `particles` under `law` in the box of the outline: calming, density scaling, a
/// coarse balance, then grain scaling to `params.packing_pressure` (when given) and the full
/// balance. Pushes its stage records to `stages`.
pub(super) fn relax(
    params: &GenesisParams,
    law: FlatJointedMaterial,
    particles: Particles,
    stages: &mut Vec<GenesisStageRecord>,
) -> Result<Relaxed, PackingError> {
    let g = params.geometry;
    let walls = box_walls(Vec2::ZERO, Vec2::new(g.width, g.height), law.linear)?;
    let mean_r = particles.radius.iter().sum::<f64>() / particles.len().max(1) as f64;
    let builder = Scene::builder(particles, law)
        .walls(walls)
        .skin(GENESIS_SKIN * mean_r);
    let mut scene = build_scene(builder, params, "build")?;
    let balance = full_balance(params)?;
    stages.push(calm(&mut scene, CALM_OVERLAP, params.max_cycles)?);
    equalise_masses(&mut scene)?;
    let coarse = BalanceParams::new(1e-3_f64.max(params.balance_tol), params.max_cycles)
        .map_err(scene_err("balance"))?;
    let mean_d =
        2.0 * scene.particles().radius.iter().sum::<f64>() / scene.particles().len().max(1) as f64;
    let reference_pressure = params.packing_pressure.unwrap_or(1e6);
    let floor = reference_pressure * mean_d * params.thickness;
    stages.push(solve(&mut scene, &coarse, floor, "relax")?);
    let mut pressure = wall_pressure(&scene);
    if let Some(target) = params.packing_pressure {
        // grain scaling between loosely balanced states, then the full balance; the pressure
        // drifts a little on the way to 1e-5, so the pair is repeated while it is off target
        let loose = BalanceParams::new(SCALING_BALANCE.max(params.balance_tol), params.max_cycles)
            .map_err(scene_err("balance"))?;
        let tol = params.pressure_tolerance;
        // the full balance only ever lowered the pressure (the last rearrangements relax
        // it, by up to 10 %), so the scaling aims at the upper half of the band
        let aim = target * (1.0 + 0.5 * tol);
        for round in 0..=PRESSURE_ROUNDS {
            stages.push(grain_scaling(
                &mut scene,
                aim,
                0.5 * tol / (1.0 + 0.5 * tol),
                &loose,
                floor,
            )?);
            stages.push(solve(&mut scene, &balance, floor, "balance at pressure")?);
            pressure = wall_pressure(&scene);
            if (pressure - target).abs() <= tol * target {
                break;
            }
            if round == PRESSURE_ROUNDS {
                return Err(PackingError::Scene {
                    stage: "balance at pressure",
                    source: SceneError::NotBalanced {
                        cycles: stages.iter().map(|s| s.cycles).sum(),
                        ratio: pressure,
                        tol: target,
                    },
                });
            }
        }
    } else {
        stages.push(solve(&mut scene, &balance, floor, "balance at pressure")?);
    }
    Ok(Relaxed {
        scene,
        pressure,
        floor,
    })
}

/// The integrator of every genesis scene: local damping `params.damping`.
pub(super) fn integrator(params: &GenesisParams) -> Result<IntegratorParams, PackingError> {
    Ok(IntegratorParams::new().with_damping(params.damping)?)
}

/// A genesis scene: `builder` with `params.threads` and the genesis [`integrator`], built; a
/// failure is a scene error of `stage`.
pub(super) fn build_scene<W: Walls>(
    builder: SceneBuilder<FlatJointedMaterial, W>,
    params: &GenesisParams,
    stage: &'static str,
) -> Result<Scene<FlatJointedMaterial, W>, PackingError> {
    builder
        .threads(params.threads)
        .integrator(integrator(params)?)
        .build()
        .map_err(scene_err(stage))
}

/// The full balance of the genesis: `params.balance_tol` within `params.max_cycles`.
pub(super) fn full_balance(params: &GenesisParams) -> Result<BalanceParams, PackingError> {
    BalanceParams::new(params.balance_tol, params.max_cycles).map_err(scene_err("balance"))
}

/// Four frictionless segment walls along the rectangle [min, max] (counter-clockwise from the
/// bottom edge: bottom, right, top, left).
pub(super) fn box_walls(
    min: Vec2,
    max: Vec2,
    law: LinearLaw,
) -> Result<WallSet<LinearLaw>, PackingError> {
    let mut walls = WallSet::new(law);
    let corners = [min, Vec2::new(max.x, min.y), max, Vec2::new(min.x, max.y)];
    for k in 0..4 {
        walls
            .add_segment(corners[k], corners[(k + 1) % 4])
            .map_err(scene_err("walls"))?;
    }
    Ok(walls)
}

fn refresh_time_step<W: Walls>(
    scene: &mut Scene<FlatJointedMaterial, W>,
) -> Result<(), PackingError> {
    let dt = match scene.stable_time_step(&GENESIS_STEP) {
        Ok(dt) => dt,
        // no contact anywhere (a loose packing between grain-scaling steps): the step of a
        // particle with a full set of the stiffest contacts
        Err(SceneError::Integrator {
            source: mesodem_integrator::IntegratorError::NoStiffness,
        }) => {
            let k = fallback_stiffness(scene);
            let p = scene.particles();
            let m = p.mass.iter().copied().fold(f64::INFINITY, f64::min);
            0.8 * (m / k).sqrt()
        }
        Err(e) => return Err(scene_err("time step")(e)),
    };
    scene.set_time_step(dt).map_err(scene_err("time step"))
}

/// Stiffness of a particle with six contacts of the stiffest phase, 6·2t·E*_max (N/m): an upper
/// bound of a disk's contact stiffness sum in a 2-D packing, for steps taken without contacts.
fn fallback_stiffness<W: Walls>(scene: &Scene<FlatJointedMaterial, W>) -> f64 {
    let m = scene.law().joint.params().materials;
    6.0 * 2.0 * scene.particles().thickness * m.paste.modulus.max(m.aggregate.modulus)
}

/// Cycles until the balanced ratio ⟨|F_unbal|⟩ / max(⟨|F_c|⟩, F_ref) < tol, with
/// F_ref = P_m·d̄·t the typical contact force at the packing pressure (the ratio of Yang et al.
/// 2026, §4.3.2; the floor CHOSEN, `docs/theory.md §"Genesis"`, step 7). The floor keeps the
/// paper's ratio meaningful when the joints were installed force-free and the walls are gone
/// (then ⟨|F_c|⟩ → 0 and the plain ratio is noise over noise).
pub(super) fn solve<W: Walls>(
    scene: &mut Scene<FlatJointedMaterial, W>,
    balance: &BalanceParams,
    force_floor: f64,
    stage: &'static str,
) -> Result<GenesisStageRecord, PackingError> {
    let t = Instant::now();
    for cycles in 1..=balance.max_cycles {
        scene.step().map_err(scene_err(stage))?;
        let r = scene.stats();
        let ratio = r.mean_unbalanced / r.mean_contact_force.max(force_floor);
        if ratio < balance.tol {
            return Ok(GenesisStageRecord {
                stage: stage.into(),
                cycles,
                ratio,
                seconds: t.elapsed().as_secs_f64(),
            });
        }
    }
    let r = scene.stats();
    Err(PackingError::Scene {
        stage,
        source: SceneError::NotBalanced {
            cycles: balance.max_cycles,
            ratio: r.mean_unbalanced / r.mean_contact_force.max(force_floor),
            tol: balance.tol,
        },
    })
}

/// fistPkg calming: cycle in bursts of 5 steps, zeroing all velocities after each, until the
/// largest overlap over the smaller diameter is ≤ `limit` (fistPkg: 0.25); the time step is
/// re-estimated as contacts appear.
fn calm<W: Walls>(
    scene: &mut Scene<FlatJointedMaterial, W>,
    limit: f64,
    max_cycles: u64,
) -> Result<GenesisStageRecord, PackingError> {
    let t = Instant::now();
    let mut cycles = 0;
    loop {
        if cycles % 50 == 0 {
            refresh_time_step(scene)?;
        }
        for _ in 0..5 {
            scene.step().map_err(scene_err("calm"))?;
        }
        cycles += 5;
        let p = scene.particles_mut();
        p.velocity.fill(Vec2::ZERO);
        p.spin.fill(0.0);
        let worst = max_overlap_ratio(scene);
        if worst <= limit {
            break;
        }
        if cycles >= max_cycles {
            return Err(PackingError::Scene {
                stage: "calm",
                source: SceneError::NotBalanced {
                    cycles,
                    ratio: worst,
                    tol: limit,
                },
            });
        }
    }
    refresh_time_step(scene)?;
    Ok(GenesisStageRecord {
        stage: "calm".into(),
        cycles,
        ratio: scene.stats().ratio,
        seconds: t.elapsed().as_secs_f64(),
    })
}

/// Largest overlap over the smaller diameter among the active contacts.
fn max_overlap_ratio<W: Walls>(scene: &Scene<FlatJointedMaterial, W>) -> f64 {
    let p = scene.particles();
    scene
        .contacts()
        .iter()
        .fold(0.0, |m: f64, (_, i, j, _, _)| {
            let (i, j) = (i.index(), j.index());
            let overlap = p.radius[i] + p.radius[j] - (p.position[j] - p.position[i]).length();
            m.max(overlap / (2.0 * p.radius[i].min(p.radius[j])))
        })
}

/// Mean wall pressure p = ½(F_x/(H t) + F_y/(W t)) from the right and top walls (Pa).
fn wall_pressure(scene: &Scene<FlatJointedMaterial, WallSet<LinearLaw>>) -> f64 {
    let w = scene.walls().walls();
    let t = scene.particles().thickness;
    let (width, height) = match (w[0].shape, w[1].shape) {
        (
            mesodem_scene::WallShape::Segment { a, b },
            mesodem_scene::WallShape::Segment { a: c, b: d },
        ) => ((b - a).length(), (d - c).length()),
        _ => (1.0, 1.0),
    };
    0.5 * (w[1].reaction_force.x.abs() / (height * t) + w[2].reaction_force.y.abs() / (width * t))
}

/// Grain scaling to the pressure `target` (fistPkg `ft_grainScaling`; `docs/theory.md §"Genesis"`):
/// all radii are multiplied by 1 + α and the packing re-equilibrated (balanced ratio below
/// `balance.tol`), until the mean wall pressure p is within `tolerance` of the target. Once the packing
/// is jammed (more contacts than particles) α = (P_m − p)·2At / Σ_c K_n L² (a uniform radius
/// change α·L per contact changes the mean stress by Σ K_n α L²/(2At)), limited to ±0.5 %,
/// and from the second step on the secant through the last two (factor, pressure) points
/// (the affine formula overestimates the packing's stiffness, non-affine relaxation softens it);
/// before that the radii grow by 0.2 % a time; once the pressure is bracketed, a guess outside
/// the bracket is replaced by bisection. Masses follow the radii.
fn grain_scaling(
    scene: &mut Scene<FlatJointedMaterial, WallSet<LinearLaw>>,
    target: f64,
    tolerance: f64,
    balance: &BalanceParams,
    force_floor: f64,
) -> Result<GenesisStageRecord, PackingError> {
    let t = Instant::now();
    let area = {
        let w = scene.walls().walls();
        match (w[0].shape, w[1].shape) {
            (
                mesodem_scene::WallShape::Segment { a, b },
                mesodem_scene::WallShape::Segment { a: c, b: d },
            ) => (b - a).length() * (d - c).length(),
            _ => 1.0,
        }
    };
    let thickness = scene.particles().thickness;
    let mut cycles = 0;
    // cumulative radius factor, with a bracket (p < target below, p > target above)
    let (mut scale, mut lo, mut hi) = (1.0f64, None::<f64>, None::<f64>);
    let mut previous: Option<(f64, f64)> = None;
    for _ in 0..200 {
        let p = wall_pressure(scene);
        if (p - target).abs() <= tolerance * target {
            return Ok(GenesisStageRecord {
                stage: "grain scaling".into(),
                cycles,
                ratio: p,
                seconds: t.elapsed().as_secs_f64(),
            });
        }
        if p < target {
            lo = Some(scale);
        } else {
            hi = Some(scale);
        }
        let mut sum = 0.0;
        let mut touching = 0usize;
        {
            let part = scene.particles();
            for (_, i, j, state, _) in scene.contacts().iter() {
                let (i, j) = (i.index(), j.index());
                let l = (part.position[j] - part.position[i]).length();
                if l < part.radius[i] + part.radius[j]
                    && let MaterialContact::Linear(s) = state
                {
                    sum += s.normal_stiffness * l * l;
                    touching += 1;
                }
            }
        }
        let secant = previous.and_then(|(s0, p0)| {
            let slope = (p - p0) / (scale - s0);
            (slope.is_finite() && slope > 0.0).then(|| scale + (target - p) / slope)
        });
        previous = Some((scale, p));
        let guess = if let Some(g) = secant {
            g.clamp(scale * (1.0 - 5e-3), scale * (1.0 + 5e-3))
        } else if touching > scene.particles().len() / 2 && sum > 0.0 {
            scale * (1.0 + ((target - p) * 2.0 * area * thickness / sum).clamp(-5e-3, 5e-3))
        } else {
            scale * 1.002
        };
        let next = match (lo, hi) {
            (Some(a), Some(b)) if !(guess > a && guess < b) => 0.5 * (a + b),
            _ => guess,
        };
        let part = scene.particles_mut();
        let f = next / scale;
        for k in 0..part.len() {
            part.radius[k] *= f;
        }
        scale = next;
        // radii changed: force a neighbour rebuild, re-equalise the masses, re-equilibrate
        scene
            .modify_contacts_within(0.0, |_, _, _| {})
            .map_err(scene_err("grain scaling"))?;
        equalise_masses(scene)?;
        cycles += solve(scene, balance, force_floor, "grain scaling")?.cycles;
    }
    Err(PackingError::Scene {
        stage: "grain scaling",
        source: SceneError::NotBalanced {
            cycles,
            ratio: wall_pressure(scene),
            tol: target,
        },
    })
}

/// Density scaling for the static stages of the genesis (CHOSEN, `docs/theory.md §"Genesis"`, step
/// 6; Itasca PFC "Timestep Determination" for the stiffness sums): each particle gets the mass
/// m_i = max(2k_i, k₉₀) τ² (k_i its contact stiffness sum, k₉₀ the 90th percentile over the
/// particles) and I_i = ½m_iR_i², so the heavy aggregates settle about as fast as the paste
/// while every particle may double its stiffness (new contacts) before its step becomes
/// critical. A balanced state does not depend on the masses; [`generate`](super::generate)
/// restores the true masses at the end. Then the time step is re-estimated.
pub(super) fn equalise_masses<W: Walls>(
    scene: &mut Scene<FlatJointedMaterial, W>,
) -> Result<(), PackingError> {
    let k = scene.stiffness_per_particle();
    let mut sorted: Vec<f64> = k
        .iter()
        .map(|d| d.translational)
        .filter(|&x| x > 0.0)
        .collect();
    sorted.sort_by(f64::total_cmp);
    let floor = if sorted.is_empty() {
        fallback_stiffness(scene)
    } else {
        sorted[(sorted.len() * 9) / 10]
    };
    let tau2 = 1e-12;
    let p = scene.particles_mut();
    for (i, ki) in k.iter().enumerate() {
        p.mass[i] = (2.0 * ki.translational).max(floor) * tau2;
        p.inertia[i] = 0.5 * p.mass[i] * p.radius[i] * p.radius[i];
    }
    refresh_time_step(scene)
}
