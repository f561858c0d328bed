//! Specimen genesis (Yang et al. 2026 §4.3.2; Itasca fistPkg material genesis, flat-joint note
//! §B.7): place the particles of a mixture with overlap inside rigid walls at a target solid
//! fraction, relax them with the linear law and high local damping to a balanced state,
//! install flat joints on every contact within the installation gap, balance again, and
//! (optionally) remove the walls and balance once more.

use std::time::Instant;

use mesodem_contact::{
    ElasticProps, FlatJoint, FlatJointParams, FlatJointedMaterial, LinearLaw, LinearParams,
    LinearStiffness, MaterialContact, PhaseTable, estimate_deformability,
};
use mesodem_core::{Particles, Phase, Vec2};
use mesodem_integrator::{IntegratorParams, TimeStepParams};
use mesodem_scene::{BalanceParams, NeighbourGrid, Scene, SceneError, WallSet, Walls};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::{PackingError, check, positive};
use crate::{Geometry, Mixture, SamplingBasis, Specimen, SpecimenContact, sample_diameters};

/// Largest target solid fraction accepted: beyond about 0.9 a random polydisperse disk packing
/// cannot relax inside rigid walls without locked-in overlap.
pub const MAX_SOLID_FRACTION: f64 = 0.9;

/// Largest overlap over the smaller diameter that the calming stage accepts (fistPkg: 0.25).
const CALM_OVERLAP: f64 = 0.25;

/// Largest overlap over the smaller diameter left by the geometric separation: below the calming
/// limit, since the first dynamic steps push some small disks deeper again.
const SEPARATED_OVERLAP: f64 = 0.1;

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

/// Parameters of the genesis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GenesisParams {
    /// Specimen outline (m); the specimen occupies [0, width] × [0, height].
    pub geometry: Geometry,
    /// The mixture (phases, fractions, properties, size distributions).
    pub mixture: Mixture,
    /// Seed of the placement and size sampling.
    pub seed: u64,
    /// Target solid fraction Σπr²/(width·height), overlaps ignored (fistPkg cloud porosity).
    pub solid_fraction: f64,
    /// How sizes are sampled.
    pub sampling: SamplingBasis,
    /// Disk thickness t (m).
    pub thickness: f64,
    /// Local damping during genesis (Yang et al.: 0.5).
    pub damping: f64,
    /// Isotropic wall pressure the packing is brought to by grain scaling before the joints
    /// are installed (Pa; fistPkg material pressure P_m), or `None` to keep the pressure the
    /// relaxation leaves. Below jamming a relaxed packing has almost no contacts; a target
    /// solid fraction above jamming, or grain scaling, makes the contact network percolate.
    /// The paper preset uses 300 MPa, P_m/E* ≈ 0.7 % for the paste's contact modulus (fistPkg's
    /// 2-D example: 30 MPa on E* = 1.5 GPa, 2 %): far enough above jamming that the
    /// frictionless packing stops rearranging and balances in a few thousand cycles (at 1 MPa,
    /// P_m/E* ≈ 3e-5, it creeps by avalanches for 10⁵ cycles). The joints are installed
    /// force-free and the wall overlaps removed, so none of this pressure stays in the specimen.
    pub packing_pressure: Option<f64>,
    /// Relative tolerance on the packing pressure (fistPkg: 1 %; the paper preset: 10 %, as the
    /// pressure only sets how far above jamming the joints are installed).
    pub pressure_tolerance: f64,
    /// Balanced-ratio tolerance (Yang et al.: 1e-5).
    pub balance_tol: f64,
    /// Cycle cap of each balanced solve.
    pub max_cycles: u64,
    /// Flat joints are installed, faces touching (g₀ = 0), on every pair whose gap is at most
    /// this installation gap g_i (fistPkg `fjm_igap`), given as a ratio to a named length of
    /// the mixture ([`InstallationGap`]; the paper preset: [`DEFAULT_INSTALLATION_GAP`]).
    pub installation_gap: InstallationGap,
    /// Strengths and options of the installed joints; their E* and κ* are replaced by the
    /// estimate from each phase's E and ν ([`deformability_from_mixture`]).
    pub joint: FlatJointParams,
    /// Remove the walls at the end and balance again.
    pub release: bool,
    /// Keep only the largest cluster of particles connected by bonded joints (drops rattlers,
    /// which carry no joint and would fly off under gravity or loading).
    pub keep_largest_cluster: bool,
    /// Worker threads.
    pub threads: usize,
    /// Attempts per particle to find a spot with little overlap.
    pub placement_attempts: u32,
}

