//! The Brazilian (splitting, indirect tension) test of a disk between two rigid platens
//! (ASTM D3967; ISRM 1978, suggested methods for determining tensile strength of rock
//! materials; Carneiro 1943; Akazawa 1943).
//!
//! A disk specimen of diameter D and thickness t (the scene's disk thickness; every 2-D stress
//! divides by t) is squeezed along its vertical diameter by two walls that touch its lowest and
//! highest particles and move toward the centre at `platen_velocity` each, after the half-cosine
//! start ramp of the other protocols. The walls are flat platens (ASTM D3967) or, with
//! [`Jaws::Curved`], the ISRM loading jaws: circular arcs of radius `jaw_radius_ratio`·R
//! (ISRM: 1.5 R), whose contact arc grows to 2α ≈ 10° at failure. Each jaw is seated: it
//! just touches the specimen without overlapping any particle.
//!
//! The load P is the mean platen force ½(F_top − F_bottom) (N), the displacement δ the platens'
//! approach (m). Elasticity puts the largest tension on the loaded diameter, σ_xx = 2P/(πDt)
//! for a point load (Hertz 1883; Timoshenko & Goodier 1970), and the splitting tensile
//! strength is
//!
//! σ_sp = 2P_max/(πDt)
//!
//! (ASTM D3967, ISRM 1978). The curve records the splitting stress 2P/(πDt) against δ/D. With
//! a loaded arc of half-angle α the stress on the diameter is Hondros' ([`crate::hondros`]);
//! each sample records, per jaw, the *equivalent* half-angle α_eq = √(3Σ F_k θ_k² / Σ F_k) of
//! its contacts (θ_k the angle of particle k from the loaded diameter, seen from the disk's
//! centre, F_k its contact force): the uniform arc with the same second moment of load, which
//! gives the same interior stress to O(α⁴). The average stress tensor of a central square
//! (Love 1927; Weber 1966; module `average_stress`) is recorded too.
//!
//! The test stops when, after a break, the stress falls below `post_peak_fraction` of the peak,
//! or when δ/D reaches `max_displacement_ratio` ([`crate::StopReason::StrainLimit`]).

use mesodem_core::checks::{in_closed, in_open};
use mesodem_core::{Interval, InvalidValue, Vec2};
use mesodem_packing::Specimen;
use mesodem_scene::{CompressionScene, WallSet};
use serde::{Deserialize, Serialize};

use crate::checkpoint::SavableLaw;
use crate::harness::{Harness, HarnessConfig};
use crate::loading_loop::{Observers, Ramp, Sample, StopRule};
use crate::platens::close_platens;
pub use crate::samples::BrazilianSample;
use crate::strain_gauge::region_gauge;
use crate::{
    CurvePoint, Measurements, ProtocolConfig, ProtocolError, Region, RunConfig, average_stress,
};

/// The platens of the Brazilian test.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Jaws {
    /// Flat rigid platens (ASTM D3967), `platen_half_width`·D to each side of the axis.
    Flat,
    /// Curved loading jaws (ISRM 1978): arcs of radius `jaw_radius_ratio`·R over
    /// ±`jaw_half_angle` about the axis, seen from the jaw's centre.
    Curved,
}

/// Configuration of the Brazilian test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BrazilianConfig {
    /// Speed of each platen toward the centre (m/s; default 10 mm/s, the compression
    /// platens').
    pub platen_velocity: f64,
    /// Duration of the smooth start of the platens (s, ≥ 0; a half-cosine ramp from rest to
    /// full speed). Default 4e-5 s, as the other protocols.
    pub ramp_time: f64,
    /// Stop when the stress falls below this fraction of the peak after the peak (default 0.7,
    /// as compression).
    pub post_peak_fraction: f64,
    /// Platen approach δ/D (-) that ends the test in any case (default 0.02).
    pub max_displacement_ratio: f64,
    /// Flat platens or curved jaws (default flat).
    pub jaws: Jaws,
    /// Half-length of a flat platen as a fraction of D (default 0.75: a quarter D beyond the
    /// disk on each side).
    pub platen_half_width: f64,
    /// Radius of the curved jaws as a multiple of the disk's radius R (ISRM: 1.5).
    pub jaw_radius_ratio: f64,
    /// Half-angle of the curved jaws' arcs about the axis, seen from the jaw's centre (rad;
    /// default 0.2 rad: a jaw face 0.6 R wide at ratio 1.5, wider than the ISRM contact arc).
    pub jaw_half_angle: f64,
    /// Side of the central measurement square as a fraction of D (default 0.2).
    pub region: f64,
    /// Integration and bookkeeping.
    pub run: RunConfig,
}

