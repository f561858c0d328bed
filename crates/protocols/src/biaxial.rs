//! Confined (biaxial) compression of a prism between four rigid walls (Itasca PFC2D, the
//! biaxial test; Potyondy & Cundall 2004, Int J Rock Mech Min Sci 41:1329, §3.1; Jaeger, Cook
//! & Zimmerman 2007, *Fundamentals of Rock Mechanics*, 4th ed., ch. 4).
//!
//! Two platens touch the specimen's lowest and highest particles, two side walls its leftmost
//! and rightmost ones; the walls are frictionless when `wall_law` is (PFC's biaxial walls
//! are). Each wall reads the mean stress on its face: the force the particles exert on it
//! over its loaded area, the current distance between the other two walls times the disk
//! thickness t (SI; PFC2D's unit thickness by default):
//!
//! ```text
//! σ₁ = ½(F_top − F_bottom) / (W·t),   σ_left = −F_left,x / (H·t),   σ_right = F_right,x / (H·t)
//! ```
//!
//! with W the side walls' and H the platens' separation (compression positive). The test
//! runs in two stages.
//!
//! 1. **Confinement.** All four walls are servo-controlled toward σ₃ (`confining_stress`) by
//!    the PFC wall servo ([`crate::wall_servo`]: speed G·(σ₃ − σ), G = α·A/(Σ K_n·Δt), capped
//!    so that no wall travels more than 10⁻³ of the mean particle radius R̄ in one step)
//!    until every wall reads σ₃ within `confinement_tolerance` and the balanced ratio is
//!    below `confinement_balance` (an isotropic state of stress σ₃).
//!    Reaching `confinement_max_steps` first is [`ProtocolError::NotConfined`]. At σ₃ = 0 the
//!    stage is skipped.
//! 2. **Axial loading.** The platens move toward the centre at `platen_velocity` each, after
//!    the half-cosine start ramp of compression, while the side walls stay under the servo
//!    holding σ₃. The curve is the deviatoric stress q = σ₁ − σ₃,m (σ₃,m the mean of the two
//!    side walls' readings) against the axial strain ε_a = (H₀ − H)/H₀; each sample keeps σ₁,
//!    both side walls' stresses and the lateral strain ε_l = (W − W₀)/W₀, with H₀ and W₀ the
//!    separations at the start of loading. The test stops when q falls below
//!    `post_peak_fraction` of its peak after a break, or at `max_strain`.
//!
//! Reported: the peak (q and σ₁ with the σ₃,m of the same sample,
//! [`BiaxialResult::strength_point`] for the strength envelope of [`crate::strength_envelope`]),
//! and how well the confinement
//! held, max |σ₃,m − σ₃|/σ₃ over the samples up to the peak
//! ([`BiaxialResult::confinement_error`]) and over the steady samples, those in whose sampling
//! interval no element broke ([`BiaxialResult::steady_confinement_error`]). The two differ by
//! the fracture bursts: a burst of tens of breaks within a few hundred steps dilates the
//! specimen faster than the proportional servo follows (its following error grows with the
//! speed it must move at, err = u·Σ K_n·Δt/(α·A)), and the side walls read a transient excess
//! of σ₃ for a few samples until they have given way.
//!
//! Checkpoints are written during the loading stage and carry the confinement's figures; a
//! resumed run skips the confinement (its end state is in the checkpoint's scene) and is
//! bitwise the uninterrupted one: the servo is a function of the scene's state.

use mesodem_core::checks::{in_closed, in_open, non_negative, positive};
use mesodem_core::{Vec2, WallId};
use mesodem_packing::Specimen;
use mesodem_scene::{CompressionScene, SceneParts, WallSet};
use serde::{Deserialize, Serialize};

use crate::checkpoint::SavableLaw;
use crate::harness::{Harness, HarnessConfig};
use crate::loading_loop::{Observers, Ramp, Sample, StepControl, StopRule, drive};
use crate::measurements::secant;
use crate::measurements::{validate_stop_rule, validate_window};
use crate::platens::close_platens;
pub use crate::samples::BiaxialSample;
pub use crate::stage_figures::Confinement;
use crate::wall_servo::servo_speed;
use crate::{CurvePoint, Measurements, ProtocolConfig, ProtocolError, RunConfig};

