//! The load-bearing skeleton of a jointed specimen: the largest cluster of particles connected
//! by flat joints (`mesodem_packing::largest_joint_cluster`; the genesis keeps only it by
//! default, so on a fresh genesis specimen this removes nothing).
//!
//! A genesis leaves some floaters (particles with no joint) and, in small specimens, small
//! jointed islands. Nothing holds them under gravity, so they fall out of a beam during the
//! flexure seating and the balanced ratio never settles. Removing them before a test is the
//! usual DEM practice (PFC material genesis reports floaters and lets the user delete them);
//! the count removed is recorded next to every run that uses the skeleton.

use mesodem_contact::MaterialContact;
use mesodem_packing::Specimen;
use serde::{Deserialize, Serialize};

/// What [`bonded_skeleton`] removed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct SkeletonPruning {
    /// Particles before.
    pub particles_before: usize,
    /// Particles kept (the largest joint-connected cluster).
    pub particles_kept: usize,
    /// Contacts kept.
    pub contacts_kept: usize,
}

/// The specimen restricted to its largest joint-connected cluster
/// ([`Specimen::largest_joint_cluster`]), with what was removed.
#[must_use]
pub fn bonded_skeleton<P: Clone>(
    specimen: &Specimen<MaterialContact, P>,
) -> (Specimen<MaterialContact, P>, SkeletonPruning) {
    let kept = specimen.largest_joint_cluster();
    let pruning = SkeletonPruning {
        particles_before: specimen.particles.len(),
        particles_kept: kept.particles.len(),
        contacts_kept: kept.contacts.len(),
    };
    (kept, pruning)
}
