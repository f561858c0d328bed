//! One step of a scene: neighbours, contact forces (parallel), per-particle sums (parallel,
//! fixed order), walls, loading, integration, ledger and divergence guard.

use mesodem_contact::{BreakMode, ContactKinematics, ContactLaw, StrengthWitness};
use mesodem_core::{ParticleId, Real, Vec2, WallId};
use mesodem_integrator::{
    Constraints, EnergyLedger, INTEGRATOR_CHUNK, IntegratorError, PartialSums, ParticleChunk,
    StepEnergy, StepSums, WorkSums,
};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::Scene;
use crate::contact_store::{ContactSlot, ContactStore, PairFlag, reindex};
use crate::force_pass::{
    self, CONTACT_CHUNK, ContactSums, DenseSlot, Outcome, SlotRows, advance_contact, beyond_reach,
    disk, wall_kinematics,
};
use crate::walls::moment_about;
use crate::{BodyForce, Loading, SceneError, SceneParams, Walls};

/// Figures of the last step.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct StepStats {
    /// Balanced ratio r = ⟨|F_unbal|⟩ over particles without constrained DOFs / ⟨|F_c|⟩ over
    /// active contacts (disk–disk and disk–wall); 0 when both are 0, ∞ when only the first is
    /// (the criterion of Yang et al. 2026, §4.3.2; `docs/theory.md §"Balanced state"`).
    pub ratio: Real,
    /// Mean unbalanced force (N).
    pub mean_unbalanced: Real,
    /// Mean contact-force magnitude (N).
    pub mean_contact_force: Real,
    /// Active disk–disk contacts.
    pub contacts: u64,
    /// Active disk–wall contacts.
    pub wall_contacts: u64,
    /// Elements broken during the step.
    pub breaks: u64,
    /// Half-step kinetic energy ½Σ m|v|² + Iω² (J).
    pub kinetic_energy: Real,
}

impl StepStats {
    /// The stats of a step from its integration sums, the sum of its active contacts' force
    /// magnitudes and its contact counts (the plain and the decomposed step alike).
    pub(crate) fn from_sums(
        step_sums: &StepSums,
        contact_force: Real,
        contacts: u64,
        wall_contacts: u64,
        breaks: u64,
    ) -> Self {
        let active = contacts + wall_contacts;
        let mean_unbalanced = step_sums.mean_unbalanced();
        let mean_contact_force = if active > 0 {
            contact_force / active as Real
        } else {
            0.0
        };
        let ratio = if mean_contact_force > 0.0 {
            mean_unbalanced / mean_contact_force
        } else if mean_unbalanced > 0.0 {
            Real::INFINITY
        } else {
            0.0
        };
        Self {
            ratio,
            mean_unbalanced,
            mean_contact_force,
            contacts,
            wall_contacts,
            breaks,
            kinetic_energy: step_sums.kinetic_half,
        }
    }
}

/// Whether the step's half-step kinetic energy exceeds [`SceneParams::kinetic_runaway`] times
/// the energy put in so far, including this step's pending half-step terms (a start from rest
/// under gravity gains ½m(gΔt)² before the trapezoidal work has counted anything); never when
/// nothing was put in.
pub(crate) fn kinetic_runaway(
    ledger: &EnergyLedger,
    entry: &StepEnergy,
    step_sums: &StepSums,
    params: &SceneParams,
) -> bool {
    let input = ledger.reference().abs()
        + ledger.boundary_work().abs()
        + ledger.body_work().abs()
        + entry.boundary.q.abs()
        + entry.boundary.p.abs()
        + entry.body.q.abs()
        + entry.body.p.abs();
    input > 0.0 && step_sums.kinetic_half > params.kinetic_runaway * input
}

/// One broken flat-joint element (or bond) during a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Crack {
    /// Step at which it broke.
    pub step: u64,
    /// The two particles.
    pub particles: (ParticleId, ParticleId),
    /// Contact point (m).
    pub point: Vec2,
    /// Element index.
    pub element: usize,
    /// Tension or shear.
    pub mode: BreakMode,
}

impl<L: ContactLaw, W: Walls, G: BodyForce, D: Loading> Scene<L, W, G, D> {
    /// One step: neighbours, contact forces (parallel), per-particle sums (parallel, fixed
    /// order), walls, loading, integration, walls advance, ledger, guard.
    pub fn step(&mut self) -> Result<(), SceneError> {
        match self.pool.clone() {
            // one hand-off to the pool per step: the parallel passes inside run on its
            // workers directly instead of waking them four times (the chunks, hence the
            // results, are the same)
            Some(pool) => pool.install(|| self.step_in_order()),
            None => self.step_in_order(),
        }
    }

