//! The collective gathers of a decomposed scene's results: the particles, the breaks and the
//! contact forces, each once and in global-id order, and a grip's summed reaction, reduced
//! exactly (docs/scale-out.md, "Sums that stay deterministic"). Every rank gets the same
//! bits, whatever the rank count or grid.

use mesodem_core::{ParticleId, Particles, Vec2};
use mesodem_integrator::Reaction;

use super::exact_sum::ExactSum;
use super::wire::{ParticleRecord, decode, encode};
use super::{
    ContactForce, DecomposedCrack, DecomposedScene, EXACT_SUM_BYTES, RankComm, RankLaw, RankWalls,
};
use crate::{BodyForce, Loading, SceneError};

impl<L: RankLaw, W: RankWalls, G: BodyForce + Clone, C: RankComm, D: Loading + Clone>
    DecomposedScene<L, W, G, C, D>
{
    /// Every rank's owned particles, in global-id order, with the forces and torques of the
    /// last step (collective; every rank gets the whole store).
    pub fn gather_particles(&mut self) -> Result<Particles, SceneError> {
        let mine: Vec<ParticleRecord> = (0..self.n_own)
            .map(|i| ParticleRecord::of(&self.local, i, self.gid[i]))
            .collect();
        let all = self.comm.all_gather(&encode(self.rank, &mine)?)?;
        let mut records = Vec::with_capacity(self.global_count);
        for bytes in &all {
            records.extend(decode::<Vec<ParticleRecord>>(self.rank, bytes)?);
        }
        records.sort_by_key(|r| r.gid);
        let whole = records.len() == self.global_count
            && records.iter().enumerate().all(|(k, r)| r.gid as usize == k);
        if !whole {
            return Err(SceneError::Communication {
                rank: self.rank,
                message: format!(
                    "the ranks own {} particles, not each of the {} exactly once",
                    records.len(),
                    self.global_count
                ),
            });
        }
        let mut p = Particles::new(self.local.thickness);
        for r in &records {
            r.push_to(&mut p);
        }
        Ok(p)
    }

    /// Every break so far, counted once, sorted by step, then pair, then element (collective).
    pub fn gather_cracks(&mut self) -> Result<Vec<DecomposedCrack>, SceneError> {
        let all = self.comm.all_gather(&encode(self.rank, &self.cracks)?)?;
        let mut cracks = Vec::new();
        for bytes in &all {
            cracks.extend(decode::<Vec<DecomposedCrack>>(self.rank, bytes)?);
        }
        // each pair's breaks come from one rank, element by element: a stable sort keeps that
        cracks.sort_by_key(|c| (c.crack.step, c.crack.particles.0.0, c.crack.particles.1.0));
        Ok(cracks)
    }

    /// The force on body 2 of every disk–disk pair holding a state after the last step, once
    /// each (its owner of record's copy), in increasing (body 1, body 2) global id
    /// (collective; every rank gets the whole list).
    pub fn gather_contact_forces(&mut self) -> Result<Vec<ContactForce>, SceneError> {
        let d = &self.contacts.disk;
        let mine: Vec<ContactForce> = d
            .stateful()
            .filter(|&(_, g, _)| self.owns(g.0))
            .map(|(k, g, _)| ContactForce {
                particles: (g.0, g.1),
                force: d.slot[k].force,
            })
            .collect();
        let all = self.comm.all_gather(&encode(self.rank, &mine)?)?;
        let mut out = Vec::new();
        for bytes in &all {
            out.extend(decode::<Vec<ContactForce>>(self.rank, bytes)?);
        }
        out.sort_by_key(|c| c.particles);
        Ok(out)
    }

    /// The summed reaction of the DOF constraints on `ids` in the last step (a grip's load
    /// cell, [`crate::Grips::reaction`]), reduced exactly over the ranks (collective; the same
    /// bits on every rank and for every rank count).
    pub fn total_reaction(&mut self, ids: &[ParticleId]) -> Result<Reaction, SceneError> {
        let mut sums = [ExactSum::ZERO; 3];
        for id in ids {
            if let Ok(k) = self.reactions.binary_search_by_key(&id.0, |r| r.0) {
                let r = self.reactions[k].1;
                sums[0].add(r.force.x);
                sums[1].add(r.force.y);
                sums[2].add(r.torque);
            }
        }
        let mut mine = Vec::with_capacity(3 * EXACT_SUM_BYTES);
        for s in &sums {
            s.to_bytes(&mut mine);
        }
        let mut total = [ExactSum::ZERO; 3];
        for bytes in self.comm.all_gather(&mine)? {
            for (k, t) in total.iter_mut().enumerate() {
                let at = k * EXACT_SUM_BYTES;
                let part = bytes
                    .get(at..at + EXACT_SUM_BYTES)
                    .and_then(ExactSum::from_bytes)
                    .ok_or_else(|| SceneError::Communication {
                        rank: self.rank,
                        message: format!("cannot read a reaction sum ({} bytes)", bytes.len()),
                    })?;
                t.merge(part);
            }
        }
        Ok(Reaction {
            force: Vec2::new(total[0].value(), total[1].value()),
            torque: total[2].value(),
        })
    }
}
