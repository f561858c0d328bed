//! Stages 3 and 4 of the genesis: flat joints installed on every contact within the
//! installation gap and the packing balanced again (Yang et al. 2026 §4.3.2;
//! `docs/theory.md §"Genesis"`, step 5), then (optionally) the walls removed and a last
//! balance; finally the true masses back and the largest bonded cluster kept.

use mesodem_contact::{FlatJointedMaterial, LinearLaw, MaterialContact};
use mesodem_core::{Particles, Vec2};
use mesodem_scene::{Scene, WallSet};

use super::relax::{box_walls, build_scene, equalise_masses, full_balance, solve};
use super::{GenesisParams, GenesisStageRecord, scene_err};
use crate::SpecimenContact;
use crate::error::PackingError;

/// The packing's scene inside its box walls.
type BoxedScene = Scene<FlatJointedMaterial, WallSet<LinearLaw>>;
/// Contacts `(i, j, state)` as a scene hands them out.
type ContactStates = Vec<(u32, u32, MaterialContact)>;

/// Installs the joints on every contact of the relaxed `scene` within `gap` (m), moves the
/// walls out to the grains and balances again; returns the bonded scene and the joint count.
pub(super) fn install(
    params: &GenesisParams,
    law: FlatJointedMaterial,
    mut scene: BoxedScene,
    gap: f64,
    floor: f64,
    stages: &mut Vec<GenesisStageRecord>,
) -> Result<(BoxedScene, usize), PackingError> {
    let g = params.geometry;
    let joints = install_joints(&mut scene, gap, "install")?;
    // The joints start force-free (Installation::Touching), so the grain–wall overlaps would be
    // the only load left and would crush the boundary layer of the fresh bonds. As fistPkg's
    // ft_SmoothGrainWallInterface (`docs/theory.md §"Linear law"`), remove them: each wall moves
    // out to the farthest grain surface.
    let (lo, hi) = grain_extent(scene.particles());
    let builder = Scene::builder(scene.particles().clone(), law)
        .walls(box_walls(
            lo.min(Vec2::ZERO),
            hi.max(Vec2::new(g.width, g.height)),
            law.linear,
        )?)
        .contacts(scene.contacts().to_states());
    let mut scene = build_scene(builder, params, "install")?;
    equalise_masses(&mut scene)?;
    let balance = full_balance(params)?;
    stages.push(solve(&mut scene, &balance, floor, "balance with joints")?);
    Ok((scene, joints))
}

/// The installation rule: a bonded flat joint on every disk–disk pair of `scene` whose gap is
/// at most `gap` (m), replacing any state the pair had ([`Scene::install_bonds_within`]);
/// returns the pairs bonded. The genesis and [`crate::tiling::tile`] both install through it.
pub(crate) fn install_joints<W: mesodem_scene::Walls>(
    scene: &mut Scene<FlatJointedMaterial, W>,
    gap: f64,
    stage: &'static str,
) -> Result<usize, PackingError> {
    scene.install_bonds_within(gap).map_err(scene_err(stage))
}

/// The particles and contacts of the bonded `scene`; with `params.release` after removing the
/// walls and balancing once more.
pub(super) fn release(
    params: &GenesisParams,
    law: FlatJointedMaterial,
    scene: BoxedScene,
    floor: f64,
    stages: &mut Vec<GenesisStageRecord>,
) -> Result<(Particles, ContactStates), PackingError> {
    if !params.release {
        return Ok((scene.particles().clone(), scene.contacts().to_states()));
    }
    let particles = scene.particles().clone();
    let contacts = scene.contacts().to_states();
    let builder = Scene::builder(particles, law).contacts(contacts);
    let mut free = build_scene(builder, params, "release")?;
    equalise_masses(&mut free)?;
    let balance = full_balance(params)?;
    stages.push(solve(&mut free, &balance, floor, "release")?);
    Ok((free.particles().clone(), free.contacts().to_states()))
}

/// The true masses of the placed particles, kept while the static stages scale them:
/// density ρ = m/(πR²t) and inertia ratio I/(mR²) per particle.
pub(super) struct TrueMasses {
    density: Vec<f64>,
    inertia_ratio: Vec<f64>,
}

impl TrueMasses {
    /// The masses of `p` as placed.
    pub fn of(p: &Particles) -> Self {
        Self {
            inertia_ratio: (0..p.len())
                .map(|k| p.inertia[k] / (p.mass[k] * p.radius[k] * p.radius[k]))
                .collect(),
            density: (0..p.len())
                .map(|k| {
                    p.mass[k] / (std::f64::consts::PI * p.radius[k] * p.radius[k] * p.thickness)
                })
                .collect(),
        }
    }

    /// True masses back: m = ρπR²t with the grown radii, I in the original proportion (½mR²).
    pub fn restore(&self, particles: &mut Particles) {
        for k in 0..particles.len() {
            let r = particles.radius[k];
            particles.mass[k] =
                self.density[k] * std::f64::consts::PI * r * r * particles.thickness;
            particles.inertia[k] = self.inertia_ratio[k] * particles.mass[k] * r * r;
        }
    }
}

/// The finished specimen's particles (true masses, at rest) and contacts; with
/// `params.keep_largest_cluster` only the largest bonded cluster. Returns the particles
/// removed.
pub(super) fn finish(
    params: &GenesisParams,
    mut particles: Particles,
    contacts: ContactStates,
    masses: &TrueMasses,
) -> (Particles, Vec<SpecimenContact<MaterialContact>>, usize) {
    masses.restore(&mut particles);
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
    (particles, contacts, removed)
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