    /// The body of [`Scene::step`].
    fn step_in_order(&mut self) -> Result<(), SceneError> {
        self.sync_particles();
        self.invalidate_view();
        let n = self.particles.len();
        if let Some((id, _, _)) = self.constraints.iter().last()
            && id.index() >= n
        {
            return Err(SceneError::UnknownParticle {
                particle: id,
                count: n,
            });
        }
        self.refresh_neighbours(0.0);
        let dt = self.dt;
        let range = self.params.contact_range;
        let pool = self.pool.as_deref();
        let mut sums = force_pass::contact_pass(
            pool,
            &self.law,
            &self.particles,
            dt,
            range,
            &mut self.contacts,
            &mut self.chunk_sums,
            self.witness.as_mut(),
        );
        let disk_contacts = sums.active;
        let disk_breaks = sums.breaks;
        {
            let p = &mut self.particles;
            force_pass::sum_pass(
                pool,
                SlotRows::of(&self.contacts),
                &mut p.force,
                &mut p.torque,
            );
        }
        let mut boundary = WorkSums::ZERO;
        if W::PRESENT {
            boundary += self.wall_pass(&mut sums);
        }
        if disk_breaks > 0 {
            self.log_cracks();
        }
        if D::PRESENT {
            self.applied.loads.clear();
            self.loading
                .apply(self.time, &mut self.constraints, &mut self.applied);
            self.applied_before.clear();
            let p = &mut self.particles;
            for l in &self.applied.loads {
                if l.particle.index() >= n {
                    return Err(SceneError::UnknownParticle {
                        particle: l.particle,
                        count: n,
                    });
                }
                let i = self.order.internal(l.particle.index()) as usize;
                p.force[i] += l.force;
                p.torque[i] += l.torque;
                self.applied_before.push((p.velocity[i], p.spin[i]));
            }
        }
        let g = if G::PRESENT {
            Some(self.gravity.acceleration())
        } else {
            None
        };
        let step_sums = self.integrate(dt, g).map_err(|e| match e {
            IntegratorError::Diverged {
                particle,
                quantity,
                value,
            } => SceneError::Diverged {
                step: self.step,
                particle: ParticleId(self.order.caller(particle.index())),
                quantity,
                value,
            },
            other => SceneError::from(other),
        })?;
        if D::PRESENT {
            let p = &self.particles;
            for (l, &(v0, w0)) in self.applied.loads.iter().zip(&self.applied_before) {
                let i = self.order.internal(l.particle.index()) as usize;
                boundary += WorkSums::of(l.force.x, v0.x, p.velocity[i].x, dt);
                boundary += WorkSums::of(l.force.y, v0.y, p.velocity[i].y, dt);
                boundary += WorkSums::of(l.torque, w0, p.spin[i], dt);
            }
        }
        if W::PRESENT {
            for w in self.walls.ids() {
                let v = self.walls.velocity(w);
                self.wall_travel[w.index()] += v.length() * dt;
                self.wall_prev_velocity[w.index()] = v;
            }
            self.walls.advance(dt);
        }
        let entry = step_sums.energy(sums.stored, sums.friction, sums.breakage, boundary);
        self.ledger.record(&entry);
        self.stats = StepStats::from_sums(
            &step_sums,
            sums.force,
            disk_contacts,
            sums.active - disk_contacts,
            sums.breaks,
        );
        if kinetic_runaway(&self.ledger, &entry, &step_sums, &self.params) {
            return Err(SceneError::Diverged {
                step: self.step,
                particle: self.most_kinetic(),
                quantity: "kinetic energy",
                value: step_sums.kinetic_half,
            });
        }
        self.step += 1;
        self.time += dt;
        Ok(())
    }

    /// Integration: [`Integrator::step`](mesodem_integrator::Integrator::step) on one thread;
    /// with a pool the same chunks (the integrator's one chunk iterator,
    /// [`ParticleChunk::chunks`]) run in parallel, each into its own slot, and are folded in
    /// index order, so the sums are bitwise equal.
    /// Constraints are handed over in internal ids when the order is not the identity, and
    /// their reactions copied back.
    fn integrate(&mut self, dt: Real, g: Option<Vec2>) -> Result<StepSums, IntegratorError> {
        if self.order.is_identity() {
            let mut c = std::mem::take(&mut self.constraints);
            let r = self.integrate_with(&mut c, dt, g);
            self.constraints = c;
            return r;
        }
        let mut work = std::mem::take(&mut self.work_constraints);
        self.constraints
            .remap_into(self.order.ranks(), &mut self.remap_scratch, &mut work);
        let r = self.integrate_with(&mut work, dt, g);
        self.constraints
            .copy_reactions_from(&work, self.order.ranks());
        self.work_constraints = work;
        r
    }

    fn integrate_with(
        &mut self,
        constraints: &mut Constraints,
        dt: Real,
        g: Option<Vec2>,
    ) -> Result<StepSums, IntegratorError> {
        let Some(pool) = self.pool.as_deref() else {
            return self
                .integrator
                .step(&mut self.particles, dt, g, constraints);
        };
        self.integrator.check(&self.particles, dt, constraints)?;
        self.integrator_sums.clear();
        self.integrator_sums.resize(
            self.particles.len().div_ceil(INTEGRATOR_CHUNK),
            PartialSums::default(),
        );
        let ids = constraints.ids();
        let integrator = &self.integrator;
        let chunks = ParticleChunk::chunks(&mut self.particles);
        let out = &mut self.integrator_sums;
        // each chunk's sums land in its own slot, whichever worker ran it
        pool.install(|| {
            chunks
                .zip(out.iter_mut())
                .par_bridge()
                .for_each(|(mut chunk, out)| {
                    *out = integrator.step_free_chunk(&mut chunk, ids, dt, g);
                });
        });
        let mut total = PartialSums::default();
        for s in &self.integrator_sums {
            total.add(s);
        }
        total.add(
            &self
                .integrator
                .step_constrained(&mut self.particles, constraints, dt, g),
        );
        self.integrator.finish(&self.particles, dt, total)
    }

