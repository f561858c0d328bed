//! The tension rig shared by the plain run ([`crate::tension`]) and the decomposed one
//! ([`crate::decomposed_loading`]): the specimen between its grips, the gauges, one sample's
//! measurements from the particles, the section's average stress and the grip reactions, and
//! the result's derived figures. Both runs take the same operations in the same order.

use mesodem_core::{ParticleId, Particles, Vec2};
use mesodem_packing::Specimen;
use mesodem_scene::{Grips, SceneError, TensionScene};

use crate::checkpoint::SavableLaw;
use crate::crack_opening::{CrackOpening, Layers};
use crate::harness::Harness;
use crate::loading_loop::{Driven, Sample};
use crate::measurements::secant;
use crate::strain_gauge::{Gauge, region_gauge};
use crate::{ProtocolError, Region, TensionConfig, TensionResult, TensionSample, Tensor2};

/// The grips, gauges and sizes of one tension test.
pub(crate) struct TensionRig {
    /// Bottom and top grip (indices into the scene's [`Grips`]).
    pub grips: [usize; 2],
    /// Members of the bottom and top grip.
    pub grip_members: [Vec<ParticleId>; 2],
    /// Full grip speed (m/s).
    pub v: f64,
    /// The central measurement section.
    pub section: Region,
    width: f64,
    t: f64,
    edge_bottom: Gauge,
    edge_top: Gauge,
    section_g: Gauge,
    layers: Layers,
    gauge_length: f64,
    gauge_sizes: [usize; 4],
}

impl TensionRig {
    /// The harness, the rig and the scene of `specimen` between its grips.
    pub(crate) fn open<L, P>(
        specimen: &Specimen<L::State, P>,
        law: L,
        config: &TensionConfig,
    ) -> Result<(Harness, Self, TensionScene<L>), ProtocolError>
    where
        L: SavableLaw,
    {
        let (harness, prep) = Harness::open("tension", config, specimen, &law, &())?;
        let run = &config.run;
        let n = prep.particles.len();
        let (
            Vec2 {
                x: width,
                y: height,
            },
            cy,
        ) = (prep.size(), prep.centre().y);
        let t = prep.particles.thickness;
        let tg = config.grip_fraction * height;
        let (ymin, ymax) = (prep.min.y, prep.max.y);
        let bottom_g = Gauge::select("bottom grip", &prep.particles, |x, _| x.y <= ymin + tg)?;
        let top_g = Gauge::select("top grip", &prep.particles, |x, _| x.y >= ymax - tg)?;
        let v = config.grip_velocity;
        let mut grips = Grips::new();
        let gb = grips.add(bottom_g.members.clone(), Vec2::new(0.0, -v), 0.0, n)?;
        let gt = grips.add(top_g.members.clone(), Vec2::new(0.0, v), 0.0, n)?;

        let h = config.section_fraction * height;
        let section = Region {
            min: Vec2::new(prep.min.x, cy - 0.5 * h),
            max: Vec2::new(prep.max.x, cy + 0.5 * h),
        };
        let reach = config.edge_gauge_radii * prep.mean_radius;
        let edge_bottom = Gauge::select("section bottom edge", &prep.particles, |x, _| {
            (x.y - section.min.y).abs() <= reach
        })?;
        let edge_top = Gauge::select("section top edge", &prep.particles, |x, _| {
            (x.y - section.max.y).abs() <= reach
        })?;
        let section_g = region_gauge("central section", &prep.particles, &section)?;
        let layers = Layers::new(&prep.particles, ymin + tg, ymax - tg, prep.mean_radius)?;
        let gauge_length = edge_top.reference_centroid().y - edge_bottom.reference_centroid().y;
        let gauge_sizes = [
            bottom_g.members.len(),
            top_g.members.len(),
            edge_bottom.members.len(),
            edge_top.members.len(),
        ];

        let scene = prep.into_scene(law, run, |b| b.loading(grips))?;
        let rig = Self {
            grips: [gb, gt],
            grip_members: [bottom_g.members, top_g.members],
            v,
            section,
            width,
            t,
            edge_bottom,
            edge_top,
            section_g,
            layers,
            gauge_length,
            gauge_sizes,
        };
        Ok((harness, rig, scene))
    }

    /// Sets the grips to the ramp's fraction `f` of their full speed.
    pub(crate) fn set_speed(&self, grips: &mut Grips, f: f64) -> Result<(), SceneError> {
        let [gb, gt] = self.grips;
        grips.set_velocity(gb, Vec2::new(0.0, -f * self.v))?;
        grips.set_velocity(gt, Vec2::new(0.0, f * self.v))
    }

    /// One sample from the particles `p` (in caller order), the section's average stress
    /// `sigma` and the y reactions of the bottom and top grip.
    pub(crate) fn sample(
        &self,
        p: &Particles,
        sigma: Tensor2,
        [rb, rt]: [f64; 2],
    ) -> Sample<TensionSample> {
        let du = self.edge_top.mean_displacement(p).y - self.edge_bottom.mean_displacement(p).y;
        let strain = du / self.gauge_length;
        Sample {
            strain,
            stress: sigma.yy,
            limit_measure: strain,
            lateral_measure: 0.0,
            stop: None,
            extra: TensionSample {
                grip_stress: 0.5 * (rt - rb) / (self.width * self.t),
                section_stress: sigma.symmetric(),
                section_strain: self.section_g.displacement_gradient(p).symmetric(),
                layer_displacement: self.layers.profile(p),
            },
        }
    }

    /// The result: the Poisson ratio over the modulus window, the crack opening and the
    /// fracture energy.
    pub(crate) fn finish(
        &self,
        config: &TensionConfig,
        mut driven: Driven<TensionSample>,
    ) -> TensionResult {
        let mut poisson = None;
        if let Some(w) = driven.secant_modulus(config.modulus_window) {
            let eyy = driven.series(|e| e.section_strain.yy);
            let exx = driven.series(|e| -e.section_strain.xx);
            poisson = secant(&eyy, &exx, w);
        }
        let layer_heights = self.layers.heights();
        let crack_opening = driven.measurements.peak.and_then(|pk| {
            let stress: Vec<f64> = driven.curve.iter().map(|c| c.stress).collect();
            let profiles: Vec<Vec<f64>> = driven
                .extras
                .iter()
                .map(|e| e.layer_displacement.clone())
                .collect();
            CrackOpening::of(
                &layer_heights,
                &profiles,
                &stress,
                &self.layers.damage(&driven.measurements.cracks),
                0.5 * config.crack_gauge_length * self.width,
                config.modulus_window,
                pk.index,
            )
        });
        TensionResult {
            config: config.clone(),
            curve: driven.curve,
            samples: driven.extras,
            measurements: driven.measurements,
            poisson_ratio: poisson,
            gauge_length: self.gauge_length,
            gauge_sizes: self.gauge_sizes,
            layer_heights,
            crack_opening,
        }
    }
}