/// Largest wall displacement per step, in mean particle radii: the servo-controlled walls'
/// speed cap is this fraction of R̄ per Δt (on the quick prism, Δt ≈ 1e-8 s, about 10 m/s, a
/// thousand times the platen speed). It bounds the approach of a wall without contacts; the
/// servo's own gain sets the speed otherwise. A cap of ten times the platen speed let the side
/// walls read up to 30 % above σ₃ in fracture bursts (`docs/validation.md`).
const STEP_TRAVEL: f64 = 1e-3;

/// Configuration of the biaxial test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BiaxialConfig {
    /// Confining stress σ₃ held by the side walls (Pa, ≥ 0; default 10 MPa).
    pub confining_stress: f64,
    /// Speed of each platen toward the centre during loading (m/s; default 10 mm/s, the
    /// compression platens').
    pub platen_velocity: f64,
    /// Duration of the smooth start of the platens (s, ≥ 0; default 4e-5 s, as compression).
    pub ramp_time: f64,
    /// Stop when q falls below this fraction of its peak after the peak (default 0.7, as
    /// compression).
    pub post_peak_fraction: f64,
    /// Axial strain that ends the test in any case (-; default 0.02).
    pub max_strain: f64,
    /// Secant-modulus window as fractions of the peak of q (default 10 % and 40 %).
    pub modulus_window: [f64; 2],
    /// The confinement stage ends when every wall reads σ₃ within this fraction (default
    /// 0.005, a quarter of the 2 % the loading stage is judged by).
    pub confinement_tolerance: f64,
    /// ... and the balanced ratio is below this value (default 1e-3).
    pub confinement_balance: f64,
    /// Step cap of the confinement stage; reaching it is [`ProtocolError::NotConfined`]
    /// (default 2,000,000).
    pub confinement_max_steps: u64,
    /// Overhang of each wall beyond the specimen, as a fraction of the side it covers
    /// (default 0.5).
    pub wall_overhang: f64,
    /// Integration and bookkeeping (its `sample_every` also paces the confinement checks).
    pub run: RunConfig,
}

impl Default for BiaxialConfig {
    fn default() -> Self {
        Self {
            confining_stress: 10e6,
            platen_velocity: 10e-3,
            ramp_time: 4e-5,
            post_peak_fraction: 0.7,
            max_strain: 0.02,
            modulus_window: [0.1, 0.4],
            confinement_tolerance: 0.005,
            confinement_balance: 1e-3,
            confinement_max_steps: 2_000_000,
            wall_overhang: 0.5,
            run: RunConfig::default(),
        }
    }
}

impl ProtocolConfig for BiaxialConfig {
    fn validate(&self) -> Result<(), ProtocolError> {
        in_closed("confining_stress", self.confining_stress, 0.0, 1e10)?;
        in_closed("platen_velocity", self.platen_velocity, 1e-9, 1e3)?;
        in_closed("ramp_time", self.ramp_time, 0.0, 1.0)?;
        validate_stop_rule(self.post_peak_fraction, Some(self.max_strain))?;
        validate_window("modulus_window", self.modulus_window)?;
        in_open(
            "confinement_tolerance",
            self.confinement_tolerance,
            0.0,
            1.0,
        )?;
        non_negative("confinement_balance", self.confinement_balance)?;
        in_closed(
            "confinement_max_steps",
            self.confinement_max_steps as f64,
            1.0,
            1e12,
        )?;
        positive("wall_overhang", self.wall_overhang)?;
        self.run.validate()
    }
}

impl HarnessConfig for BiaxialConfig {
    fn run_mut(&mut self) -> &mut RunConfig {
        &mut self.run
    }
}

/// Result of a biaxial test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BiaxialResult {
    /// The configuration used.
    pub config: BiaxialConfig,
    /// Deviatoric stress q = σ₁ − σ₃,m (Pa) against the axial strain (-).
    pub curve: Vec<CurvePoint>,
    /// Axial and confining stresses, lateral strain, wall separations, one per curve point.
    pub samples: Vec<BiaxialSample>,
    /// Peak of q, secant modulus of q over ε_a, cracks, networks, energies.
    pub measurements: Measurements,
    /// The confinement stage.
    pub confinement: Confinement,
    /// σ₁ at the peak of q (Pa): the strength under σ₃.
    pub peak_axial_stress: Option<f64>,
    /// σ₃,m at the peak of q (Pa).
    pub peak_confining_stress: Option<f64>,
    /// Largest |σ₃,m − σ₃| over the samples up to the peak (Pa).
    pub max_confinement_deviation: Option<f64>,
    /// The same relative to σ₃ (-): max |σ₃,m − σ₃|/σ₃ up to the peak, fracture bursts
    /// included; `None` at σ₃ = 0.
    pub confinement_error: Option<f64>,
    /// max |σ₃,m − σ₃|/σ₃ over the steady samples up to the peak: those in whose sampling
    /// interval no element broke (the servo's own accuracy, without the fracture bursts);
    /// `None` at σ₃ = 0.
    pub steady_confinement_error: Option<f64>,
    /// Steady samples up to the peak, and all samples up to the peak; `None` without a peak.
    pub steady_samples: Option<[usize; 2]>,
    /// Poisson ratio Δε_l/Δε_a over the modulus window (2-D; under confinement).
    pub poisson_ratio: Option<f64>,
    /// Disk thickness t (m).
    pub thickness: f64,
}

