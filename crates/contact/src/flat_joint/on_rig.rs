//! The flat joint of the contact tests on the two-body rig (the crate's tests, and feature
//! `proptest-support` for the integration tests).

use mesodem_core::{Phase, Real};

use super::{FlatJoint, FlatJointParams, FlatJointState};
use crate::{ContactError, ElasticProps, InstallBond, PairRig, PhaseTable};

/// A flat joint of `elements` elements, tensile strength and cohesion as given (Pa),
/// φ = 0.6 rad, μ = 0.4 and E* = 30 GPa, κ* = 2.5 for both phases, installed on the touching
/// paste–aggregate pair of radii 1 and 1.5 mm: the joint, the rig and the installed state.
pub fn installed_flat_joint(
    tensile_strength: Real,
    cohesion: Real,
    elements: usize,
) -> Result<(FlatJoint, PairRig, FlatJointState), ContactError> {
    let props = PhaseTable::uniform(ElasticProps::new(30e9, 2.5)?);
    let params = FlatJointParams::new(props, tensile_strength, cohesion, 0.6, 0.4)?
        .with_elements(elements)?;
    let joint = FlatJoint::new(params)?;
    let rig = PairRig::new(1e-3, 1.5e-3, 0.0, (Phase::Paste, Phase::Aggregate));
    let state = joint.install(&rig.kinematics());
    Ok((joint, rig, state))
}