impl GenesisParams {
    /// The paper's procedure for `geometry` and `mixture`, joint strengths of M20L30
    /// (σ_t = 15 MPa, c = 180 MPa, φ = 11.35°, μ = 0; N_r = 2), seed `seed`.
    pub fn paper(geometry: Geometry, mixture: Mixture, seed: u64) -> Result<Self, PackingError> {
        let placeholder = PhaseTable::uniform(ElasticProps::new(1.0, 1.0)?);
        Ok(Self {
            geometry,
            mixture,
            seed,
            solid_fraction: 0.86,
            sampling: SamplingBasis::Volume,
            thickness: 1.0,
            damping: 0.5,
            packing_pressure: Some(3e8),
            pressure_tolerance: 0.1,
            balance_tol: 1e-5,
            max_cycles: 500_000,
            installation_gap: InstallationGap::default(),
            joint: FlatJointParams::new(placeholder, 15e6, 180e6, 11.35f64.to_radians(), 0.0)?,
            release: true,
            keep_largest_cluster: true,
            threads: 1,
            placement_attempts: 40,
        })
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), PackingError> {
        positive("width", self.geometry.width)?;
        positive("height", self.geometry.height)?;
        if !(self.solid_fraction > 0.0 && self.solid_fraction <= MAX_SOLID_FRACTION) {
            return Err(PackingError::UnreachableSolidFraction {
                requested: self.solid_fraction,
                max: MAX_SOLID_FRACTION,
            });
        }
        positive("thickness", self.thickness)?;
        check("damping", self.damping, "[0, 1)", |v| {
            (0.0..1.0).contains(&v)
        })?;
        check(
            "pressure_tolerance",
            self.pressure_tolerance,
            "(0, 1)",
            |v| v > 0.0 && v < 1.0,
        )?;
        if let Some(p) = self.packing_pressure {
            positive("packing_pressure", p)?;
        }
        check("balance_tol", self.balance_tol, "(0, 1)", |v| {
            v > 0.0 && v < 1.0
        })?;
        self.installation_gap.validate()?;
        check("threads", self.threads as f64, "[1, 1024]", |v| {
            (1.0..=1024.0).contains(&v)
        })?;
        if self.max_cycles == 0 || self.placement_attempts == 0 {
            return Err(PackingError::OutOfRange {
                name: "max_cycles/placement_attempts",
                value: 0.0,
                range: "[1, ∞)",
            });
        }
        let limit = self.geometry.particle_cap();
        for p in self.mixture.phases() {
            if p.sizes.min() >= limit {
                return Err(PackingError::ParticleTooLarge {
                    diameter: p.sizes.min(),
                    limit,
                });
            }
        }
        self.joint.validate()?;
        Ok(())
    }
}

/// Contact properties (E*, κ*) of each phase from its E and ν, by the affine estimate of
/// `estimate_deformability` for a random disk packing (coordination 4, porosity 0.16, λ = 1).
/// An estimate: the elastic protocol calibrates it.
pub fn deformability_from_mixture(
    mixture: &Mixture,
) -> Result<PhaseTable<ElasticProps>, PackingError> {
    let one = |phase: Phase| -> Result<ElasticProps, PackingError> {
        let p = mixture
            .phase(phase)
            .or_else(|| mixture.phases().first())
            .ok_or(PackingError::FractionsDoNotSumToOne { sum: 0.0 })?;
        let est = estimate_deformability(p.modulus, p.poisson, 4.0, 0.16, 1.0)?;
        Ok(ElasticProps::new(est.modulus, est.stiffness_ratio)?)
    };
    Ok(PhaseTable {
        paste: one(Phase::Paste)?,
        aggregate: one(Phase::Aggregate)?,
    })
}

/// The length an installation gap is a ratio of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum GapReference {
    /// The number-median diameter of the paste phase (of the finest phase when the mixture has
    /// no paste): the grain size that sets the bonded network's connectivity.
    PasteMedianDiameter,
    /// One metre: the ratio is the gap itself (m).
    Metre,
}