impl BiaxialResult {
    /// (σ₃,m, σ₁) at the peak (Pa): one point of the strength envelope.
    #[must_use]
    pub fn strength_point(&self) -> Option<[f64; 2]> {
        Some([self.peak_confining_stress?, self.peak_axial_stress?])
    }

    /// The curve as CSV, one line per sample: step, time (s), axial and lateral strain (-),
    /// σ₁, σ₃,m, q, left and right wall stresses (Pa), broken elements in tension and shear.
    #[must_use]
    pub fn curve_csv(&self) -> String {
        let mut s = String::from(
            "step,time_s,axial_strain,lateral_strain,axial_stress_pa,confining_stress_pa,deviatoric_stress_pa,left_wall_stress_pa,right_wall_stress_pa,broken_tension,broken_shear\n",
        );
        for (c, x) in self.curve.iter().zip(&self.samples) {
            s.push_str(&format!(
                "{},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{},{}\n",
                c.step,
                c.time,
                c.strain,
                x.lateral_strain,
                x.axial_stress,
                x.confining_stress,
                c.stress,
                x.wall_stresses[0],
                x.wall_stresses[1],
                c.broken_tension,
                c.broken_shear
            ));
        }
        s
    }
}

/// The four walls and where their faces started.
#[derive(Debug, Clone, Copy)]
struct Rig {
    /// `[bottom, top, left, right]`.
    walls: [WallId; 4],
    /// Initial face positions: y of the platens, x of the side walls.
    faces: [f64; 4],
    thickness: f64,
}

/// One reading of the rig.
#[derive(Debug, Clone, Copy)]
struct Reading {
    /// Stresses on `[bottom, top, left, right]` (Pa, compression positive).
    stress: [f64; 4],
    height: f64,
    width: f64,
}

impl Rig {
    fn read<L: SavableLaw, WL: SavableLaw>(
        &self,
        s: &CompressionScene<L, WL>,
    ) -> Result<Reading, ProtocolError> {
        let w = s.walls();
        let mut f = [Vec2::ZERO; 4];
        let mut d = [Vec2::ZERO; 4];
        for k in 0..4 {
            let Some(wall) = w.wall(self.walls[k]) else {
                return Err(ProtocolError::EmptyGauge {
                    gauge: "biaxial walls",
                });
            };
            f[k] = wall.reaction_force;
            d[k] = wall.displacement;
        }
        let height = (self.faces[1] + d[1].y) - (self.faces[0] + d[0].y);
        let width = (self.faces[3] + d[3].x) - (self.faces[2] + d[2].x);
        let (a_platen, a_side) = (width * self.thickness, height * self.thickness);
        Ok(Reading {
            stress: [
                -f[0].y / a_platen,
                f[1].y / a_platen,
                -f[2].x / a_side,
                f[3].x / a_side,
            ],
            height,
            width,
        })
    }

    /// Sets the servo speeds of the walls `which` (indices into `[bottom, top, left, right]`)
    /// toward `target` from the reading `r`, capped at `cap`.
    fn servo<L: SavableLaw, WL: SavableLaw>(
        &self,
        s: &mut CompressionScene<L, WL>,
        r: &Reading,
        which: &[usize],
        target: f64,
        cap: f64,
    ) -> Result<(), ProtocolError> {
        // inward directions of [bottom, top, left, right]
        let inward = [Vec2::Y, -Vec2::Y, Vec2::X, -Vec2::X];
        for &k in which {
            let length = if k < 2 { r.width } else { r.height };
            let (stiffness, _) = s.wall_normal_stiffness(self.walls[k]);
            let u = servo_speed(
                target,
                r.stress[k],
                length * self.thickness,
                stiffness,
                s.dt(),
                cap,
            );
            s.set_wall_velocity(self.walls[k], u * inward[k])?;
        }
        Ok(())
    }
}

