//! The flat-jointed material: flat joints where the genesis installed them, the linear law on
//! every other contact (Potyondy 2012; `docs/theory.md §"Flat joint: installation"`).

use serde::{Deserialize, Serialize};

use crate::{
    ContactError, ContactKinematics, ContactLaw, ContactResponse, ContactStiffness, FlatJoint,
    FlatJointState, InstallBond, JointStrengths, LinearLaw, LinearState, MAX_ELEMENTS,
    StrengthWitness,
};

/// History of a contact in a [`FlatJointedMaterial`], its joints of capacity `N`
/// ([`FlatJointState<N>`], [`MAX_ELEMENTS`] by default; a scene of N_r ≤ 2 runs on
/// `MaterialContact<2>`, 128 bytes instead of 176). Every capacity serialises to the same
/// bytes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum MaterialContact<const N: usize = MAX_ELEMENTS> {
    /// A contact under the linear law (packing, or formed after installation).
    Linear(LinearState),
    /// An installed flat joint (bonded, partly or fully broken).
    Joint(FlatJointState<N>),
}

impl<const N: usize> MaterialContact<N> {
    /// The same contact with its joint state in the capacity `M`
    /// ([`FlatJointState::resized`]; a linear contact is copied as it is).
    pub fn resized<const M: usize>(&self) -> Result<MaterialContact<M>, ContactError> {
        Ok(match self {
            Self::Linear(s) => MaterialContact::Linear(*s),
            Self::Joint(s) => MaterialContact::Joint(s.resized::<M>()?),
        })
    }
}

/// Flat joints on installed contacts, the linear law on all others. A broken joint stays a
/// joint (compression-only, frictional elements) until the scene deletes the contact.
///
/// `N` is the capacity of the joints' states ([`FlatJoint<N>`], [`MAX_ELEMENTS`] by default);
/// [`FlatJointedMaterial::resized`] converts a material, [`MaterialContact::resized`] its
/// states. Every capacity serialises to the same bytes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FlatJointedMaterial<const N: usize = MAX_ELEMENTS> {
    /// Law of installed joints.
    pub joint: FlatJoint<N>,
    /// Law of every other contact.
    pub linear: LinearLaw,
}

impl<const N: usize> FlatJointedMaterial<N> {
    /// The same material on joint states of capacity `M` ([`FlatJoint::resized`]): refused
    /// when the joints have more elements than `M`.
    pub fn resized<const M: usize>(&self) -> Result<FlatJointedMaterial<M>, ContactError> {
        Ok(FlatJointedMaterial {
            joint: self.joint.resized::<M>()?,
            linear: self.linear,
        })
    }
}

impl<const N: usize> FlatJointedMaterial<N> {
    /// The joints' strengths ([`FlatJoint::strengths`]).
    #[must_use]
    pub fn strengths(&self) -> JointStrengths {
        self.joint.strengths()
    }

    /// The same material with joint strengths σ_t = c = φ = 0
    /// ([`FlatJoint::without_strengths`]).
    #[must_use]
    pub fn without_strengths(&self) -> Self {
        Self {
            joint: self.joint.without_strengths(),
            linear: self.linear,
        }
    }
}

impl<const N: usize> ContactLaw for FlatJointedMaterial<N> {
    type State = MaterialContact<N>;

    /// New contacts get the linear law.
    fn new_state(&self, kin: &ContactKinematics) -> MaterialContact<N> {
        MaterialContact::Linear(self.linear.new_state(kin))
    }

    /// Always inlined into the contact pass: the compiler's own choice left it out of line in
    /// some builds, at +20 % of a run's CPU time (`docs/performance.md`).
    #[inline(always)]
    fn respond(&self, kin: &ContactKinematics, state: &mut MaterialContact<N>) -> ContactResponse {
        match state {
            MaterialContact::Linear(s) => self.linear.respond(kin, s),
            MaterialContact::Joint(s) => self.joint.respond(kin, s),
        }
    }

    #[inline]
    fn respond_witnessed(
        &self,
        kin: &ContactKinematics,
        state: &mut MaterialContact<N>,
        witness: &mut StrengthWitness,
    ) -> ContactResponse {
        match state {
            MaterialContact::Linear(s) => self.linear.respond(kin, s),
            MaterialContact::Joint(s) => self.joint.respond_witnessed(kin, s, witness),
        }
    }

    fn stiffness(&self, kin: &ContactKinematics, state: &MaterialContact<N>) -> ContactStiffness {
        match state {
            MaterialContact::Linear(s) => self.linear.stiffness(kin, s),
            MaterialContact::Joint(s) => self.joint.stiffness(kin, s),
        }
    }

    #[inline]
    fn persists(&self, state: &MaterialContact<N>) -> bool {
        match state {
            MaterialContact::Linear(s) => self.linear.persists(s),
            MaterialContact::Joint(s) => self.joint.persists(s),
        }
    }

    #[inline]
    fn persists_at(&self, kin: &ContactKinematics, state: &MaterialContact<N>) -> bool {
        match state {
            MaterialContact::Linear(s) => self.linear.persists_at(kin, s),
            MaterialContact::Joint(s) => self.joint.persists_at(kin, s),
        }
    }
}

impl<const N: usize> InstallBond for FlatJointedMaterial<N> {
    fn install(&self, kin: &ContactKinematics) -> MaterialContact<N> {
        MaterialContact::Joint(self.joint.install(kin))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::size_of;

    /// The sizes the contact pass streams (docs/performance.md). Before the capacity became a
    /// parameter every state was the 8-element one: 168 bytes, 176 in a `MaterialContact`.
    /// The 2-element state drops six shear entries (48 bytes); the rest of the layout is
    /// unchanged (10 reals, N_r, 4 u32 masks: 104 bytes before the shear array).
    #[test]
    fn state_sizes() {
        assert_eq!(size_of::<FlatJointState>(), 168);
        assert_eq!(size_of::<MaterialContact>(), 176);
        assert_eq!(size_of::<FlatJointState<8>>(), 168);
        assert_eq!(size_of::<MaterialContact<8>>(), 176);
        assert_eq!(size_of::<FlatJointState<2>>(), 120);
        assert_eq!(size_of::<MaterialContact<2>>(), 128);
        // the laws themselves do not depend on the capacity
        assert_eq!(
            size_of::<FlatJointedMaterial<2>>(),
            size_of::<FlatJointedMaterial>()
        );
    }
}