    /// Disk–wall contacts, in store order on the calling thread; returns the walls' work terms.
    fn wall_pass(&mut self, sums: &mut ContactSums) -> WorkSums {
        let dt = self.dt;
        let range = self.params.contact_range;
        self.wall_reaction.fill((Vec2::ZERO, 0.0));
        let law = self.walls.law();
        let p = &mut self.particles;
        let ContactStore {
            local,
            states,
            slots,
            flags,
            index,
            ..
        } = &mut self.wall_contacts;
        let chunks = local
            .chunks(CONTACT_CHUNK)
            .zip(states.iter_mut())
            .zip(slots.chunks_mut(CONTACT_CHUNK))
            .zip(flags.chunks_mut(CONTACT_CHUNK))
            .zip(index.chunks_mut(CONTACT_CHUNK));
        for ((((local, states), slots), flags), index) in chunks {
            // the chunk's states are those of its ACTIVE pairs, in order: `d` walks them
            let mut d = 0;
            let mut changed = false;
            for ((&(w, i), slot), flag) in local.iter().zip(slots.iter_mut()).zip(flags.iter_mut())
            {
                let (w, i) = (WallId(w), i as usize);
                let x = self.walls.closest_point(w, p.position[i]);
                let active = *flag == PairFlag::ACTIVE;
                if !active && beyond_reach(p, i, x, range) {
                    *slot = ContactSlot::default();
                    *flag = PairFlag::CLEAN;
                    continue;
                }
                let kin = wall_kinematics(&self.walls, p, w, i, x, dt);
                let dense = DenseSlot {
                    states: &mut *states,
                    at: d,
                    active,
                };
                let unused = &mut StrengthWitness::default();
                match advance_contact::<_, false>(
                    law,
                    &kin,
                    || kin,
                    dense,
                    slot,
                    range,
                    sums,
                    unused,
                ) {
                    Outcome::Kept => {
                        changed |= !active;
                        *flag = PairFlag::ACTIVE;
                        d += 1;
                    }
                    Outcome::Deleted => {
                        changed = true;
                        *flag = PairFlag::DIRTY;
                    }
                    Outcome::Skipped => {
                        *flag = PairFlag::CLEAN;
                        continue;
                    }
                }
                p.force[i] -= slot.force;
                p.torque[i] += slot.torque1;
                let r = &mut self.wall_reaction[w.index()];
                r.0 += slot.force;
                // couple on the wall = torque2 − branch2 × F, moment about the reference point
                let couple = slot.torque2 - mesodem_core::cross(kin.branch2, slot.force);
                r.1 += moment_about(self.walls.reference_point(w), kin.point, slot.force, couple);
            }
            if changed {
                reindex(flags, index);
            }
        }
        let mut work = WorkSums::ZERO;
        for k in 0..self.walls.count() {
            let w = WallId(k as u32);
            let (f, m) = self.wall_reaction[k];
            self.walls.set_reaction(w, f, m);
            // the wall pushes the particles with −f while moving at v(t−½Δt), then v(t+½Δt)
            let (v0, v1) = (self.wall_prev_velocity[k], self.walls.velocity(w));
            work += WorkSums::of(-f.x, v0.x, v1.x, dt);
            work += WorkSums::of(-f.y, v0.y, v1.y, dt);
        }
        work
    }

    fn log_cracks(&mut self) {
        let p = &self.particles;
        let c = &self.contacts;
        for ((&(i, j), &(a, b)), slot) in c.pairs.iter().zip(&c.local).zip(&c.slots) {
            if slot.events.is_empty() {
                continue;
            }
            let kin = ContactKinematics::disk_disk(
                &disk(p, a as usize),
                &disk(p, b as usize),
                p.thickness,
                self.dt,
            );
            for (element, mode) in slot.events.iter() {
                self.cracks.push(Crack {
                    step: self.step,
                    particles: (ParticleId(i), ParticleId(j)),
                    point: kin.point,
                    element,
                    mode,
                });
            }
        }
    }

    fn most_kinetic(&self) -> ParticleId {
        let p = &self.particles;
        let mut best = (0usize, -1.0);
        for i in 0..p.len() {
            let e = 0.5
                * (p.mass[i] * p.velocity[i].length_squared()
                    + p.inertia[i] * p.spin[i] * p.spin[i]);
            if e > best.1 {
                best = (i, e);
            }
        }
        ParticleId(self.order.caller(best.0))
    }
}
