//! The compression rig shared by the plain run ([`crate::compression`]) and the decomposed
//! one ([`crate::decomposed_loading`]): the specimen between its platens, the gauges, one
//! sample's measurements from the platens, the particles and the region's average stress,
//! and the result's derived figures. Both runs take the same operations in the same order.

use std::cell::RefCell;

use mesodem_contact::ContactLaw;
use mesodem_core::{Particles, Vec2, WallId};
use mesodem_packing::Specimen;
use mesodem_scene::{CompressionScene, SceneError, WallSet};

use crate::checkpoint::SavableLaw;
use crate::harness::Harness;
use crate::loading_loop::{Driven, Sample};
use crate::measurements::secant;
use crate::post_peak_energy::PostPeakEnergy;
use crate::servo_control::Servo;
use crate::servo_tracking::{ServoTracking, break_series};
use crate::strain_gauge::{Gauge, region_gauge};
use crate::{
    CompressionConfig, CompressionResult, CompressionSample, ProtocolError, Region, Tensor2,
};

/// The platens, gauges and sizes of one compression test.
pub(crate) struct CompressionRig {
    /// Bottom and top platen.
    pub platens: [WallId; 2],
    /// Full platen speed (m/s).
    pub v: f64,
    /// Specimen width W and thickness t (m).
    pub width: f64,
    pub t: f64,
    /// Initial platen separation H₀ (m).
    pub h0: f64,
    /// Specimen mass (kg).
    pub mass: f64,
    /// The central measurement region.
    pub region: Region,
    region_g: Gauge,
    left_g: Gauge,
    right_g: Gauge,
    w0: f64,
    gauge_sizes: [usize; 3],
}

impl CompressionRig {
    /// The harness, the rig and the scene of `specimen` between its platens.
    pub(crate) fn open<L, WL, P>(
        specimen: &Specimen<L::State, P>,
        law: L,
        wall_law: WL,
        config: &CompressionConfig,
    ) -> Result<(Harness, Self, CompressionScene<L, WL>), ProtocolError>
    where
        L: SavableLaw,
        WL: SavableLaw,
    {
        let (harness, prep) = Harness::open("compression", config, specimen, &law, &wall_law)?;
        let run = &config.run;
        let (
            Vec2 {
                x: width,
                y: height,
            },
            centre,
        ) = (prep.size(), prep.centre());
        let t = prep.particles.thickness;

        let over = config.platen_overhang * width;
        let mut walls = WallSet::new(wall_law);
        let (x0, x1) = (
            prep.left.min(prep.min.x) - over,
            prep.right.max(prep.max.x) + over,
        );
        let bottom = walls.add_segment(Vec2::new(x0, prep.bottom), Vec2::new(x1, prep.bottom))?;
        let top = walls.add_segment(Vec2::new(x0, prep.top), Vec2::new(x1, prep.top))?;
        let v = config.platen_velocity;
        walls.set_velocity(bottom, Vec2::new(0.0, v))?;
        walls.set_velocity(top, Vec2::new(0.0, -v))?;
        let h0 = prep.top - prep.bottom;

        let region = Region {
            min: centre - 0.5 * Vec2::new(config.region[0] * width, config.region[1] * height),
            max: centre + 0.5 * Vec2::new(config.region[0] * width, config.region[1] * height),
        };
        let region_g = region_gauge("measurement region", &prep.particles, &region)?;
        let band = 0.5 * config.side_gauge_height * height;
        let reach = 1.5 * prep.mean_radius;
        let (left, right) = (prep.left, prep.right);
        let left_g = Gauge::select("left side", &prep.particles, |x, r| {
            (x.y - centre.y).abs() <= band && x.x - r <= left + reach
        })?;
        let right_g = Gauge::select("right side", &prep.particles, |x, r| {
            (x.y - centre.y).abs() <= band && x.x + r >= right - reach
        })?;
        let w0 = right_g.reference_centroid().x - left_g.reference_centroid().x;
        let gauge_sizes = [
            region_g.members.len(),
            left_g.members.len(),
            right_g.members.len(),
        ];

        let mass: f64 = prep.particles.mass.iter().sum();
        let scene = prep.into_scene(law, run, |b| b.walls(walls))?;
        let rig = Self {
            platens: [bottom, top],
            v,
            width,
            t,
            h0,
            mass,
            region,
            region_g,
            left_g,
            right_g,
            w0,
            gauge_sizes,
        };
        Ok((harness, rig, scene))
    }

