//! One step of a decomposed scene: the plain step's physics (`scene/step.rs`), with the
//! ghosts' states exchanged first, every sum made partition-independent, and one collective
//! reduction (docs/scale-out.md, "Sums that stay deterministic").
//!
//! 1. Ghost states from the face neighbours; a neighbour rebuild when one is due.
//! 2. Contact pass over the rank's pairs (parallel, any chunking): each pair writes its own
//!    slot and state, computed from bitwise-copied inputs in the orientation body 1 = smaller
//!    global id, so a pair across a face gets the same force and state on both ranks. Its
//!    energies, force magnitude, count and breaks go to the exact sums only on its owner of
//!    record (the rank owning body 1).
//! 3. Sum pass: each owned particle adds its slots in increasing partner global id, from +0,
//!    then subtracts its wall forces in increasing wall id: the plain scene's operations in an
//!    order the partition cannot change.
//! 4. Integration of the owned particles, one particle at a time
//!    ([`mesodem_integrator::Integrator::step_free_chunk`] on a one-particle chunk), each
//!    particle's energy terms added to exact sums. A particle the loading constrains (a grip
//!    member; the constraints are replicated in global ids, set by every rank's replica of
//!    the loading) takes [`mesodem_integrator::Integrator::step_constrained_one`] instead and
//!    keeps its reaction; the reactions' work goes to exact sums too.
//! 5. One all-gather of the exact sums, counts, the largest displacement since the last
//!    rebuild and the lowest diverged particle: every rank then applies the same wall
//!    reactions, ledger entry, step stats, guard and rebuild decision.

use mesodem_core::{ParticleId, Real, Vec2, WallId};
use mesodem_integrator::{
    Constraints, IntegratorError, PartialSums, ParticleChunk, Reaction, StepSums, WorkSums,
};
use rayon::prelude::*;

use super::exact_sum::ExactSum;
use super::step_terms::{QUANTITIES, StepTerms};
use super::wire::{GHOST_STATE_BYTES, pack_ghost_state, unpack_ghost_state};
use super::{DecomposedScene, RankComm, RankLaw, RankWalls};
use crate::force_pass::max_displacement2;
use crate::scene::step::kinetic_runaway;
use crate::{BodyForce, Loading, SceneError, StepStats};

/// One integration task's sums, its first diverged particle and its constrained particles'
/// reactions.
type Integrated = (StepTerms, Option<usize>, Vec<(u32, Reaction)>);

/// Owned particles per integration task.
const INTEGRATION_CHUNK: usize = 1024;

