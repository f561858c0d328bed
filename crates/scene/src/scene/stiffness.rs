//! Per-particle contact stiffness and the stable time step Δt = s·min(√(m/k), √(I/k_rot))
//! (Itasca PFC "Timestep Determination"; `docs/theory.md §"Stable time step"`).

use mesodem_contact::{ContactKinematics, ContactLaw};
use mesodem_core::{Real, WallId};
use mesodem_integrator::{DofStiffness, TimeStepParams, stable_time_step};

use super::Scene;
use crate::force_pass::{disk, wall_kinematics};
use crate::{BodyForce, Loading, SceneError, Walls};

impl<L: ContactLaw, W: Walls, G: BodyForce, D: Loading> Scene<L, W, G, D> {
    /// Per-particle stiffness sums over the current (and just-detected) contacts:
    /// k = Σ max(K_n, K_s), k_rot = Σ (K_rot + K_s·|branch|²).
    /// The result is indexed by the caller's ids.
    pub fn stiffness_per_particle(&mut self) -> Vec<DofStiffness> {
        self.sync_particles();
        self.refresh_neighbours(0.0);
        let n = self.particles.len();
        let mut k = vec![DofStiffness::default(); n];
        let range = self.params.contact_range;
        let p = &self.particles;
        for (pair, &(i, j)) in self.contacts.local.iter().enumerate() {
            let st = self.contacts.state_at(pair);
            let (i, j) = (i as usize, j as usize);
            let kin = ContactKinematics::disk_disk(&disk(p, i), &disk(p, j), p.thickness, self.dt);
            let s = match st {
                Some(s) => self.law.stiffness(&kin, s),
                None if kin.gap <= range => self.law.stiffness(&kin, &self.law.new_state(&kin)),
                None => continue,
            };
            let kt = s.normal.max(s.shear);
            k[i].translational += kt;
            k[j].translational += kt;
            k[i].rotational += s.rotational + s.shear * kin.branch1.length_squared();
            k[j].rotational += s.rotational + s.shear * kin.branch2.length_squared();
        }
        if W::PRESENT {
            for (pair, &(w, i)) in self.wall_contacts.local.iter().enumerate() {
                let st = self.wall_contacts.state_at(pair);
                let i = i as usize;
                let x = self.walls.closest_point(WallId(w), p.position[i]);
                let kin = wall_kinematics(&self.walls, p, WallId(w), i, x, self.dt);
                let wl = self.walls.law();
                let s = match st {
                    Some(s) => wl.stiffness(&kin, s),
                    None if kin.gap <= range => wl.stiffness(&kin, &wl.new_state(&kin)),
                    None => continue,
                };
                k[i].translational += s.normal.max(s.shear);
                k[i].rotational += s.rotational + s.shear * kin.branch1.length_squared();
            }
        }
        if self.order.is_identity() {
            return k;
        }
        (0..n)
            .map(|id| k[self.order.internal(id) as usize])
            .collect()
    }

    /// The contact stiffness of wall `w`: the sum Σ K_n of the normal stiffnesses of its
    /// touching contacts (active, gap ≤ 0) and their number N_c, from the positions and states
    /// of the last step (changes made through [`Scene::particles_mut`] since are not seen).
    /// Σ K_n = k_n·N_c is what the PFC wall servo divides by (Itasca PFC biaxial test;
    /// Potyondy & Cundall 2004, §3.1). (0, 0) for a wall without contacts or an unknown id.
    #[must_use]
    pub fn wall_normal_stiffness(&self, w: WallId) -> (Real, usize) {
        let (mut sum, mut count) = (0.0, 0);
        if !W::PRESENT {
            return (sum, count);
        }
        let p = &self.particles;
        for (pair, &(wall, i)) in self.wall_contacts.local.iter().enumerate() {
            if wall != w.0 {
                continue;
            }
            let Some(st) = self.wall_contacts.state_at(pair) else {
                continue;
            };
            let i = i as usize;
            let x = self.walls.closest_point(w, p.position[i]);
            let kin = wall_kinematics(&self.walls, p, w, i, x, self.dt);
            if kin.gap <= 0.0 {
                sum += self.walls.law().stiffness(&kin, st).normal;
                count += 1;
            }
        }
        (sum, count)
    }

    /// Stable time step Δt = s·min(√(m/k), √(I/k_rot)) over the current contacts.
    pub fn stable_time_step(&mut self, params: &TimeStepParams) -> Result<Real, SceneError> {
        let k = self.stiffness_per_particle();
        Ok(stable_time_step(self.particles(), &k, params)?)
    }
}