/// Installation gap g_i of a flat-jointed material (PFC fistPkg `fjm_igap`, reference note
/// pfc-fjm-practice): flat joints go, faces touching, on every grain pair whose centre gap
/// g_c = d − R₁ − R₂ is at most g_i = `ratio` × the `reference` length.
///
/// fistPkg's default is 0 (touching pairs only). Potyondy (2015) names a positive installation
/// gap as the way to raise the bonded network's connectivity and with it UCS/σ_t; Yang et al.
/// (2026) do not state theirs, so mesodem's default is a calibration choice
/// ([`DEFAULT_INSTALLATION_GAP`], defended by the forward check in docs/validation.md).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InstallationGap {
    /// g_i over the reference length (-), ≥ 0.
    pub ratio: f64,
    /// The reference length.
    pub reference: GapReference,
}

/// Default installation gap: 0.2 of the paste's number-median diameter. At 0.02 (the previous
/// default) the bonded network has 4.1–4.5 joints per particle, barely above isostatic, and
/// compression specimens fail by grain rotation at a third of the paper's strength; at 0.2
/// they have about 4.9 and reach the paper's regime (reference note pfc-fjm-practice, MEASURED;
/// docs/validation.md).
pub const DEFAULT_INSTALLATION_GAP: InstallationGap = InstallationGap {
    ratio: 0.2,
    reference: GapReference::PasteMedianDiameter,
};

impl Default for InstallationGap {
    fn default() -> Self {
        DEFAULT_INSTALLATION_GAP
    }
}

impl InstallationGap {
    /// A gap of `ratio` × the paste's number-median diameter.
    #[must_use]
    pub fn of_paste_median(ratio: f64) -> Self {
        Self {
            ratio,
            reference: GapReference::PasteMedianDiameter,
        }
    }

    /// An absolute gap (m).
    #[must_use]
    pub fn absolute(gap: f64) -> Self {
        Self {
            ratio: gap,
            reference: GapReference::Metre,
        }
    }

    /// Checks the ratio (finite, ≥ 0).
    pub fn validate(&self) -> Result<(), PackingError> {
        check("installation_gap.ratio", self.ratio, "[0, ∞)", |v| {
            v >= 0.0
        })
        .map(|_| ())
    }

    /// The gap g_i for `mixture` (m).
    pub fn length(&self, mixture: &Mixture) -> Result<f64, PackingError> {
        self.validate()?;
        let reference = match self.reference {
            GapReference::Metre => 1.0,
            GapReference::PasteMedianDiameter => paste_median_diameter(mixture)?,
        };
        Ok(self.ratio * reference)
    }
}

/// Number-median diameter of the paste phase, or of the finest phase when there is no paste (m).
pub fn paste_median_diameter(mixture: &Mixture) -> Result<f64, PackingError> {
    let median = |p: &crate::PhaseSpec| -> Result<f64, PackingError> {
        Ok(crate::NumberTable::new(&p.sizes)?.quantile(0.5))
    };
    if let Some(p) = mixture.phase(Phase::Paste) {
        return median(p);
    }
    mixture
        .phases()
        .iter()
        .map(median)
        .collect::<Result<Vec<f64>, PackingError>>()
        .map(|m| m.into_iter().fold(f64::INFINITY, f64::min))
}

/// Cycles and wall time of one genesis stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StageReport {
    /// Stage name.
    pub stage: String,
    /// Cycles run.
    pub cycles: u64,
    /// Balanced ratio at the end.
    pub ratio: f64,
    /// Wall time (s).
    pub seconds: f64,
}

/// What the genesis achieved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GenesisReport {
    /// Particles generated.
    pub particles: usize,
    /// Particles per phase (paste, aggregate).
    pub count_by_phase: (usize, usize),
    /// Solid area per phase over total solid area (paste, aggregate).
    pub phase_fractions: (f64, f64),
    /// Σπr² over the outline area, overlaps ignored.
    pub solid_fraction: f64,
    /// Area fraction net of contact overlaps (PFC porosity definition, note §E.4).
    pub area_fraction: f64,
    /// Mean number of contacts per particle, 2N_c/N_p.
    pub coordination: f64,
    /// Flat joints installed.
    pub joints: usize,
    /// Installation gap g_i used (m).
    #[serde(default)]
    pub installation_gap: f64,
    /// Flat joints per particle in the finished specimen, 2·N_joints/N_particles (the bonded
    /// network's coordination; isostatic for rigid frictionless disks at 3, Potyondy 2015
    /// links UCS/σ_t to it).
    #[serde(default)]
    pub joints_per_particle: f64,
    /// Mean wall pressure of the balanced packing when the joints were installed (Pa).
    #[serde(default)]
    pub pressure: f64,
    /// Particles removed because they were not in the largest bonded cluster.
    pub removed_particles: usize,
    /// Fraction of each phase's volume moved below the size cap (paste, aggregate).
    pub capped_volume: (f64, f64),
    /// Size cap (m).
    pub cap: f64,
    /// The stages.
    pub stages: Vec<StageReport>,
    /// Total wall time (s).
    pub seconds: f64,
}