impl<L: RankLaw, W: RankWalls, G: BodyForce + Clone, C: RankComm, D: Loading + Clone>
    DecomposedScene<L, W, G, C, D>
{
    /// One step (collective: every rank calls it). Errors as [`crate::Scene::step`] (the same
    /// error on every rank for a divergence), plus the communication and rebuild errors.
    ///
    /// Runs on the calling thread, which alone communicates; each parallel pass is handed to
    /// the rank's pool on its own (the plain step hands over the whole step at once).
    pub fn step(&mut self) -> Result<(), SceneError> {
        self.step_in_order()
    }

    /// Runs `steps` steps.
    pub fn run(&mut self, steps: u64) -> Result<(), SceneError> {
        for _ in 0..steps {
            self.step()?;
        }
        Ok(())
    }

    fn step_in_order(&mut self) -> Result<(), SceneError> {
        self.exchange_ghost_states()?;
        if self.rebuild_pending {
            self.rebuild()?;
        }
        let dt = self.dt;
        let nw = self.walls.count();
        let mut terms = StepTerms {
            wall: vec![[ExactSum::ZERO; 3]; nw],
            ..StepTerms::default()
        };
        let mut cracks = self.contact_pass(&mut terms);
        self.sum_pass();
        if W::PRESENT {
            self.wall_pass(&mut terms);
        }
        if D::PRESENT {
            self.applied.loads.clear();
            self.loading
                .apply(self.time, &mut self.constraints, &mut self.applied);
            if !self.applied.loads.is_empty() {
                return Err(SceneError::Unsupported {
                    what: "applied point loads",
                });
            }
            if let Some(&last) = self.constraints.ids().last()
                && last as usize >= self.global_count
            {
                return Err(SceneError::UnknownParticle {
                    particle: ParticleId(last),
                    count: self.global_count,
                });
            }
        }
        let g = G::PRESENT.then(|| self.gravity.acceleration());
        self.integrate(dt, g, &mut terms);
        // the one collective of the step
        let total = self.reduce(&terms)?;
        if let Some((id, code, value)) = total.diverged {
            return Err(SceneError::Diverged {
                step: self.step,
                particle: ParticleId(id),
                quantity: QUANTITIES.get(code as usize).copied().unwrap_or("unknown"),
                value,
            });
        }
        cracks.sort_by_key(|c| (c.crack.particles.0.0, c.crack.particles.1.0));
        self.cracks.append(&mut cracks);
        let mut boundary = WorkSums::ZERO;
        if W::PRESENT {
            let mut work = WorkSums::ZERO;
            for (k, r) in total.wall.iter().enumerate() {
                let w = WallId(k as u32);
                let (f, m) = (Vec2::new(r[0].value(), r[1].value()), r[2].value());
                self.walls.set_reaction(w, f, m);
                let (v0, v1) = (self.wall_prev_velocity[k], self.walls.velocity(w));
                work += WorkSums::of(-f.x, v0.x, v1.x, dt);
                work += WorkSums::of(-f.y, v0.y, v1.y, dt);
            }
            boundary += work;
            for w in self.walls.ids() {
                let v = self.walls.velocity(w);
                self.wall_travel[w.index()] += v.length() * dt;
                self.wall_prev_velocity[w.index()] = v;
            }
            self.walls.advance(dt);
        }
        let step_sums = StepSums {
            kinetic_sync: total.kinetic_sync.value(),
            kinetic_half: total.kinetic_half.value(),
            damping: WorkSums {
                q: total.damping_q.value(),
                p: total.damping_p.value(),
            },
            reaction: WorkSums {
                q: total.reaction_q.value(),
                p: total.reaction_p.value(),
            },
            body: WorkSums {
                q: total.body_q.value(),
                p: total.body_p.value(),
            },
            unbalanced: total.unbalanced.value(),
            free: total.free as usize,
        };
        let entry = step_sums.energy(
            total.stored.value(),
            total.friction.value(),
            total.breakage.value(),
            boundary,
        );
        self.ledger.record(&entry);
        self.stats = StepStats::from_sums(
            &step_sums,
            total.contact_force.value(),
            total.disk_active,
            total.wall_active,
            total.breaks,
        );
        if kinetic_runaway(&self.ledger, &entry, &step_sums, &self.params) {
            return Err(SceneError::Diverged {
                step: self.step,
                particle: self.most_kinetic()?,
                quantity: "kinetic energy",
                value: step_sums.kinetic_half,
            });
        }
        let half = 0.5 * self.params.skin;
        let wall = self.wall_travel.iter().fold(0.0, |m: Real, &d| m.max(d));
        let d2 = total.max_d2;
        self.rebuild_pending = d2.is_nan() || d2 > half * half || wall.is_nan() || wall > half;
        self.step += 1;
        self.time += dt;
        Ok(())
    }

    /// Sends each neighbour the states of the ghosts it holds of this rank and writes theirs
    /// into this rank's ghosts.
    fn exchange_ghost_states(&mut self) -> Result<(), SceneError> {
        if self.neighbours.is_empty() {
            return Ok(());
        }
        let send: Vec<Vec<u8>> = self
            .send_lists
            .iter()
            .map(|list| {
                let mut b = Vec::with_capacity(list.len() * GHOST_STATE_BYTES);
                for &i in list {
                    pack_ghost_state(&self.local, i as usize, &mut b);
                }
                b
            })
            .collect();
        let got = self.comm.exchange(&self.neighbours, send)?;
        for (k, bytes) in got.iter().enumerate() {
            let range = self.ghost_ranges[k].clone();
            if bytes.len() != range.len() * GHOST_STATE_BYTES {
                return Err(SceneError::Communication {
                    rank: self.rank,
                    message: format!(
                        "rank {} sent {} bytes of ghost states, {} expected",
                        self.neighbours[k],
                        bytes.len(),
                        range.len() * GHOST_STATE_BYTES
                    ),
                });
            }
            for (i, b) in range.zip(bytes.chunks_exact(GHOST_STATE_BYTES)) {
                unpack_ghost_state(b, &mut self.local, i);
            }
        }
        Ok(())
    }

    /// Advances the owned particles, one at a time, into exact sums (a constrained one under
    /// its DOFs, keeping its reaction); notes the lowest diverged particle and the largest
    /// displacement since the last rebuild.
    fn integrate(&mut self, dt: Real, g: Option<Vec2>, terms: &mut StepTerms) {
        let n = self.n_own;
        let integrator = &self.integrator;
        let constraints: &Constraints = &self.constraints;
        let constrained = !constraints.is_empty();
        let gid = &self.gid;
        let p = &mut self.local;
        let chunk = |c: ParticleChunk<'_>| -> Integrated {
            let mut t = StepTerms::default();
            let mut first_bad = None;
            let mut reactions = Vec::new();
            for k in 0..c.position.len() {
                let mut one = ParticleChunk {
                    offset: 0,
                    position: &mut c.position[k..=k],
                    velocity: &mut c.velocity[k..=k],
                    rotation: &mut c.rotation[k..=k],
                    spin: &mut c.spin[k..=k],
                    force: &c.force[k..=k],
                    torque: &c.torque[k..=k],
                    mass: &c.mass[k..=k],
                    inertia: &c.inertia[k..=k],
                    radius: &c.radius[k..=k],
                };
                let id = gid[c.offset + k];
                let dofs = if constrained {
                    constraints.get(ParticleId(id))
                } else {
                    Default::default()
                };
                let s: PartialSums = if dofs.any() {
                    let (s, r) = integrator.step_constrained_one(&mut one, 0, dofs, dt, g);
                    reactions.push((id, r));
                    s
                } else {
                    integrator.step_free_chunk(&mut one, &[], dt, g)
                };
                let x = &s.sums;
                t.kinetic_sync.add(x.kinetic_sync);
                t.kinetic_half.add(x.kinetic_half);
                t.damping_q.add(x.damping.q);
                t.damping_p.add(x.damping.p);
                t.body_q.add(x.body.q);
                t.body_p.add(x.body.p);
                t.reaction_q.add(x.reaction.q);
                t.reaction_p.add(x.reaction.p);
                t.unbalanced.add(x.unbalanced);
                t.free += x.free as u64;
                if s.diverged && first_bad.is_none() {
                    first_bad = Some(c.offset + k);
                }
            }
            (t, first_bad, reactions)
        };
        let merge = |(mut a, fa, mut ra): Integrated, (b, fb, mut rb): Integrated| {
            a.merge(&b);
            let f = match (fa, fb) {
                (Some(x), Some(y)) => Some(x.min(y)),
                (x, y) => x.or(y),
            };
            ra.append(&mut rb);
            (a, f, ra)
        };
        let chunks = ParticleChunk::prefix(p, n).into_chunks(INTEGRATION_CHUNK);
        let (t, first_bad, mut reactions) = match self.pool.as_deref() {
            Some(pool) => pool.install(|| {
                chunks
                    .par_bridge()
                    .map(chunk)
                    .reduce(|| (StepTerms::default(), None, Vec::new()), merge)
            }),
            None => chunks
                .map(chunk)
                .fold((StepTerms::default(), None, Vec::new()), merge),
        };
        terms.merge(&t);
        // chunks may finish in any order: the reactions are kept by global id
        reactions.sort_unstable_by_key(|r| r.0);
        self.reactions = reactions;
        terms.max_d2 = max_displacement2(
            self.pool.as_deref(),
            &self.local.position[..n],
            &self.reference,
        );
        // owned particles are in increasing global id: the lowest local index is the lowest id
        if let Some(i) = first_bad {
            terms.diverged = Some(self.divergence_of(i, dt));
        }
    }

    /// The integrator's report on owned particle `i`, which diverged: (global id, code, value).
    fn divergence_of(&self, i: usize, dt: Real) -> (u32, u8, Real) {
        let mut one = mesodem_core::Particles::new(self.local.thickness);
        super::wire::ParticleRecord::of(&self.local, i, self.gid[i]).push_to(&mut one);
        let flagged = PartialSums {
            diverged: true,
            ..PartialSums::default()
        };
        match self.integrator.finish(&one, dt, flagged) {
            Err(IntegratorError::Diverged {
                quantity, value, ..
            }) => {
                let code = QUANTITIES
                    .iter()
                    .position(|&q| q == quantity)
                    .unwrap_or(QUANTITIES.len() - 1);
                (self.gid[i], code as u8, value)
            }
            _ => (self.gid[i], (QUANTITIES.len() - 1) as u8, Real::NAN),
        }
    }

    /// Merges every rank's terms (the step's one all-gather).
    fn reduce(&mut self, terms: &StepTerms) -> Result<StepTerms, SceneError> {
        let all = self.comm.all_gather(&terms.to_bytes())?;
        let mut total = StepTerms::default();
        for bytes in &all {
            let t = StepTerms::from_bytes(bytes).ok_or_else(|| SceneError::Communication {
                rank: self.rank,
                message: format!("cannot read a step's sums ({} bytes)", bytes.len()),
            })?;
            total.merge(&t);
        }
        Ok(total)
    }

    /// The particle with the most kinetic energy, the lowest id among equals (collective).
    fn most_kinetic(&mut self) -> Result<ParticleId, SceneError> {
        let p = &self.local;
        let mut best = (u32::MAX, -1.0);
        for i in 0..self.n_own {
            let e = 0.5
                * (p.mass[i] * p.velocity[i].length_squared()
                    + p.inertia[i] * p.spin[i] * p.spin[i]);
            if e > best.1 {
                best = (self.gid[i], e);
            }
        }
        let mut mine = best.0.to_le_bytes().to_vec();
        mine.extend_from_slice(&Real::to_le_bytes(best.1));
        let mut top = (0u32, -1.0);
        for b in self.comm.all_gather(&mine)? {
            let id = b
                .get(..4)
                .and_then(|s| s.try_into().ok())
                .map(u32::from_le_bytes);
            let e = b
                .get(4..12)
                .and_then(|s| s.try_into().ok())
                .map(Real::from_le_bytes);
            if let (Some(id), Some(e)) = (id, e)
                && (e > top.1 || (e.to_bits() == top.1.to_bits() && id < top.0))
            {
                top = (id, e);
            }
        }
        Ok(ParticleId(top.0))
    }
}
