//! The contact-law traits: values in, values out.

use crate::{ContactKinematics, ContactResponse, ContactStiffness, StrengthWitness};

/// A force–displacement law for one contact.
///
/// A law sees only the [`ContactKinematics`] of one contact and that contact's history
/// ([`ContactLaw::State`]); it never sees the particle store. [`ContactLaw::respond`] is
/// infallible and allocation-free: parameters were validated when the law was built.
pub trait ContactLaw: Send + Sync {
    /// Per-contact history (shear forces, bond flags, …).
    type State: Clone + Send + Sync + std::fmt::Debug;

    /// State of a contact detected for the first time with kinematics `kin`.
    fn new_state(&self, kin: &ContactKinematics) -> Self::State;

    /// Advances the contact by one step (`kin.dt`) and returns the force and moment on body 2.
    fn respond(&self, kin: &ContactKinematics, state: &mut Self::State) -> ContactResponse;

    /// [`ContactLaw::respond`], noting its strength-dependent decisions in `witness`
    /// ([`StrengthWitness`]). The default notes nothing: right for a law whose update does not
    /// depend on bond strengths; a law whose update does must note every such decision.
    fn respond_witnessed(
        &self,
        kin: &ContactKinematics,
        state: &mut Self::State,
        witness: &mut StrengthWitness,
    ) -> ContactResponse {
        let _ = witness;
        self.respond(kin, state)
    }

    /// Stiffnesses for the stable time-step estimate.
    fn stiffness(&self, kin: &ContactKinematics, state: &Self::State) -> ContactStiffness;

    /// `true` while the contact must be kept even with its surfaces apart (a bonded joint). A
    /// contact that does not persist is deleted once its gap exceeds the detection range.
    fn persists(&self, state: &Self::State) -> bool;

    /// `true` while the contact must be kept, judged on the kinematics `kin` of the update just
    /// made: the scene asks this once the contact's gap exceeds the detection range. The
    /// default is [`ContactLaw::persists`]; a law whose contacts may carry load across a centre
    /// gap (a flat joint installed within an installation gap) overrides it.
    fn persists_at(&self, kin: &ContactKinematics, state: &Self::State) -> bool {
        let _ = kin;
        self.persists(state)
    }
}

/// A law that can turn an existing contact into a bonded joint (material genesis: "install
/// flat joints on every contact within the installation gap", Potyondy 2012).
pub trait InstallBond: ContactLaw {
    /// The state of a freshly installed, fully bonded joint for the contact `kin`.
    fn install(&self, kin: &ContactKinematics) -> Self::State;
}
