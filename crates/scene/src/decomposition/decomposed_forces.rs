//! The force passes of a decomposed step: disk–disk contacts (parallel), the per-particle sums
//! (parallel) and the disk–wall contacts of the owned particles; the plain scene's tests and
//! updates (`force_pass`, `scene/step.rs`), in orders the partition cannot change.

use mesodem_contact::{ContactKinematics, ContactLaw};
use mesodem_core::{ParticleId, Real, WallId};
use rayon::prelude::*;

use super::decomposed_scene::DecomposedCrack;
use super::step_terms::{ResponseSums, StepTerms};
use super::{DecomposedScene, RankComm};
use crate::force_pass::{CONTACT_CHUNK, SlotRows, beyond_reach, disk, sum_pass, wall_kinematics};
use crate::walls::moment_about;
use crate::{BodyForce, ContactSlot, Crack, Loading, Walls};

/// The contact pass's partial figures of one chunk of pairs.
#[derive(Debug, Default)]
struct DiskTerms {
    sums: ResponseSums,
    cracks: Vec<DecomposedCrack>,
}

impl DiskTerms {
    fn merge(mut self, mut o: DiskTerms) -> DiskTerms {
        self.sums.merge(&o.sums);
        self.cracks.append(&mut o.cracks);
        self
    }
}

/// A pair's two global ids, or its two local indices.
type PairIds = (u32, u32);

/// What every task of the contact pass reads.
struct PassInput<'a, L> {
    law: &'a L,
    p: &'a mesodem_core::Particles,
    home: &'a [u32],
    n_own: usize,
    dt: Real,
    range: Real,
    step: u64,
}

/// Advances one chunk of disk–disk pairs (the plain contact pass's tests and updates, in its
/// order: `force_pass::contact_chunk` and `advance_contact`).
fn disk_chunk<L: ContactLaw>(
    input: &PassInput<'_, L>,
    (gid, local): (&[PairIds], &[PairIds]),
    states: &mut [Option<L::State>],
    slots: &mut [ContactSlot],
) -> DiskTerms {
    let PassInput {
        law,
        p,
        n_own,
        dt,
        range,
        ..
    } = *input;
    let mut t = DiskTerms::default();
    let pairs = gid
        .iter()
        .zip(local)
        .zip(states.iter_mut())
        .zip(slots.iter_mut());
    for (((&gid, &(i, j)), state), slot) in pairs {
        let (i, j) = (i as usize, j as usize);
        if state.is_none() {
            let reach = p.radius[i] + p.radius[j] + range;
            if (p.position[j] - p.position[i]).length_squared() > reach * reach {
                *slot = ContactSlot::default();
                continue;
            }
        }
        let kin = ContactKinematics::disk_disk(&disk(p, i), &disk(p, j), p.thickness, dt);
        let st = match state {
            Some(st) => st,
            None => {
                if kin.gap > range {
                    *slot = ContactSlot::default();
                    continue;
                }
                state.insert(law.new_state(&kin))
            }
        };
        let r = law.respond(&kin, st);
        *slot = ContactSlot::of(&kin, &r);
        let delete = kin.gap > range && !law.persists_at(&kin, st);
        // the owner of record (body 1's rank) counts it; the replica's copy is dropped
        if i < n_own {
            t.sums.add(&r);
            if !r.events.is_empty() {
                for (element, mode) in r.events.iter() {
                    t.cracks.push(DecomposedCrack {
                        crack: Crack {
                            step: input.step,
                            particles: (ParticleId(gid.0), ParticleId(gid.1)),
                            point: kin.point,
                            element,
                            mode,
                        },
                        ranks: (input.home[i], input.home[j]),
                    });
                }
            }
        }
        if delete {
            *state = None;
        }
    }
    t
}