impl Default for BrazilianConfig {
    fn default() -> Self {
        Self {
            platen_velocity: 10e-3,
            ramp_time: 4e-5,
            post_peak_fraction: 0.7,
            max_displacement_ratio: 0.02,
            jaws: Jaws::Flat,
            platen_half_width: 0.75,
            jaw_radius_ratio: 1.5,
            jaw_half_angle: 0.2,
            region: 0.2,
            run: RunConfig::default(),
        }
    }
}

impl ProtocolConfig for BrazilianConfig {
    fn validate(&self) -> Result<(), ProtocolError> {
        in_closed("platen_velocity", self.platen_velocity, 1e-9, 1e3)?;
        in_closed("ramp_time", self.ramp_time, 0.0, 1.0)?;
        in_open("post_peak_fraction", self.post_peak_fraction, 0.0, 1.0)?;
        in_closed(
            "max_displacement_ratio",
            self.max_displacement_ratio,
            1e-12,
            0.5,
        )?;
        in_closed("platen_half_width", self.platen_half_width, 0.5, 10.0)?;
        // a jaw tighter than the disk would touch it at two points, not one
        if !(self.jaw_radius_ratio > 1.0 && self.jaw_radius_ratio <= 100.0) {
            return Err(InvalidValue {
                name: "jaw_radius_ratio",
                value: self.jaw_radius_ratio,
                range: Interval::open_closed(1.0, 100.0),
            }
            .into());
        }
        in_closed(
            "jaw_half_angle",
            self.jaw_half_angle,
            1e-3,
            std::f64::consts::FRAC_PI_2,
        )?;
        in_closed("region", self.region, 1e-3, 1.0)?;
        self.run.validate()
    }
}

impl HarnessConfig for BrazilianConfig {
    fn run_mut(&mut self) -> &mut RunConfig {
        &mut self.run
    }
}

/// Result of a Brazilian test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BrazilianResult {
    /// The configuration used.
    pub config: BrazilianConfig,
    /// Splitting stress 2P/(πDt) (Pa) against δ/D (-).
    pub curve: Vec<CurvePoint>,
    /// Load, displacement, contact arcs and central stress, one per curve point.
    pub samples: Vec<BrazilianSample>,
    /// Peak, cracks, networks, energies (no modulus: the curve's slope is not a material
    /// constant).
    pub measurements: Measurements,
    /// Largest platen load P_max (N); `None` when no point was recorded.
    pub peak_load: Option<f64>,
    /// Splitting tensile strength σ_sp = 2P_max/(πDt) (Pa).
    pub splitting_strength: Option<f64>,
    /// Diameter D: the width of the specimen's outline (m).
    pub diameter: f64,
    /// Thickness t (m).
    pub thickness: f64,
    /// Initial separation of the platens' faces on the loaded diameter (m).
    pub initial_separation: f64,
    /// Particles whose centres lie in the central square.
    pub region_size: usize,
}

impl BrazilianResult {
    /// The load–displacement curve: `[δ (m), P (N)]` per curve point.
    #[must_use]
    pub fn load_curve(&self) -> Vec<[f64; 2]> {
        self.samples
            .iter()
            .map(|s| [s.displacement, s.load])
            .collect()
    }
}