/// How a specimen was made: the parameters and what they achieved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GenesisRecord {
    /// The parameters (with the joint's E*, κ* as installed).
    pub params: GenesisParams,
    /// The outcome.
    pub report: GenesisReport,
    /// The law the specimen's states belong to.
    pub law: FlatJointedMaterial,
}

/// Checked on every load: the parameters ([`GenesisParams::validate`]); the law, rebuilt
/// from its parameters through the validating constructors and required to equal the stored
/// one (a deserialised law bypasses [`FlatJoint::new`], so a file could carry a negative
/// strength or a friction tangent that does not match its angle); and the report's measured
/// values finite and non-negative.
impl crate::specimen::Provenance for GenesisRecord {
    fn validate(&self) -> Result<(), PackingError> {
        let bad = |m: String| PackingError::InvalidSpecimen(format!("provenance: {m}"));
        self.params.validate()?;
        let joint =
            FlatJoint::new(*self.law.joint.params()).map_err(|e| bad(format!("law.joint: {e}")))?;
        if joint != self.law.joint {
            return Err(bad(
                "law.joint: its derived friction tangent does not match its friction angle".into(),
            ));
        }
        let linear = LinearLaw::new(*self.law.linear.params())
            .map_err(|e| bad(format!("law.linear: {e}")))?;
        if linear != self.law.linear {
            return Err(bad("law.linear does not rebuild to itself".into()));
        }
        let r = &self.report;
        for (name, v) in [
            ("report.solid_fraction", r.solid_fraction),
            ("report.area_fraction", r.area_fraction),
            ("report.coordination", r.coordination),
            ("report.installation_gap", r.installation_gap),
            ("report.joints_per_particle", r.joints_per_particle),
            ("report.cap", r.cap),
            ("report.seconds", r.seconds),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(format!("{name} = {v} must be finite and >= 0")));
            }
        }
        Ok(())
    }
}

/// A genesis specimen.
pub type GeneratedSpecimen = Specimen<MaterialContact, GenesisRecord>;

/// The flat-jointed material of a genesis: joints with `params.joint` strengths and the
/// mixture's deformability, frictionless linear contacts elsewhere.
pub fn genesis_law(params: &GenesisParams) -> Result<FlatJointedMaterial, PackingError> {
    let materials = deformability_from_mixture(&params.mixture)?;
    let joint = FlatJoint::new(FlatJointParams {
        materials,
        ..params.joint
    })?;
    let linear = LinearLaw::new(LinearParams::new(
        LinearStiffness::Deformability(materials),
        0.0,
        0.0,
    )?)?;
    Ok(FlatJointedMaterial { joint, linear })
}

