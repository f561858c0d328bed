//! The load-bearing skeleton of a jointed specimen: the largest cluster of particles connected
//! by flat joints (union–find over the joint graph, O(N + C α(N))).
//!
//! A genesis leaves some floaters (particles with no joint) and, in small specimens, small
//! jointed islands. Nothing holds them under gravity, so they fall out of a beam during the
//! flexure seating and the balanced ratio never settles. Removing them before a test is the
//! usual DEM practice (PFC material genesis reports floaters and lets the user delete them);
//! the count removed is recorded next to every run that uses the skeleton.

use mesodem_contact::MaterialContact;
use mesodem_core::Particles;
use mesodem_packing::{Specimen, SpecimenContact};
use serde::{Deserialize, Serialize};

/// What [`bonded_skeleton`] removed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct SkeletonReport {
    /// Particles before.
    pub particles_before: usize,
    /// Particles kept (the largest joint-connected cluster).
    pub particles_kept: usize,
    /// Contacts kept.
    pub contacts_kept: usize,
}

fn find(parent: &mut [usize], mut k: usize) -> usize {
    while parent[k] != k {
        parent[k] = parent[parent[k]];
        k = parent[k];
    }
    k
}

/// The specimen restricted to its largest joint-connected cluster (ties: the cluster holding
/// the lowest particle index), with contacts re-indexed in the same (i, j) order.
#[must_use]
pub fn bonded_skeleton<P: Clone>(
    specimen: &Specimen<MaterialContact, P>,
) -> (Specimen<MaterialContact, P>, SkeletonReport) {
    let n = specimen.particles.len();
    let mut parent: Vec<usize> = (0..n).collect();
    for c in &specimen.contacts {
        if matches!(c.state, MaterialContact::Joint(_)) {
            let (a, b) = (
                find(&mut parent, c.i as usize),
                find(&mut parent, c.j as usize),
            );
            if a != b {
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    let mut size = vec![0usize; n];
    for k in 0..n {
        let r = find(&mut parent, k);
        size[r] += 1;
    }
    let root = (0..n).max_by_key(|&k| (size[k], std::cmp::Reverse(k)));
    let keep: Vec<bool> = match root {
        Some(r) => (0..n).map(|k| find(&mut parent, k) == r).collect(),
        None => vec![false; n],
    };
    let mut index = vec![u32::MAX; n];
    let src = &specimen.particles;
    let mut p = Particles::new(src.thickness);
    // particle indices of a valid specimen fit u32 (its contacts store them as u32)
    for (next, k) in (0..n).filter(|&k| keep[k]).enumerate() {
        index[k] = next as u32;
        p.position.push(src.position[k]);
        p.velocity.push(src.velocity[k]);
        p.rotation.push(src.rotation[k]);
        p.spin.push(src.spin[k]);
        p.radius.push(src.radius[k]);
        p.mass.push(src.mass[k]);
        p.inertia.push(src.inertia[k]);
        p.phase.push(src.phase[k]);
        p.force.push(src.force[k]);
        p.torque.push(src.torque[k]);
    }
    let contacts: Vec<SpecimenContact<MaterialContact>> = specimen
        .contacts
        .iter()
        .filter(|c| keep[c.i as usize] && keep[c.j as usize])
        .map(|c| SpecimenContact {
            i: index[c.i as usize],
            j: index[c.j as usize],
            state: c.state,
        })
        .collect();
    let report = SkeletonReport {
        particles_before: n,
        particles_kept: p.len(),
        contacts_kept: contacts.len(),
    };
    (
        Specimen {
            format: specimen.format,
            particles: p,
            contacts,
            min: specimen.min,
            max: specimen.max,
            provenance: specimen.provenance.clone(),
        },
        report,
    )
}