/// Runs the Brazilian test on the disk `specimen` (its outline the disk's bounding square, as
/// [`mesodem_packing::carve_disk`] makes it) under `law`; platen contacts follow `wall_law`.
/// Give the platens friction (steel on concrete, μ ≈ 0.5): between frictionless flat
/// platens an irregular disk touched off its axis turns and slides out instead of loading
/// (a genesis disk did, K/U ≈ 0.8, no break by δ/D = 0.02). With `config.run.checkpoint` it
/// writes checkpoints and, with `resume`, continues from an existing one (bitwise the
/// uninterrupted result; see [`crate::checkpoint`]).
pub fn run_brazilian<L, WL, P>(
    specimen: &Specimen<L::State, P>,
    law: L,
    wall_law: WL,
    config: &BrazilianConfig,
) -> Result<BrazilianResult, ProtocolError>
where
    L: SavableLaw,
    WL: SavableLaw,
{
    run_brazilian_observed(specimen, law, wall_law, config, &mut [])
}

/// [`run_brazilian`] with `observers` called during the loading stage: each sees loading step
/// 0 and every multiple of its period, and `finish` once at the end. They never change the
/// result.
pub fn run_brazilian_observed<L, WL, P>(
    specimen: &Specimen<L::State, P>,
    law: L,
    wall_law: WL,
    config: &BrazilianConfig,
    observers: &mut Observers<'_, CompressionScene<L, WL>>,
) -> Result<BrazilianResult, ProtocolError>
where
    L: SavableLaw,
    WL: SavableLaw,
{
    let (harness, prep) = Harness::open("brazilian", config, specimen, &law, &wall_law)?;
    let run = &config.run;
    let Vec2 { x: d, y: h } = prep.size();
    if (h - d).abs() > 1e-9 * d {
        return Err(ProtocolError::InvalidSpecimen {
            message: format!(
                "a disk's outline is its bounding square; this one is {d} m × {h} m (carve the disk with mesodem_packing::carve_disk)"
            ),
        });
    }
    let radius = 0.5 * d;
    let centre = prep.centre();
    let t = prep.particles.thickness;

    let mut walls = WallSet::new(wall_law);
    // the walls, and the heights of their faces on the axis
    let (bottom, top, [face_low, face_high]) = match config.jaws {
        Jaws::Flat => {
            let w = config.platen_half_width * d;
            let (x0, x1) = (centre.x - w, centre.x + w);
            (
                walls.add_segment(Vec2::new(x0, prep.bottom), Vec2::new(x1, prep.bottom))?,
                walls.add_segment(Vec2::new(x0, prep.top), Vec2::new(x1, prep.top))?,
                [prep.bottom, prep.top],
            )
        }
        Jaws::Curved => {
            let rj = config.jaw_radius_ratio * radius;
            let b = config.jaw_half_angle;
            let half_pi = std::f64::consts::FRAC_PI_2;
            let [low, high] = jaw_seats(&prep.particles, centre, rj);
            (
                walls.add_arc(Vec2::new(centre.x, low), rj, -half_pi - b, 2.0 * b)?,
                walls.add_arc(Vec2::new(centre.x, high), rj, half_pi - b, 2.0 * b)?,
                [low - rj, high + rj],
            )
        }
    };
    let v = config.platen_velocity;
    walls.set_velocity(bottom, Vec2::new(0.0, v))?;
    walls.set_velocity(top, Vec2::new(0.0, -v))?;
    let h0 = face_high - face_low;
    let mid0 = 0.5 * (face_low + face_high);

    let half = 0.5 * config.region * d;
    let region = Region {
        min: centre - Vec2::splat(half),
        max: centre + Vec2::splat(half),
    };
    let region_size = region_gauge("central region", &prep.particles, &region)?
        .members
        .len();

    let mut scene = prep.into_scene(law, run, |b| b.walls(walls))?;

    let rule = StopRule::axial(
        config.post_peak_fraction,
        Some(config.max_displacement_ratio),
    );
    let mut speed =
        |s: &mut CompressionScene<L, WL>, f: f64| close_platens(s, [bottom, top], f * v);
    let ramp = Ramp::speeds(config.ramp_time, &mut speed);
    let unit = 2.0 / (std::f64::consts::PI * d * t);
    let mut driven = harness.drive(&mut scene, run, rule, ramp, observers, None, |s| {
        let walls = s.walls();
        let (Some(fb), Some(ft)) = (walls.wall(bottom), walls.wall(top)) else {
            return Err(ProtocolError::EmptyGauge { gauge: "platens" });
        };
        let load = 0.5 * (ft.reaction_force.y - fb.reaction_force.y);
        let displacement = fb.displacement.y - ft.displacement.y;
        let mid = Vec2::new(
            centre.x,
            mid0 + 0.5 * (fb.displacement.y + ft.displacement.y),
        );
        let contact_arc = contact_arcs(s, mid, [bottom.0, top.0]);
        let (sigma, _) = average_stress(s.particles(), s.contacts(), &region);
        Ok(Sample {
            strain: displacement / d,
            stress: unit * load,
            limit_measure: displacement / d,
            lateral_measure: 0.0,
            stop: None,
            extra: BrazilianSample {
                load,
                displacement,
                platen_forces: [fb.reaction_force.y, ft.reaction_force.y],
                contact_arc,
                centre_stress: sigma.symmetric(),
            },
        })
    })?;
    // the curve's slope is δ-based, not a modulus
    driven.measurements.modulus = None;
    let peak_load = driven.measurements.peak.map(|p| p.stress / unit);
    Ok(BrazilianResult {
        config: config.clone(),
        curve: driven.curve,
        samples: driven.extras,
        splitting_strength: driven.measurements.peak.map(|p| p.stress),
        measurements: driven.measurements,
        peak_load,
        diameter: d,
        thickness: t,
        initial_separation: h0,
        region_size,
    })
}

