//! The numerical specimens of one mixture (Yang et al. 2026, §4.2, §4.3.2–4.3.4): a flexure
//! beam and a prism (compression and tension use the same packing procedure, §4.3.4), made
//! by `mesodem_packing::generate` and reduced to their bonded skeleton
//! ([`crate::bonded_skeleton`]); and the flat-jointed material with given strengths.

use mesodem_contact::{FlatJoint, FlatJointParams, FlatJointedMaterial, LinearLaw};
pub(crate) use mesodem_packing::SpecimenScale;
use mesodem_packing::{GeneratedSpecimen, GenesisParams, Geometry, generate};
use serde::{Deserialize, Serialize};

use crate::bonded_skeleton::{SkeletonPruning, bonded_skeleton};
use crate::error::Result;
use crate::mixture_preset::MixturePreset;
use crate::strengths::Strengths;

/// A specimen with how it was reduced to its skeleton.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TestSpecimen {
    /// The specimen (skeleton).
    pub specimen: GeneratedSpecimen,
    /// What the reduction removed.
    pub skeleton: SkeletonPruning,
    /// Genesis wall time (s), failed attempts included.
    pub genesis_seconds: f64,
    /// The seed of the genesis that succeeded.
    pub seed: u64,
    /// Genesis attempts (1 unless a seed failed, see [`GENESIS_ATTEMPTS`]).
    pub attempts: u32,
}

/// Most genesis attempts per specimen. A genesis can fail for one seed (e.g. no contact left
/// for the stable time step); the next attempt uses seed + [`RESEED_STRIDE`]. The seed used
/// and the attempts are recorded with the specimen.
pub const GENESIS_ATTEMPTS: u32 = 3;

/// Seed increment between genesis attempts.
pub const RESEED_STRIDE: u64 = 1_000_003;

/// The beam and the prism of one mixture.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MixtureSpecimens {
    /// Flexure beam.
    pub beam: TestSpecimen,
    /// Prism for compression and tension.
    pub prism: TestSpecimen,
    /// The scale they were made at.
    pub scale: SpecimenScale,
}

fn make(
    preset: &MixturePreset,
    geometry: Geometry,
    median: f64,
    seed: u64,
) -> Result<TestSpecimen> {
    let t = std::time::Instant::now();
    let mixture = preset.packing_mixture(median)?;
    let mut attempt = 1;
    loop {
        let s = seed.wrapping_add(RESEED_STRIDE * u64::from(attempt - 1));
        let mut params =
            GenesisParams::paper(geometry, mixture.clone(), s, preset.dem.installation_gap)?;
        if let Some(n) = preset.dem.elements {
            params.joint = params.joint.with_elements(n)?;
        }
        match generate(&params) {
            Ok(raw) => {
                let (specimen, skeleton) = bonded_skeleton(&raw);
                return Ok(TestSpecimen {
                    specimen,
                    skeleton,
                    genesis_seconds: t.elapsed().as_secs_f64(),
                    seed: s,
                    attempts: attempt,
                });
            }
            Err(e) if attempt >= GENESIS_ATTEMPTS => return Err(e.into()),
            Err(_) => attempt += 1,
        }
    }
}

/// Generates the beam (seed `seed`) and the prism (seed `seed + 1`) of `preset` at `scale`.
pub fn mixture_specimens(
    preset: &MixturePreset,
    scale: SpecimenScale,
    seed: u64,
) -> Result<MixtureSpecimens> {
    Ok(MixtureSpecimens {
        beam: beam_specimen(preset, scale, seed)?,
        prism: prism_specimen(preset, scale, seed)?,
        scale,
    })
}

/// The beam of [`mixture_specimens`] alone.
pub fn beam_specimen(
    preset: &MixturePreset,
    scale: SpecimenScale,
    seed: u64,
) -> Result<TestSpecimen> {
    make(preset, scale.beam(), scale.paste_median(), seed)
}

/// The prism of [`mixture_specimens`] alone.
pub fn prism_specimen(
    preset: &MixturePreset,
    scale: SpecimenScale,
    seed: u64,
) -> Result<TestSpecimen> {
    make(
        preset,
        scale.prism(),
        scale.paste_median(),
        seed.wrapping_add(1),
    )
}

/// The specimen's flat-jointed material with strengths `s`, residual friction `friction` and
/// interface strength factor `interface_strength_factor` (β; 1: the paper's equal strengths
/// for every phase pair): the bond strength set (σ_t, c, φ, μ, β) of the flat joint (Potyondy
/// 2012) replaced whole, the rest of `base`'s law kept (E*, κ*, N_r, λ, the installation and
/// breakage rules, the linear law: the joint states carry k_n, k_s from the installation).
/// The parameters are validated once, by [`FlatJoint::new`].
pub fn material(
    base: &FlatJointedMaterial,
    s: &Strengths,
    friction: f64,
    interface_strength_factor: f64,
) -> Result<FlatJointedMaterial> {
    let joint = FlatJoint::new(FlatJointParams {
        tensile_strength: s.tensile_strength,
        cohesion: s.cohesion,
        friction_angle: s.friction_angle,
        friction,
        interface_strength_factor,
        ..*base.joint.params()
    })?;
    Ok(FlatJointedMaterial {
        joint,
        linear: base.linear,
    })
}

/// A linear law for rig walls (supports, punches, platens) with the specimen's deformability
/// and Coulomb friction `friction`.
pub fn wall_law(base: &FlatJointedMaterial, friction: f64) -> Result<LinearLaw> {
    Ok(LinearLaw::deformability(
        base.joint.params().materials,
        friction,
    )?)
}

#[cfg(test)]
mod tests {
    use mesodem_contact::MaterialContact;

    use super::*;

    /// The N_r probe reaches the genesis: every joint of the quick beam has the preset's
    /// element count, and so has the law its provenance records.
    #[test]
    fn a_preset_with_four_elements_makes_joints_of_four_elements() {
        let preset = MixturePreset::m20l30().with_joint_elements(4).unwrap();
        let beam = beam_specimen(&preset, SpecimenScale::Quick, 5)
            .unwrap()
            .specimen;
        assert_eq!(beam.provenance.law.joint.params().elements, 4);
        let joints: Vec<u8> = beam
            .contacts
            .iter()
            .filter_map(|c| match &c.state {
                MaterialContact::Joint(st) => Some(st.elements),
                MaterialContact::Linear(_) => None,
            })
            .collect();
        assert!(joints.len() > 100, "{} joints", joints.len());
        assert!(joints.iter().all(|&n| n == 4));
    }
}
