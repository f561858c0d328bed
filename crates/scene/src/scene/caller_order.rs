//! The caller's view of a scene whose particles sit in the scene's own order
//! ([`crate::particle_order`]): the particles in caller ids, edits made through them, and the
//! renewal of a decayed order at a neighbour rebuild.

use mesodem_contact::ContactLaw;
use mesodem_core::{Particles, Real};

use super::Scene;
use crate::particle_order::{DECAY, ParticleOrder};
use crate::{BodyForce, Loading, Walls};

impl<L: ContactLaw, W: Walls, G: BodyForce, D: Loading> Scene<L, W, G, D> {
    /// The particles, indexed by the caller's ids. When the scene has reordered its
    /// particles the first call after a step gathers them back into the caller's order (O(N)).
    pub fn particles(&self) -> &Particles {
        if self.order.is_identity() {
            return &self.particles;
        }
        self.view.get_or_init(|| {
            let mut spare = self
                .spare
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            let mut buf = std::mem::take(&mut *spare);
            self.order.scatter(&self.particles, &mut buf);
            buf
        })
    }

    /// Mutable particles, indexed by the caller's ids. Forces the neighbour list to be rebuilt
    /// before the next step; adding particles is allowed (constraints and loads keep their
    /// ids; new particles go to the end of the internal order).
    pub fn particles_mut(&mut self) -> &mut Particles {
        self.dirty = true;
        if self.order.is_identity() {
            return &mut self.particles;
        }
        let _ = self.particles();
        self.view_newer = true;
        self.view.get_mut().expect("the view was built above")
    }

    /// Takes over changes made through [`Scene::particles_mut`]: particles added since the
    /// last call join the order, and a newer caller view is copied into the internal store.
    pub(super) fn sync_particles(&mut self) {
        if self.view_newer {
            self.view_newer = false;
            if let Some(view) = self.view.get() {
                self.order.extend_to(view.len());
                self.order.gather(view, &mut self.particles);
            }
        } else if self.particles.len() > self.order.len() {
            // the identity order hands out the internal store itself
            self.order.extend_to(self.particles.len());
        }
    }

    /// Drops the caller view after the internal particles changed, keeping its buffers.
    pub(super) fn invalidate_view(&mut self) {
        if let Some(v) = self.view.take() {
            *self
                .spare
                .get_mut()
                .unwrap_or_else(std::sync::PoisonError::into_inner) = v;
        }
    }

    /// The caller id of each internal particle: the scene's current storage order (a
    /// permutation of the ids, the identity until the scene reorders).
    pub fn storage_order(&self) -> &[u32] {
        self.order.order()
    }

    /// At a rebuild, with the fresh candidate pairs: when the locality of the current order
    /// is worse than [`DECAY`] times the baseline, compares it with the Morton order of the
    /// positions and moves the particles to that order if it is better by more than
    /// [`DECAY`]. Returns `true` when it reordered (the candidates must be recomputed).
    pub(super) fn reorder_if_decayed(&mut self) -> bool {
        let now = ParticleOrder::locality(&self.candidates);
        if now <= DECAY * self.order.baseline {
            return false;
        }
        let p = &self.particles;
        let n = p.len();
        let mean_d = 2.0 * p.radius.iter().sum::<Real>() / n as Real;
        let moves = crate::spatial_order::morton_order(&p.position, mean_d);
        let mut new_rank = vec![0u32; n];
        for (k, &old) in moves.iter().enumerate() {
            new_rank[old] = k as u32;
        }
        let morton = ParticleOrder::locality_under(&self.candidates, &new_rank);
        if now <= DECAY * morton {
            // the current order is about as good: it becomes the reference
            self.order.baseline = now;
            return false;
        }
        // internal k ← internal moves[k]; the caller view is unchanged
        let mut caller = Particles::default();
        self.order.scatter(&self.particles, &mut caller);
        self.order.compose(&moves);
        self.order.baseline = morton;
        self.order.gather(&caller, &mut self.particles);
        self.contacts.reorder(&self.order, true);
        self.wall_contacts.reorder(&self.order, false);
        true
    }
}
