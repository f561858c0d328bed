//! The force passes of a decomposed step: disk–disk contacts (parallel), the per-particle sums
//! (parallel) and the disk–wall contacts of the owned particles; the plain scene's tests and
//! updates (`force_pass`, `scene/step.rs`), in orders the partition cannot change.

use mesodem_contact::{ContactKinematics, ContactLaw};
use mesodem_core::{ParticleId, Real, Vec2, WallId};
use rayon::prelude::*;

use super::decomposed_scene::DecomposedCrack;
use super::exact_sum::ExactSum;
use super::step_terms::StepTerms;
use super::{DecomposedScene, RankComm};
use crate::force_pass::{CONTACT_CHUNK, PARTICLE_CHUNK, beyond_reach, disk, wall_kinematics};
use crate::walls::moment_about;
use crate::{BodyForce, ContactSlot, Crack, Loading, Walls};

/// The contact pass's partial figures of one chunk of pairs.
#[derive(Debug, Default)]
struct DiskTerms {
    stored: ExactSum,
    friction: ExactSum,
    breakage: ExactSum,
    force: ExactSum,
    active: u64,
    breaks: u64,
    cracks: Vec<DecomposedCrack>,
}

impl DiskTerms {
    fn merge(mut self, mut o: DiskTerms) -> DiskTerms {
        self.stored.merge(o.stored);
        self.friction.merge(o.friction);
        self.breakage.merge(o.breakage);
        self.force.merge(o.force);
        self.active += o.active;
        self.breaks += o.breaks;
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
            t.stored.add(r.stored_energy);
            t.friction.add(r.dissipated_friction);
            t.breakage.add(r.dissipated_breakage);
            t.force.add(r.force.length());
            t.active += 1;
            if !r.events.is_empty() {
                t.breaks += u64::from(r.events.count());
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
        terms.stored.merge(t.stored);
        terms.friction.merge(t.friction);
        terms.breakage.merge(t.breakage);
        terms.contact_force.merge(t.force);
        terms.disk_active += t.active;
        terms.breaks += t.breaks;
        t.cracks
    }

    /// Each owned particle's force and torque: its slots in increasing partner global id.
    pub(super) fn sum_pass(&mut self) {
        let c = &self.contacts;
        let n = self.n_own;
        let rows = |base: usize, force: &mut [Vec2], torque: &mut [Real]| {
            for (k, (f, t)) in force.iter_mut().zip(torque.iter_mut()).enumerate() {
                let i = base + k;
                let (a, b) = (c.csr_start[i] as usize, c.csr_start[i + 1] as usize);
                let mut fi = Vec2::ZERO;
                let mut ti = 0.0;
                for &e in &c.csr[a..b] {
                    let slot = &c.disk.slot[(e >> 1) as usize];
                    // body 2 gets +F and τ₂, body 1 −F and τ₁ (x − y is x + (−y) exactly:
                    // the plain sum pass's bits)
                    if e & 1 == 1 {
                        fi += slot.force;
                        ti += slot.torque2;
                    } else {
                        fi -= slot.force;
                        ti += slot.torque1;
                    }
                }
                *f = fi;
                *t = ti;
            }
        };
        let p = &mut self.local;
        let (force, torque) = (&mut p.force[..n], &mut p.torque[..n]);
        match self.pool.as_deref() {
            Some(pool) => pool.install(|| {
                force
                    .par_chunks_mut(PARTICLE_CHUNK)
                    .zip(torque.par_chunks_mut(PARTICLE_CHUNK))
                    .enumerate()
                    .for_each(|(k, (f, t))| rows(k * PARTICLE_CHUNK, f, t));
            }),
            None => force
                .chunks_mut(PARTICLE_CHUNK)
                .zip(torque.chunks_mut(PARTICLE_CHUNK))
                .enumerate()
                .for_each(|(k, (f, t))| rows(k * PARTICLE_CHUNK, f, t)),
        }
    }

    /// Disk–wall contacts of the owned particles, in (particle, wall) order (the plain wall
    /// pass's tests and updates); the reactions go to exact per-wall sums.
    pub(super) fn wall_pass(&mut self, terms: &mut StepTerms) {
        let dt = self.dt;
        let range = self.params.contact_range;
        let law = self.walls.law();
        let p = &mut self.local;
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
            terms.stored.add(r.stored_energy);
            terms.friction.add(r.dissipated_friction);
            terms.breakage.add(r.dissipated_breakage);
            terms.contact_force.add(r.force.length());
            terms.wall_active += 1;
            if !r.events.is_empty() {
                terms.breaks += u64::from(r.events.count());
            }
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
    }
}