/// Runs the genesis.
pub fn generate(params: &GenesisParams) -> Result<GeneratedSpecimen, PackingError> {
    let start = Instant::now();
    params.validate()?;
    let g = params.geometry;
    let cap = g.particle_cap();
    let (mixture, moved) = params.mixture.capped(cap)?;
    let moved_of = |ph: Phase| moved.iter().find(|(p, _)| *p == ph).map_or(0.0, |m| m.1);
    let law = genesis_law(params)?;
    let mut rng = ChaCha8Rng::seed_from_u64(params.seed);

    // 1. sizes per phase, placed largest first with bounded overlap
    let solid = params.solid_fraction * g.area();
    let mut disks: Vec<(f64, Phase, f64)> = Vec::new();
    for p in mixture.phases() {
        for d in sample_diameters(
            &p.sizes,
            p.volume_fraction * solid,
            params.sampling,
            &mut rng,
        )? {
            disks.push((0.5 * d, p.phase, p.density));
        }
    }
    disks.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut positions = place(&disks, g, params.placement_attempts, &mut rng);
    let radii: Vec<f64> = disks.iter().map(|d| d.0).collect();
    let separate_t = Instant::now();
    let sweeps = separate_overlaps(&mut positions, &radii, g, SEPARATED_OVERLAP, 2000);
    // neighbours in space become neighbours in memory (spatial_order.rs)
    let mean_d = 2.0 * radii.iter().sum::<f64>() / radii.len().max(1) as f64;
    let order = crate::spatial_order::morton_order(&positions, mean_d);
    let disks: Vec<(f64, Phase, f64)> = order.iter().map(|&k| disks[k]).collect();
    let positions: Vec<Vec2> = order.iter().map(|&k| positions[k]).collect();
    let radii: Vec<f64> = disks.iter().map(|d| d.0).collect();
    let mut particles = Particles::new(params.thickness);
    for ((r, phase, rho), x) in disks.iter().zip(&positions) {
        particles.push_disk(*x, *r, *rho, *phase)?;
    }

    // 2. relax inside rigid, frictionless walls
    let (w, h) = (g.width, g.height);
    let walls = box_walls(Vec2::ZERO, Vec2::new(w, h), law.linear)?;
    let integrator = IntegratorParams::new().with_damping(params.damping)?;
    let mut scene = Scene::builder(particles, law)
        .walls(walls)
        .skin(GENESIS_SKIN * radii.iter().sum::<f64>() / radii.len().max(1) as f64)
        .threads(params.threads)
        .integrator(integrator)
        .build()
        .map_err(scene_err("build"))?;
    let balance =
        BalanceParams::new(params.balance_tol, params.max_cycles).map_err(scene_err("balance"))?;
    let mut stages = Vec::new();
    let true_inertia_ratio: Vec<f64> = {
        let p = scene.particles();
        (0..p.len())
            .map(|k| p.inertia[k] / (p.mass[k] * p.radius[k] * p.radius[k]))
            .collect()
    };
    let true_density: Vec<f64> = {
        let p = scene.particles();
        (0..p.len())
            .map(|k| p.mass[k] / (std::f64::consts::PI * p.radius[k] * p.radius[k] * p.thickness))
            .collect()
    };
    stages.push(StageReport {
        stage: "geometric separation".into(),
        cycles: sweeps,
        ratio: max_overlap_of(scene.particles()),
        seconds: separate_t.elapsed().as_secs_f64(),
    });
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

    // 3. joints on every contact within the installation gap, balance again
    let gap = params.installation_gap.length(&params.mixture)?;
    let joints = scene
        .install_bonds_within(gap)
        .map_err(scene_err("install"))?;
    // The joints start force-free (Installation::Touching), so the grain–wall overlaps would be
    // the only load left and would crush the boundary layer of the fresh bonds. As fistPkg's
    // ft_SmoothGrainWallInterface (note §B.1), remove them: each wall moves out to the
    // farthest grain surface.
    let (lo, hi) = grain_extent(scene.particles());
    let mut scene = Scene::builder(scene.particles().clone(), law)
        .walls(box_walls(
            lo.min(Vec2::ZERO),
            hi.max(Vec2::new(w, h)),
            law.linear,
        )?)
        .contacts(scene.contacts().to_states())
        .threads(params.threads)
        .integrator(integrator)
        .build()
        .map_err(scene_err("install"))?;
    equalise_masses(&mut scene)?;
    stages.push(solve(&mut scene, &balance, floor, "balance with joints")?);

    // 4. release
    let (particles, contacts) = if params.release {
        let particles = scene.particles().clone();
        let contacts = scene.contacts().to_states();
        let mut free = Scene::builder(particles, law)
            .contacts(contacts)
            .threads(params.threads)
            .integrator(integrator)
            .build()
            .map_err(scene_err("release"))?;
        equalise_masses(&mut free)?;
        stages.push(solve(&mut free, &balance, floor, "release")?);
        (free.particles().clone(), free.contacts().to_states())
    } else {
        (scene.particles().clone(), scene.contacts().to_states())
    };
    let mut particles = particles;
    // true masses back: m = ρπR²t with the grown radii, I in the original proportion (½mR²)
    for k in 0..particles.len() {
        let r = particles.radius[k];
        particles.mass[k] = true_density[k] * std::f64::consts::PI * r * r * particles.thickness;
        particles.inertia[k] = true_inertia_ratio[k] * particles.mass[k] * r * r;
    }
    let contacts: Vec<SpecimenContact<MaterialContact>> = contacts
        .into_iter()
        .map(|(i, j, state)| SpecimenContact { i, j, state })
        .collect();
    let (mut particles, contacts, removed) = if params.keep_largest_cluster {
        let (kept, joined) = crate::largest_joint_cluster(&particles, &contacts);
        let removed = particles.len() - kept.len();
        (kept, joined, removed)
    } else {
        (particles, contacts, 0)
    };
    particles.velocity.fill(Vec2::ZERO);
    particles.spin.fill(0.0);
    particles.clear_forces();

    let mut report = measure(
        &particles,
        &contacts,
        g,
        joints,
        (moved_of(Phase::Paste), moved_of(Phase::Aggregate)),
        cap,
        stages,
        start,
    );
    report.removed_particles = removed;
    report.pressure = pressure;
    report.installation_gap = gap;
    report.joints_per_particle = joints_per_particle(&particles, &contacts);
    Ok(Specimen {
        format: crate::SPECIMEN_FORMAT,
        particles,
        contacts,
        min: Vec2::ZERO,
        max: Vec2::new(w, h),
        provenance: GenesisRecord {
            params: params.clone(),
            report,
            law,
        },
    })
}