/// Runs the biaxial test on the prism `specimen` under `law`; wall contacts follow `wall_law`
/// (frictionless: give it μ = 0). With `config.run.checkpoint` it writes checkpoints during
/// loading and, with `resume`, continues from an existing one (bitwise the uninterrupted
/// result; see [`crate::checkpoint`]).
pub fn run_biaxial<L, WL, P>(
    specimen: &Specimen<L::State, P>,
    law: L,
    wall_law: WL,
    config: &BiaxialConfig,
) -> Result<BiaxialResult, ProtocolError>
where
    L: SavableLaw,
    WL: SavableLaw,
{
    run_biaxial_observed(specimen, law, wall_law, config, &mut [])
}

/// [`run_biaxial`] with `observers` called during the loading stage: each sees loading step
/// 0 and every multiple of its period, and `finish` once at the end. They never change the
/// result.
pub fn run_biaxial_observed<L, WL, P>(
    specimen: &Specimen<L::State, P>,
    law: L,
    wall_law: WL,
    config: &BiaxialConfig,
    observers: &mut Observers<'_, CompressionScene<L, WL>>,
) -> Result<BiaxialResult, ProtocolError>
where
    L: SavableLaw,
    WL: SavableLaw,
{
    let (harness, prep) = Harness::open("biaxial", config, specimen, &law, &wall_law)?;
    let run = &config.run;
    let (width, height) = (prep.right - prep.left, prep.top - prep.bottom);
    let t = prep.particles.thickness;

    let mut walls = WallSet::new(wall_law);
    let (ox, oy) = (config.wall_overhang * width, config.wall_overhang * height);
    let (x0, x1) = (prep.left - ox, prep.right + ox);
    let (y0, y1) = (prep.bottom - oy, prep.top + oy);
    let bottom = walls.add_segment(Vec2::new(x0, prep.bottom), Vec2::new(x1, prep.bottom))?;
    let top = walls.add_segment(Vec2::new(x0, prep.top), Vec2::new(x1, prep.top))?;
    let left = walls.add_segment(Vec2::new(prep.left, y0), Vec2::new(prep.left, y1))?;
    let right = walls.add_segment(Vec2::new(prep.right, y0), Vec2::new(prep.right, y1))?;
    let rig = Rig {
        walls: [bottom, top, left, right],
        faces: [prep.bottom, prep.top, prep.left, prep.right],
        thickness: t,
    };

    let mean_radius = prep.mean_radius;
    let mut scene = prep.into_scene(law, run, |b| b.walls(walls))?;

    let sigma3 = config.confining_stress;
    let v = config.platen_velocity;
    let cap = STEP_TRAVEL * mean_radius / scene.dt();
    let loaded =
        harness.resume_stage::<_, BiaxialSample, Confinement>(&mut scene, run.max_steps)?;
    let (confinement, resume) = match loaded {
        Some((stage, p)) => (stage, Some(p)),
        None => (confine(&mut scene, &rig, config, cap)?, None),
    };
    let save = harness.saver(&confinement);
    let (h0, w0) = (confinement.height, confinement.width);

    let rule = StopRule::axial(config.post_peak_fraction, Some(config.max_strain));
    let mut speed =
        |s: &mut CompressionScene<L, WL>, f: f64| close_platens(s, [bottom, top], f * v);
    let mut hold = |s: &mut CompressionScene<L, WL>| -> Result<(), ProtocolError> {
        let r = rig.read(s)?;
        rig.servo(s, &r, &[2, 3], sigma3, cap)
    };
    let ramp = Ramp {
        time: config.ramp_time,
        set: &mut speed,
        control: Some(&mut hold as &mut StepControl<'_, CompressionScene<L, WL>>),
    };
    let mut driven = drive(
        &mut scene,
        run,
        rule,
        resume,
        save,
        ramp,
        observers,
        None,
        |s| {
            let r = rig.read(s)?;
            let [_, _, sl, sr] = r.stress;
            let axial = 0.5 * (r.stress[0] + r.stress[1]);
            let confining = 0.5 * (sl + sr);
            let strain = (h0 - r.height) / h0;
            Ok(Sample {
                strain,
                stress: axial - confining,
                limit_measure: strain,
                lateral_measure: 0.0,
                stop: None,
                extra: BiaxialSample {
                    axial_stress: axial,
                    confining_stress: confining,
                    wall_stresses: [sl, sr],
                    lateral_strain: (r.width - w0) / w0,
                    height: r.height,
                    width: r.width,
                },
            })
        },
    )?;

    let mut poisson = None;
    if let Some(w) = driven.secant_modulus(config.modulus_window) {
        let strain: Vec<f64> = driven.curve.iter().map(|c| c.strain).collect();
        poisson = secant(&strain, &driven.series(|e| e.lateral_strain), w);
    }
    let peak = driven.measurements.peak.map(|p| p.index);
    let at_peak = peak.and_then(|k| driven.extras.get(k));
    let deviation_over = |samples: &[BiaxialSample]| {
        samples
            .iter()
            .map(|e| (e.confining_stress - sigma3).abs())
            .fold(0.0, f64::max)
    };
    let deviation = peak.map(|k| deviation_over(&driven.extras[..=k]));
    // the samples up to the peak with no element broken since the previous one
    let steady: Option<Vec<BiaxialSample>> = peak.map(|k| {
        let broken = |c: &CurvePoint| c.broken_tension + c.broken_shear;
        (0..=k)
            .filter(|&j| j == 0 || broken(&driven.curve[j]) == broken(&driven.curve[j - 1]))
            .map(|j| driven.extras[j])
            .collect()
    });
    let steady_deviation = steady.as_deref().map(deviation_over);
    let relative = |d: Option<f64>| d.filter(|_| sigma3 > 0.0).map(|d| d / sigma3);
    Ok(BiaxialResult {
        config: config.clone(),
        peak_axial_stress: at_peak.map(|e| e.axial_stress),
        peak_confining_stress: at_peak.map(|e| e.confining_stress),
        max_confinement_deviation: deviation,
        confinement_error: relative(deviation),
        steady_confinement_error: relative(steady_deviation),
        steady_samples: peak.zip(steady.as_ref()).map(|(k, v)| [v.len(), k + 1]),
        poisson_ratio: poisson,
        curve: driven.curve,
        samples: driven.extras,
        measurements: driven.measurements,
        confinement,
        thickness: t,
    })
}

/// The confinement stage (module docs): all four walls under the servo toward σ₃ until each
/// reads σ₃ within the tolerance and the scene is balanced; then the walls stop.
fn confine<L: SavableLaw, WL: SavableLaw>(
    scene: &mut CompressionScene<L, WL>,
    rig: &Rig,
    config: &BiaxialConfig,
    cap: f64,
) -> Result<Confinement, ProtocolError> {
    let sigma3 = config.confining_stress;
    let every = config.run.sample_every;
    let mut steps = 0;
    let mut r = rig.read(scene)?;
    let on_target = |r: &Reading| {
        r.stress
            .iter()
            .all(|&s| (s - sigma3).abs() <= config.confinement_tolerance * sigma3)
    };
    if sigma3 > 0.0 {
        loop {
            let ratio = scene.scene().stats().ratio;
            if steps > 0
                && steps % every == 0
                && on_target(&r)
                && ratio <= config.confinement_balance
            {
                break;
            }
            if steps >= config.confinement_max_steps {
                let worst = r
                    .stress
                    .iter()
                    .map(|&s| (s - sigma3).abs() / sigma3)
                    .fold(0.0, f64::max);
                return Err(ProtocolError::NotConfined {
                    steps,
                    target: sigma3,
                    error: worst,
                    ratio,
                });
            }
            rig.servo(scene, &r, &[0, 1, 2, 3], sigma3, cap)?;
            scene.step()?;
            steps += 1;
            r = rig.read(scene)?;
            for (k, &s) in r.stress.iter().enumerate() {
                if !s.is_finite() {
                    return Err(ProtocolError::NonFinite {
                        quantity: ["bottom stress", "top stress", "left stress", "right stress"][k],
                        value: s,
                        step: steps,
                    });
                }
            }
        }
    }
    for &w in &rig.walls {
        scene.set_wall_velocity(w, Vec2::ZERO)?;
    }
    Ok(Confinement {
        steps,
        wall_stresses: r.stress,
        balanced_ratio: scene.scene().stats().ratio,
        height: r.height,
        width: r.width,
    })
}