impl<L: ContactLaw, W: Walls, G: BodyForce, C: RankComm, D: Loading>
    DecomposedScene<L, W, G, C, D>
{
    /// Disk–disk contacts; returns the breaks this rank is owner of record of.
    pub(super) fn contact_pass(&mut self, terms: &mut StepTerms) -> Vec<DecomposedCrack> {
        let input = PassInput {
            law: &self.law,
            p: &self.local,
            home: &self.home,
            n_own: self.n_own,
            dt: self.dt,
            range: self.params.contact_range,
            step: self.step,
        };
        let d = &mut self.contacts.disk;
        let (gid, local) = (&d.gid, &d.local);
        let t = match self.pool.as_deref() {
            Some(pool) => pool.install(|| {
                gid.par_chunks(CONTACT_CHUNK)
                    .zip(local.par_chunks(CONTACT_CHUNK))
                    .zip(d.state.par_chunks_mut(CONTACT_CHUNK))
                    .zip(d.slot.par_chunks_mut(CONTACT_CHUNK))
                    .map(|(((g, l), st), sl)| disk_chunk(&input, (g, l), st, sl))
                    .reduce(DiskTerms::default, DiskTerms::merge)
            }),
            None => gid
                .chunks(CONTACT_CHUNK)
                .zip(local.chunks(CONTACT_CHUNK))
                .zip(d.state.chunks_mut(CONTACT_CHUNK))
                .zip(d.slot.chunks_mut(CONTACT_CHUNK))
                .map(|(((g, l), st), sl)| disk_chunk(&input, (g, l), st, sl))
                .fold(DiskTerms::default(), DiskTerms::merge),
        };
        terms.add_responses(&t.sums, false);
        t.cracks
    }

    /// Each owned particle's force and torque: its slots in increasing partner global id (the
    /// plain sum pass over the rank's rows).
    pub(super) fn sum_pass(&mut self) {
        let c = &self.contacts;
        let rows = SlotRows {
            csr_start: &c.csr_start,
            csr: &c.csr,
            slots: &c.disk.slot,
        };
        let n = self.n_own;
        let p = &mut self.local;
        sum_pass(
            self.pool.as_deref(),
            rows,
            &mut p.force[..n],
            &mut p.torque[..n],
        );
    }

    /// Disk–wall contacts of the owned particles, in (particle, wall) order (the plain wall
    /// pass's tests and updates); the reactions go to exact per-wall sums.
    pub(super) fn wall_pass(&mut self, terms: &mut StepTerms) {
        let dt = self.dt;
        let range = self.params.contact_range;
        let law = self.walls.law();
        let p = &mut self.local;
        let mut responses = ResponseSums::default();
        for pair in &mut self.contacts.wall {
            let (w, i) = (WallId(pair.wall), pair.local as usize);
            let x = self.walls.closest_point(w, p.position[i]);
            if pair.state.is_none() && beyond_reach(p, i, x, range) {
                pair.slot = ContactSlot::default();
                continue;
            }
            let kin = wall_kinematics(&self.walls, p, w, i, x, dt);
            let st = match &mut pair.state {
                Some(st) => st,
                None => {
                    if kin.gap > range {
                        pair.slot = ContactSlot::default();
                        continue;
                    }
                    pair.state.insert(law.new_state(&kin))
                }
            };
            let r = law.respond(&kin, st);
            let slot = ContactSlot::of(&kin, &r);
            responses.add(&r);
            if kin.gap > range && !law.persists_at(&kin, st) {
                pair.state = None;
            }
            pair.slot = slot;
            p.force[i] -= slot.force;
            p.torque[i] += slot.torque1;
            let reaction = &mut terms.wall[w.index()];
            reaction[0].add(slot.force.x);
            reaction[1].add(slot.force.y);
            // couple on the wall = torque2 − branch2 × F, moment about the reference point
            let couple = slot.torque2 - mesodem_core::cross(kin.branch2, slot.force);
            reaction[2].add(moment_about(
                self.walls.reference_point(w),
                kin.point,
                slot.force,
                couple,
            ));
        }
        terms.add_responses(&responses, true);
    }
}