/// Flat joints per particle, 2·N_joints/N_particles (0 for an empty specimen).
#[must_use]
pub fn joints_per_particle(p: &Particles, contacts: &[SpecimenContact<MaterialContact>]) -> f64 {
    let joints = contacts
        .iter()
        .filter(|c| matches!(c.state, MaterialContact::Joint(_)))
        .count();
    2.0 * joints as f64 / p.len().max(1) as f64
}

/// Four frictionless segment walls along the rectangle [min, max] (counter-clockwise from the
/// bottom edge: bottom, right, top, left).
fn box_walls(min: Vec2, max: Vec2, law: LinearLaw) -> Result<WallSet<LinearLaw>, PackingError> {
    let mut walls = WallSet::new(law);
    let corners = [min, Vec2::new(max.x, min.y), max, Vec2::new(min.x, max.y)];
    for k in 0..4 {
        walls
            .add_segment(corners[k], corners[(k + 1) % 4])
            .map_err(scene_err("walls"))?;
    }
    Ok(walls)
}

/// Lower-left and upper-right corners of the grains' bounding box (m).
fn grain_extent(p: &Particles) -> (Vec2, Vec2) {
    (0..p.len()).fold(
        (Vec2::splat(f64::INFINITY), Vec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), k| {
            let r = Vec2::splat(p.radius[k]);
            (lo.min(p.position[k] - r), hi.max(p.position[k] + r))
        },
    )
}

