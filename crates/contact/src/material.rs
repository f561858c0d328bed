//! The flat-jointed material: flat joints where the genesis installed them, the linear law on
//! every other contact (Potyondy 2012; flat-joint note §A.9).

use serde::{Deserialize, Serialize};

use crate::{
    ContactKinematics, ContactLaw, ContactResponse, ContactStiffness, FlatJoint, FlatJointState,
    InstallBond, LinearLaw, LinearState,
};

/// History of a contact in a [`FlatJointedMaterial`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum MaterialContact {
    /// A contact under the linear law (packing, or formed after installation).
    Linear(LinearState),
    /// An installed flat joint (bonded, partly or fully broken).
    Joint(FlatJointState),
}

/// Flat joints on installed contacts, the linear law on all others. A broken joint stays a
/// joint (compression-only, frictional elements) until the scene deletes the contact.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FlatJointedMaterial {
    /// Law of installed joints.
    pub joint: FlatJoint,
    /// Law of every other contact.
    pub linear: LinearLaw,
}

impl ContactLaw for FlatJointedMaterial {
    type State = MaterialContact;

    /// New contacts get the linear law.
    fn new_state(&self, kin: &ContactKinematics) -> MaterialContact {
        MaterialContact::Linear(self.linear.new_state(kin))
    }

    #[inline]
    fn respond(&self, kin: &ContactKinematics, state: &mut MaterialContact) -> ContactResponse {
        match state {
            MaterialContact::Linear(s) => self.linear.respond(kin, s),
            MaterialContact::Joint(s) => self.joint.respond(kin, s),
        }
    }

    fn stiffness(&self, kin: &ContactKinematics, state: &MaterialContact) -> ContactStiffness {
        match state {
            MaterialContact::Linear(s) => self.linear.stiffness(kin, s),
            MaterialContact::Joint(s) => self.joint.stiffness(kin, s),
        }
    }

    #[inline]
    fn persists(&self, state: &MaterialContact) -> bool {
        match state {
            MaterialContact::Linear(s) => self.linear.persists(s),
            MaterialContact::Joint(s) => self.joint.persists(s),
        }
    }

    #[inline]
    fn persists_at(&self, kin: &ContactKinematics, state: &MaterialContact) -> bool {
        match state {
            MaterialContact::Linear(s) => self.linear.persists_at(kin, s),
            MaterialContact::Joint(s) => self.joint.persists_at(kin, s),
        }
    }
}

impl InstallBond for FlatJointedMaterial {
    fn install(&self, kin: &ContactKinematics) -> MaterialContact {
        MaterialContact::Joint(self.joint.install(kin))
    }
}
