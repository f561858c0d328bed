//! Specimen genesis (Yang et al. 2026 §4.3.2; Itasca fistPkg material genesis, `ft.fis`;
//! `docs/theory.md §"Genesis"`): place the particles of a mixture with overlap inside rigid walls
//! at a target solid fraction, relax them with the linear law and high local damping to a balanced
//! state, install flat joints on every contact within the installation gap, balance again, and
//! (optionally) remove the walls and balance once more.
//!
//! One stage a file: `place` (sizes, placement, separation), `relax` (calming, density and
//! grain scaling, balanced states), `install` (joints, release, true masses, largest
//! cluster) and `outcome` (what was achieved); `params` holds the parameters and
//! [`generate`] runs the stages in order.

use std::time::Instant;

use mesodem_contact::{FlatJoint, FlatJointParams, FlatJointedMaterial, LinearLaw};
use mesodem_core::{Phase, Vec2};
use mesodem_scene::SceneError;

use crate::Specimen;
use crate::error::PackingError;

mod install;
mod outcome;
mod params;
mod place;
mod relax;

pub(crate) use install::install_joints;
pub(crate) use outcome::measure;
pub use outcome::{
    GeneratedSpecimen, GenesisOutcome, GenesisRecord, GenesisStageRecord, joints_per_particle,
};
pub use params::{
    DEFAULT_INSTALLATION_GAP, GapReference, GenesisParams, InstallationGap,
    deformability_from_mixture, paste_median_diameter,
};

/// Largest target solid fraction accepted: beyond about 0.9 a random polydisperse disk packing
/// cannot relax inside rigid walls without locked-in overlap.
pub const MAX_SOLID_FRACTION: f64 = 0.9;

/// The flat-jointed material of a genesis: joints with `params.joint` strengths and the
/// mixture's deformability, frictionless linear contacts elsewhere.
pub fn genesis_law(params: &GenesisParams) -> Result<FlatJointedMaterial, PackingError> {
    let materials = deformability_from_mixture(&params.mixture)?;
    let joint = FlatJoint::new(FlatJointParams {
        materials,
        ..params.joint
    })?;
    let linear = LinearLaw::deformability(materials, 0.0)?;
    Ok(FlatJointedMaterial { joint, linear })
}

/// Runs the genesis: place, relax, install, release, measure.
pub fn generate(params: &GenesisParams) -> Result<GeneratedSpecimen, PackingError> {
    let start = Instant::now();
    params.validate()?;
    let g = params.geometry;
    let cap = g.particle_cap();
    let (mixture, moved) = params.mixture.capped(cap)?;
    let moved_of = |ph: Phase| moved.iter().find(|(p, _)| *p == ph).map_or(0.0, |m| m.1);
    let law = genesis_law(params)?;

    // 1. sizes per phase, placed largest first with bounded overlap
    let (particles, separation) = place::place_mixture(params, &mixture)?;
    let masses = install::TrueMasses::of(&particles);
    let mut stages = vec![separation];
    // 2. relax inside rigid, frictionless walls
    let relaxed = relax::relax(params, law, particles, &mut stages)?;
    // 3. joints on every contact within the installation gap, balance again
    let gap = params.installation_gap.length(&params.mixture)?;
    let floor = relaxed.floor;
    let (scene, joints) = install::install(params, law, relaxed.scene, gap, floor, &mut stages)?;
    // 4. release, true masses, largest cluster
    let (particles, contacts) = install::release(params, law, scene, floor, &mut stages)?;
    let (particles, contacts, removed) = install::finish(params, particles, contacts, &masses);

    let mut outcome = outcome::measure(
        &particles,
        &contacts,
        g,
        joints,
        (moved_of(Phase::Paste), moved_of(Phase::Aggregate)),
        cap,
        stages,
        start,
    );
    outcome.removed_particles = removed;
    outcome.pressure = relaxed.pressure;
    outcome.installation_gap = gap;
    outcome.joints_per_particle = joints_per_particle(&particles, &contacts);
    Ok(Specimen {
        format: crate::SPECIMEN_FORMAT,
        particles,
        contacts,
        min: Vec2::ZERO,
        max: Vec2::new(g.width, g.height),
        provenance: GenesisRecord {
            params: params.clone(),
            outcome,
            law,
        },
    })
}

/// The error of a scene call in genesis stage `stage`.
fn scene_err(stage: &'static str) -> impl Fn(SceneError) -> PackingError {
    move |source| PackingError::Scene { stage, source }
}