    /// Sets the platens to the fraction `f` of their full speed through `set` (a wall id and
    /// its velocity).
    pub(crate) fn set_speed(
        &self,
        f: f64,
        mut set: impl FnMut(WallId, Vec2) -> Result<(), SceneError>,
    ) -> Result<(), ProtocolError> {
        let [bottom, top] = self.platens;
        set(bottom, Vec2::new(0.0, f * self.v))?;
        set(top, Vec2::new(0.0, -f * self.v))?;
        Ok(())
    }

    /// One sample from the platens' reactions and displacements, the particles `p` (in
    /// caller order) and the region's average stress.
    pub(crate) fn sample<WL: ContactLaw>(
        &self,
        walls: &WallSet<WL>,
        p: &Particles,
        region_stress: Tensor2,
    ) -> Result<Sample<CompressionSample>, ProtocolError> {
        let [bottom, top] = self.platens;
        let (Some(fb), Some(ft)) = (walls.wall(bottom), walls.wall(top)) else {
            return Err(ProtocolError::EmptyGauge { gauge: "platens" });
        };
        let stress = 0.5 * (ft.reaction_force.y - fb.reaction_force.y) / (self.width * self.t);
        let strain = (fb.displacement.y - ft.displacement.y) / self.h0;
        let lateral_strain =
            (self.right_g.mean_displacement(p).x - self.left_g.mean_displacement(p).x) / self.w0;
        let lateral_strain_median = (self.right_g.median_displacement(p).x
            - self.left_g.median_displacement(p).x)
            / self.w0;
        Ok(Sample {
            strain,
            stress,
            limit_measure: strain,
            lateral_measure: lateral_strain_median,
            stop: None,
            extra: CompressionSample {
                lateral_strain,
                lateral_strain_median,
                platen_forces: [fb.reaction_force.y, ft.reaction_force.y],
                region_stress: region_stress.symmetric(),
                region_strain: self.region_g.displacement_gradient(p).symmetric(),
            },
        })
    }

    /// The result: the moduli and Poisson ratios over the modulus window, the servo's tracking
    /// and the post-peak energies.
    pub(crate) fn finish(
        &self,
        config: &CompressionConfig,
        mut driven: Driven<CompressionSample>,
        servo: Option<RefCell<Servo>>,
    ) -> CompressionResult {
        let (mut poisson, mut region_modulus, mut region_poisson) = (None, None, None);
        if let Some(w) = driven.secant_modulus(config.modulus_window) {
            let strain: Vec<f64> = driven.curve.iter().map(|c| c.strain).collect();
            poisson = secant(&strain, &driven.series(|e| e.lateral_strain), w);
            let ryy = driven.series(|e| -e.region_strain.yy);
            let rxx = driven.series(|e| e.region_strain.xx);
            let syy = driven.series(|e| -e.region_stress.yy);
            region_modulus = secant(&ryy, &syy, w);
            region_poisson = secant(&ryy, &rxx, w);
        }
        let servo = servo.map(RefCell::into_inner).and_then(|s| {
            let (time, breaks) = break_series(&driven.curve);
            let lateral = driven.series(|e| e.lateral_strain_median);
            let mut tracking = ServoTracking::of(s.gains()?, &time, &lateral, &breaks);
            tracking.kicks = s.kicks().to_vec();
            Some(tracking)
        });
        let post_peak_energy = driven
            .measurements
            .peak
            .and_then(|p| PostPeakEnergy::of(&driven.curve, p.index, self.width * self.t, self.h0));
        CompressionResult {
            config: config.clone(),
            curve: driven.curve,
            samples: driven.extras,
            measurements: driven.measurements,
            poisson_ratio: poisson,
            region_modulus,
            region_poisson_ratio: region_poisson,
            initial_height: self.h0,
            width: self.width,
            gauge_sizes: self.gauge_sizes,
            servo,
            post_peak_energy,
        }
    }
}