fn scene_err(stage: &'static str) -> impl Fn(SceneError) -> PackingError {
    move |source| PackingError::Scene { stage, source }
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
/// F_ref = P_m·d̄·t the typical contact force at the packing pressure. The floor keeps the
/// paper's ratio meaningful when the joints were installed force-free and the walls are gone
/// (then ⟨|F_c|⟩ → 0 and the plain ratio is noise over noise).
fn solve<W: Walls>(
    scene: &mut Scene<FlatJointedMaterial, W>,
    balance: &BalanceParams,
    force_floor: f64,
    stage: &'static str,
) -> Result<StageReport, PackingError> {
    let t = Instant::now();
    for cycles in 1..=balance.max_cycles {
        scene.step().map_err(scene_err(stage))?;
        let r = scene.report();
        let ratio = r.mean_unbalanced / r.mean_contact_force.max(force_floor);
        if ratio < balance.tol {
            return Ok(StageReport {
                stage: stage.into(),
                cycles,
                ratio,
                seconds: t.elapsed().as_secs_f64(),
            });
        }
    }
    let r = scene.report();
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
) -> Result<StageReport, PackingError> {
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
    Ok(StageReport {
        stage: "calm".into(),
        cycles,
        ratio: scene.report().ratio,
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

/// Grain scaling to the pressure `target` (fistPkg `ft_grainScaling`, note §B.7): all radii
/// are multiplied by 1 + α and the packing re-equilibrated (balanced ratio below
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
) -> Result<StageReport, PackingError> {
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
            return Ok(StageReport {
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

/// Density scaling for the static stages of the genesis: each particle gets the mass
/// m_i = max(2k_i, k₉₀) τ² (k_i its contact stiffness sum, k₉₀ the 90th percentile over the
/// particles) and I_i = ½m_iR_i², so the heavy aggregates settle about as fast as the paste
/// while every particle may double its stiffness (new contacts) before its step becomes
/// critical. A balanced state does not depend on the masses; [`generate`] restores the true
/// masses at the end. Then the time step is re-estimated.
fn equalise_masses<W: Walls>(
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

/// Largest overlap over the smaller diameter of any two disks of `p` (0 when none touch).
fn max_overlap_of(p: &Particles) -> f64 {
    let mut pairs = Vec::new();
    NeighbourGrid::new().pairs(&p.position, &p.radius, 0.0, &mut pairs);
    pairs.iter().fold(0.0, |m: f64, &(i, j)| {
        let (i, j) = (i as usize, j as usize);
        let overlap = p.radius[i] + p.radius[j] - (p.position[j] - p.position[i]).length();
        m.max(overlap / (2.0 * p.radius[i].min(p.radius[j])))
    })
}

/// Geometric overlap reduction before any dynamics (a Jacobi projection, as in position-based
/// dynamics): each sweep pushes every overlapping pair apart along its centre line by half its
/// overlap δ, shared in inverse proportion to the disks' areas (the small disk moves), sums
/// the pushes, moves the disks and keeps them inside the outline; until the largest δ/(2R_min)
/// is ≤ `limit` or after `max_sweeps`. Placement at a high solid fraction leaves late, small
/// disks deep inside others; removing that overlap by calming (steps of a few hundred
/// nanoseconds with the velocities zeroed) costs thousands of cycles, by projection a few
/// dozen sweeps. Returns the sweeps made.
fn separate_overlaps(
    x: &mut [Vec2],
    radii: &[f64],
    g: Geometry,
    limit: f64,
    max_sweeps: u64,
) -> u64 {
    let mut grid = NeighbourGrid::new();
    let mut pairs = Vec::new();
    let mut push = vec![Vec2::ZERO; x.len()];
    for sweep in 0..max_sweeps {
        grid.pairs(x, radii, 0.0, &mut pairs);
        push.fill(Vec2::ZERO);
        let mut worst: f64 = 0.0;
        for &(i, j) in &pairs {
            let (i, j) = (i as usize, j as usize);
            let (ri, rj) = (radii[i], radii[j]);
            let d = x[j] - x[i];
            let l = d.length();
            let overlap = ri + rj - l;
            if overlap <= 0.0 {
                continue;
            }
            worst = worst.max(overlap / (2.0 * ri.min(rj)));
            // coincident centres: split along x
            let n = if l > 0.0 { d / l } else { Vec2::X };
            let (ai, aj) = (ri * ri, rj * rj);
            push[i] -= n * (0.5 * overlap * aj / (ai + aj));
            push[j] += n * (0.5 * overlap * ai / (ai + aj));
        }
        if worst <= limit {
            return sweep;
        }
        for (k, xk) in x.iter_mut().enumerate() {
            let r = radii[k];
            let moved = *xk + push[k];
            *xk = Vec2::new(
                moved.x.clamp(r, g.width - r),
                moved.y.clamp(r, g.height - r),
            );
        }
    }
    max_sweeps
}

/// Random placement, largest first, fully inside the outline: of `attempts` uniform candidate
/// spots the one with the smallest overlap relative to the particle's radius is kept (the
/// first spot with none is taken at once). A uniform cell grid keeps it O(N).
fn place<R: Rng>(
    disks: &[(f64, Phase, f64)],
    g: Geometry,
    attempts: u32,
    rng: &mut R,
) -> Vec<Vec2> {
    let rmax = disks.iter().map(|d| d.0).fold(0.0, f64::max);
    let rmin = disks.iter().map(|d| d.0).fold(f64::INFINITY, f64::min);
    // cells sized for the small particles; large ones are registered in every cell they cover
    let cell = (4.0 * rmin).max(rmax / 8.0);
    let nx = ((g.width / cell).ceil() as usize).max(1);
    let ny = ((g.height / cell).ceil() as usize).max(1);
    let mut grid: Vec<Vec<u32>> = vec![Vec::new(); nx * ny];
    let cell_of = |x: f64, y: f64| {
        let cx = ((x / cell) as usize).min(nx - 1);
        let cy = ((y / cell) as usize).min(ny - 1);
        (cx, cy)
    };
    let mut out: Vec<Vec2> = Vec::with_capacity(disks.len());
    for (k, &(r, _, _)) in disks.iter().enumerate() {
        let mut best = (f64::INFINITY, Vec2::new(0.5 * g.width, 0.5 * g.height));
        for _ in 0..attempts {
            let x = Vec2::new(
                r + rng.r#gen::<f64>() * (g.width - 2.0 * r),
                r + rng.r#gen::<f64>() * (g.height - 2.0 * r),
            );
            let reach = r + rmax;
            let (x0, y0) = cell_of((x.x - reach).max(0.0), (x.y - reach).max(0.0));
            let (x1, y1) = cell_of(x.x + reach, x.y + reach);
            let mut overlap = 0.0f64;
            for cy in y0..=y1 {
                for cx in x0..=x1 {
                    for &o in &grid[cy * nx + cx] {
                        let o = o as usize;
                        let d = (out[o] - x).length();
                        overlap = overlap.max((r + disks[o].0 - d) / r);
                    }
                }
            }
            if overlap < best.0 {
                best = (overlap, x);
            }
            if overlap <= 0.0 {
                break;
            }
        }
        let x = best.1;
        let (x0, y0) = cell_of((x.x - r).max(0.0), (x.y - r).max(0.0));
        let (x1, y1) = cell_of(x.x + r, x.y + r);
        for cy in y0..=y1 {
            for cx in x0..=x1 {
                grid[cy * nx + cx].push(k as u32);
            }
        }
        out.push(x);
    }
    out
}

#[allow(clippy::too_many_arguments)]
fn measure<S>(
    p: &Particles,
    contacts: &[SpecimenContact<S>],
    g: Geometry,
    joints: usize,
    capped_volume: (f64, f64),
    cap: f64,
    stages: Vec<StageReport>,
    start: Instant,
) -> GenesisReport {
    let pi = std::f64::consts::PI;
    let (mut paste, mut agg, mut np, mut na) = (0.0, 0.0, 0, 0);
    for k in 0..p.len() {
        let a = pi * p.radius[k] * p.radius[k];
        match p.phase[k] {
            Phase::Paste => {
                paste += a;
                np += 1;
            }
            Phase::Aggregate => {
                agg += a;
                na += 1;
            }
        }
    }
    let total = paste + agg;
    let mut lens = 0.0;
    let mut touching = 0usize;
    for c in contacts {
        let (i, j) = (c.i as usize, c.j as usize);
        let (r1, r2) = (p.radius[i], p.radius[j]);
        let d = (p.position[j] - p.position[i]).length();
        if d < r1 + r2 {
            touching += 1;
            lens += lens_area(r1, r2, d);
        }
    }
    GenesisReport {
        particles: p.len(),
        count_by_phase: (np, na),
        phase_fractions: (paste / total, agg / total),
        solid_fraction: total / g.area(),
        area_fraction: (total - lens) / g.area(),
        coordination: 2.0 * touching as f64 / p.len().max(1) as f64,
        joints,
        installation_gap: 0.0,
        joints_per_particle: 0.0,
        pressure: 0.0,
        removed_particles: 0,
        capped_volume,
        cap,
        stages,
        seconds: start.elapsed().as_secs_f64(),
    }
}

/// Area of the intersection of two disks of radii r₁, r₂ at centre distance d (PFC porosity
/// correction, note §E.4).
fn lens_area(r1: f64, r2: f64, d: f64) -> f64 {
    if d >= r1 + r2 {
        return 0.0;
    }
    let (r, s) = (r1.min(r2), r1.max(r2));
    if d <= s - r {
        return std::f64::consts::PI * r * r;
    }
    let a1 = r1
        * r1
        * ((d * d + r1 * r1 - r2 * r2) / (2.0 * d * r1))
            .clamp(-1.0, 1.0)
            .acos();
    let a2 = r2
        * r2
        * ((d * d + r2 * r2 - r1 * r1) / (2.0 * d * r2))
            .clamp(-1.0, 1.0)
            .acos();
    let k = 0.5
        * ((-d + r1 + r2) * (d + r1 - r2) * (d - r1 + r2) * (d + r1 + r2))
            .max(0.0)
            .sqrt();
    a1 + a2 - k
}
