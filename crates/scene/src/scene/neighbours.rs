//! Contact detection: the Verlet candidate lists (rebuilt when a particle or wall has moved
//! more than half the skin), and edits of the contacts within a gap (bond installation).

use mesodem_contact::{ContactKinematics, ContactLaw, InstallBond};
use mesodem_core::Real;
use mesodem_core::checks::non_negative;

use super::Scene;
use crate::force_pass::{self, disk};
use crate::particle_order::MIN_PARTICLES;
use crate::{BodyForce, Loading, SceneError, Walls};

impl<L: ContactLaw, W: Walls, G: BodyForce, D: Loading> Scene<L, W, G, D> {
    /// Calls `f` on every disk–disk pair with gap ≤ `gap` (m), creating the candidate pairs
    /// first (so `gap` may exceed the skin). `f` may create, replace or clear the state.
    /// Returns the number of pairs visited.
    pub fn modify_contacts_within(
        &mut self,
        gap: Real,
        mut f: impl FnMut(&L, &ContactKinematics, &mut Option<L::State>),
    ) -> Result<usize, SceneError> {
        let gap = non_negative("installation gap", gap)?;
        self.sync_particles();
        self.dirty = true;
        self.refresh_neighbours(gap);
        let p = &self.particles;
        let mut count = 0;
        let mut states = self.contacts.take_states();
        for (&(i, j), st) in self.contacts.local.iter().zip(states.iter_mut()) {
            let kin = ContactKinematics::disk_disk(
                &disk(p, i as usize),
                &disk(p, j as usize),
                p.thickness,
                self.dt,
            );
            if kin.gap <= gap {
                f(&self.law, &kin, st);
                count += 1;
            }
        }
        self.contacts.put_states(&mut states);
        self.contacts.refresh_flags();
        Ok(count)
    }

    /// Installs a bonded joint on every disk–disk contact with gap ≤ `gap` (material genesis,
    /// Itasca fistPkg; Potyondy 2015; `docs/theory.md §"Flat joint: installation"`); contacts
    /// formed later get the law's `new_state` (linear).
    pub fn install_bonds_within(&mut self, gap: Real) -> Result<usize, SceneError>
    where
        L: InstallBond,
    {
        self.modify_contacts_within(gap, |law, kin, st| *st = Some(law.install(kin)))
    }

    /// Rebuilds the candidate lists when needed (or forced by `extra` > 0, the margin wanted
    /// beyond skin + range).
    pub(super) fn refresh_neighbours(&mut self, extra: Real) {
        let n = self.particles.len();
        let half = 0.5 * self.params.skin;
        let mut rebuild = self.dirty || extra > 0.0 || self.reference.len() != n;
        if !rebuild {
            let d2 = force_pass::max_displacement2(
                self.pool.as_deref(),
                &self.particles.position,
                &self.reference,
            );
            let wall = self.wall_travel.iter().fold(0.0, |m: Real, &d| m.max(d));
            rebuild = d2.is_nan() || d2 > half * half || wall.is_nan() || wall > half;
        }
        if !rebuild {
            return;
        }
        let margin = (self.params.skin + self.params.contact_range).max(extra);
        self.grid.pairs(
            &self.particles.position,
            &self.particles.radius,
            margin,
            &mut self.candidates,
        );
        if n >= MIN_PARTICLES && self.reorder_if_decayed() {
            self.grid.pairs(
                &self.particles.position,
                &self.particles.radius,
                margin,
                &mut self.candidates,
            );
        }
        let p = &self.particles;
        self.contacts.merge(&self.candidates, n, &self.order);
        if W::PRESENT {
            self.candidates.clear();
            for w in self.walls.ids() {
                for i in 0..n {
                    let x = self.walls.closest_point(w, p.position[i]);
                    let reach = p.radius[i] + margin;
                    if (x - p.position[i]).length_squared() <= reach * reach {
                        self.candidates.push((w.0, i as u32));
                    }
                }
            }
            self.wall_contacts
                .merge_without_adjacency(&self.candidates, n, &self.order);
            self.wall_travel.fill(0.0);
        }
        self.reference.clear();
        self.reference.extend_from_slice(&p.position);
        self.rebuilds += 1;
        self.dirty = false;
    }
}