/// The centre heights `[bottom, top]` (m) of jaws of radius `rj` on the vertical through
/// `centre` that just touch the particles without overlapping any: particle k (centre x_k,
/// radius r_k) lies inside the top jaw's circle while c_y ≥ y_k − √((r_j − r_k)² − Δx_k²), so
/// the top jaw sits at the largest such bound over the upper half (the bottom one mirrored).
/// On a smooth rim this is `top − rj`; on a faceted one (a lattice row) the jaw first touches
/// the facet's ends.
fn jaw_seats(p: &mesodem_core::Particles, centre: Vec2, rj: f64) -> [f64; 2] {
    let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
    for (&x, &r) in p.position.iter().zip(&p.radius) {
        let dx = x.x - centre.x;
        let reach = (rj - r) * (rj - r) - dx * dx;
        if reach <= 0.0 {
            continue;
        }
        let h = reach.sqrt();
        if x.y >= centre.y {
            high = high.max(x.y - h);
        } else {
            low = low.min(x.y + h);
        }
    }
    [low, high]
}

/// The equivalent half-angles α_eq = √(3ΣF θ²/ΣF) of the contacts on the walls `[bottom, top]`
/// (θ from the loaded diameter about `centre`; 0 where a wall has no loaded contact). One pass
/// over the wall contacts, no allocation.
fn contact_arcs<L, WL>(s: &CompressionScene<L, WL>, centre: Vec2, walls: [u32; 2]) -> [f64; 2]
where
    L: SavableLaw,
    WL: SavableLaw,
{
    let p = s.particles();
    let mut sums = [(0.0f64, 0.0f64); 2];
    for (_, w, i, _, slot) in s.wall_contacts().iter() {
        let Some(k) = walls.iter().position(|&id| id == w.0) else {
            continue;
        };
        let f = slot.force.length();
        if f <= 0.0 {
            continue;
        }
        let r = p.position[i.index()] - centre;
        // bottom: the axis points down (−y); top: up (+y)
        let axial = if k == 0 { -r.y } else { r.y };
        let theta = r.x.atan2(axial);
        sums[k].0 += f;
        sums[k].1 += f * theta * theta;
    }
    sums.map(|(f, m)| if f > 0.0 { (3.0 * m / f).sqrt() } else { 0.0 })
}
