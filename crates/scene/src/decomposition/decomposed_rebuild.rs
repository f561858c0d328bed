//! The neighbour rebuild of a decomposed scene: migration, ghost lists, candidate pairs
//! (docs/scale-out.md, "Migration", "Ghost layers and their width").
//!
//! It runs when the step's reduction found a particle (or wall) that moved more than skin/2
//! since the last rebuild, the plain scene's rule, so every rank rebuilds at the same step.
//! The ghosts' states have just been exchanged, so every rank sees the current centres.
//!
//! 1. **Migration.** Each owned particle whose centre left its slab or cell goes to the
//!    neighbour, face or corner, that now holds it ([`super::Cells::owner`]), with every
//!    disk–disk contact holding a state it is a member of and its disk–wall contacts. A rank
//!    keeps the pairs with at least one owned member; a pair it already holds (the replica of
//!    an interface contact) keeps its own, equal, state.
//! 2. **Face radii.** Each rank sends each neighbour the face radius of its owned particles
//!    ([`GhostRule::face_radius`]), each particle's distance to that neighbour's domain
//!    being [`super::Cells::distance`]: perpendicular to a face neighbour's, Euclidean to the
//!    corner of a corner neighbour's (|x − face| for slabs).
//! 3. **Ghosts.** Each rank sends each neighbour its owned particles within the per-particle
//!    width of that neighbour's domain ([`GhostRule::sends`], the same distance), plus every
//!    owned member of a stateful pair whose other member that neighbour owns (a stretched
//!    bond whatever its length). The owners of the other members come from their centres:
//!    this rank's own view for the particles on it before the rebuild, the sender's view
//!    (sent with the pair) for those a migrant's pair names.
//! 4. **Candidates.** The neighbour grid over owned particles and ghosts; the pairs with an
//!    owned member, keyed by global ids, merged with the stateful pairs; wall candidates of
//!    the owned particles; the rows of the sum pass.

use mesodem_contact::ContactLaw;
use mesodem_core::{Particles, Real};

use super::RankComm;
use super::decomposed_scene::{DecomposedScene, RankLaw, RankWalls};
use super::ghost_layer::GhostRule;
use super::rank_contacts::{ABSENT, WallPair};
use super::wire::{Migrants, ParticleRecord, decode, encode};
use crate::{BodyForce, ContactSlot, Loading, SceneError};

impl<L: RankLaw, W: RankWalls, G: BodyForce + Clone, C: RankComm, D: Loading + Clone>
    DecomposedScene<L, W, G, C, D>
{
    /// `Ok` when every received global id names a particle of the specimen.
    fn check_ids(&self, ids: impl Iterator<Item = u32>) -> Result<(), SceneError> {
        for g in ids {
            if g as usize >= self.global_count {
                return Err(SceneError::Communication {
                    rank: self.rank,
                    message: format!(
                        "received particle {g}, but the specimen has {}",
                        self.global_count
                    ),
                });
            }
        }
        Ok(())
    }

    /// The neighbour index of rank `r`, if it is a neighbour (face or corner).
    fn neighbour_index(&self, r: usize) -> Option<usize> {
        self.neighbours.iter().position(|&q| q == r)
    }

    /// The rebuild of the module doc (collective).
    pub(super) fn rebuild(&mut self) -> Result<(), SceneError> {
        let me = self.rank;
        // owners of the particles on this rank now, from their centres; the others' that
        // stateful pairs refer to, collected as they become known
        let mut foreign = std::mem::take(&mut self.initial_foreign);
        let dest: Vec<usize> = self
            .local
            .position
            .iter()
            .map(|&x| self.cells.owner(x))
            .collect();
        for (i, &d) in dest.iter().enumerate() {
            if d != me {
                foreign.push((self.gid[i], d as u32));
            }
        }
        let received = self.migrate(&dest, &mut foreign)?;
        foreign.sort_unstable();
        foreign.dedup_by_key(|f| f.0);
        let their_face = self.exchange_face_radii()?;
        let lists = self.ghost_lists(&their_face, &foreign)?;
        self.receive_ghosts(lists)?;
        self.find_candidates()?;
        self.reference.clear();
        self.reference
            .extend_from_slice(&self.local.position[..self.n_own]);
        self.wall_travel.fill(0.0);
        self.rebuilds += 1;
        self.arrivals += received;
        self.rebuild_pending = false;
        Ok(())
    }

    /// Step 1: sends the leaving particles and their contacts, takes in the arriving ones;
    /// afterwards the local particles are the new owned set only. Returns the arrivals.
    fn migrate(
        &mut self,
        dest: &[usize],
        foreign: &mut Vec<(u32, u32)>,
    ) -> Result<u64, SceneError> {
        let me = self.rank;
        let n_own = self.n_own;
        let mut out: Vec<Migrants<L::State, <W::Law as ContactLaw>::State>> = self
            .neighbours
            .iter()
            .map(|_| Migrants {
                particles: Vec::new(),
                contacts: Vec::new(),
                owners: Vec::new(),
                wall_contacts: Vec::new(),
            })
            .collect();
        // the neighbour each owned particle leaves for
        let mut leaves: Vec<Option<usize>> = vec![None; n_own];
        for i in 0..n_own {
            if dest[i] == me {
                continue;
            }
            let Some(k) = self.neighbour_index(dest[i]) else {
                return Err(SceneError::MigrationTooFar {
                    particle: self.gid[i],
                    from: me,
                    to: dest[i],
                });
            };
            leaves[i] = Some(k);
            out[k]
                .particles
                .push(ParticleRecord::of(&self.local, i, self.gid[i]));
        }
        let leaving = |l: u32| leaves.get(l as usize).copied().flatten();
        let disk = &self.contacts.disk;
        for (k, gid, state) in disk.stateful() {
            let (la, lb) = disk.local[k];
            let (a, b) = (leaving(la), leaving(lb));
            for to in [a, b.filter(|&to| Some(to) != a)].into_iter().flatten() {
                out[to].contacts.push((gid.0, gid.1, state.clone()));
                // the members' new owners, from their centres on this rank
                for (g, l) in [(gid.0, la), (gid.1, lb)] {
                    if let Some(&o) = dest.get(l as usize) {
                        out[to].owners.push((g, o as u32));
                    }
                }
            }
        }
        for pair in &self.contacts.wall {
            if let (Some(k), Some(state)) = (leaving(pair.local), &pair.state) {
                out[k]
                    .wall_contacts
                    .push((pair.gid, pair.wall, state.clone()));
            }
        }
        let send = out
            .iter()
            .map(|m| encode(me, m))
            .collect::<Result<Vec<_>, _>>()?;
        let got = self.comm.exchange(&self.neighbours, send)?;
        let mut arrived: Vec<Migrants<L::State, <W::Law as ContactLaw>::State>> = got
            .iter()
            .map(|b| decode(me, b))
            .collect::<Result<_, _>>()?;
        for m in &arrived {
            let ids = m.particles.iter().map(|r| r.gid);
            let pairs = m.contacts.iter().flat_map(|c| [c.0, c.1]);
            self.check_ids(ids.chain(pairs).chain(m.wall_contacts.iter().map(|c| c.0)))?;
        }
        // the new owned set, in increasing global id
        let mut records: Vec<ParticleRecord> = (0..n_own)
            .filter(|&i| leaves[i].is_none())
            .map(|i| ParticleRecord::of(&self.local, i, self.gid[i]))
            .collect();
        let mut count = 0;
        for m in &mut arrived {
            count += m.particles.len() as u64;
            records.append(&mut m.particles);
        }
        records.sort_by_key(|r| r.gid);
        for &g in &self.gid {
            self.local_of[g as usize] = ABSENT;
        }
        let mut local = Particles::new(self.local.thickness);
        self.gid.clear();
        for (k, r) in records.iter().enumerate() {
            r.push_to(&mut local);
            self.gid.push(r.gid);
            self.local_of[r.gid as usize] = k as u32;
        }
        self.local = local;
        self.n_own = records.len();
        self.home.clear();
        self.home.resize(self.n_own, me as u32);
        // contacts: keep those with an owned member, add the arrivals' (replicas win)
        let owned = |g: u32| self.local_of[g as usize] != ABSENT;
        self.contacts
            .disk
            .retain_stateful(|g| owned(g.0) || owned(g.1));
        self.contacts
            .wall
            .retain(|p| p.state.is_some() && owned(p.gid));
        let mut disk_in = Vec::new();
        let mut wall_in = Vec::new();
        for (k, mut m) in arrived.into_iter().enumerate() {
            let sender = self.neighbours[k] as u32;
            m.owners.sort_unstable();
            let owner_of = |g: u32| match m.owners.binary_search_by_key(&g, |o| o.0) {
                Ok(i) => m.owners[i].1,
                // a member the sender could not place stays with the sender
                Err(_) => sender,
            };
            for (a, b, state) in m.contacts {
                for g in [a, b] {
                    if !owned(g) {
                        foreign.push((g, owner_of(g)));
                    }
                }
                disk_in.push(((a, b), state));
            }
            for (g, wall, state) in m.wall_contacts {
                wall_in.push(WallPair {
                    gid: g,
                    wall,
                    local: ABSENT,
                    state: Some(state),
                    slot: ContactSlot::default(),
                });
            }
        }
        self.contacts.disk.insert_missing(disk_in);
        if !wall_in.is_empty() {
            let wall = &mut self.contacts.wall;
            wall.append(&mut wall_in);
            wall.sort_by_key(|p| (p.gid, p.wall));
            wall.dedup_by_key(|p| (p.gid, p.wall));
        }
        Ok(count)
    }

    /// The distance from owned particle `i`'s centre to the domain of the `k`-th neighbour
    /// ([`super::Cells::distance`]).
    fn distance(&self, k: usize, i: usize) -> Real {
        self.cells
            .distance(self.neighbours[k], self.local.position[i])
    }

    /// Step 2: this rank's face radius for each neighbour, sent; theirs, returned.
    fn exchange_face_radii(&mut self) -> Result<Vec<Real>, SceneError> {
        let rule: GhostRule = self.rule;
        let p = &self.local;
        let send: Vec<Vec<u8>> = (0..self.neighbours.len())
            .map(|k| {
                let near = (0..self.n_own).map(|i| (self.distance(k, i), p.radius[i]));
                rule.face_radius(near).to_le_bytes().to_vec()
            })
            .collect();
        let got = self.comm.exchange(&self.neighbours, send)?;
        got.iter()
            .map(|b| {
                b.as_slice()
                    .try_into()
                    .map(Real::from_le_bytes)
                    .map_err(|_| SceneError::Communication {
                        rank: self.rank,
                        message: format!("a face radius of {} bytes", b.len()),
                    })
            })
            .collect()
    }

    /// Step 3, the lists: per neighbour, the owned particles (local indices, increasing) it
    /// gets as ghosts.
    fn ghost_lists(
        &self,
        their_face: &[Real],
        foreign: &[(u32, u32)],
    ) -> Result<Vec<Vec<u32>>, SceneError> {
        let p = &self.local;
        let mut lists: Vec<Vec<u32>> = (0..self.neighbours.len())
            .map(|k| {
                (0..self.n_own as u32)
                    .filter(|&i| {
                        let i = i as usize;
                        self.rule
                            .sends(self.distance(k, i), p.radius[i], their_face[k])
                    })
                    .collect()
            })
            .collect();
        let owner_of = |g: u32| {
            foreign
                .binary_search_by_key(&g, |f| f.0)
                .ok()
                .map(|k| foreign[k].1 as usize)
        };
        for &(g1, g2) in &self.contacts.disk.gid {
            let (a, b) = (self.local_of[g1 as usize], self.local_of[g2 as usize]);
            let (mine, other) = match (a != ABSENT, b != ABSENT) {
                (true, false) => (a, g2),
                (false, true) => (b, g1),
                _ => continue,
            };
            let missing = SceneError::GhostMissing {
                rank: self.rank,
                particle: self.gid[mine as usize],
                partner: other,
            };
            let k = owner_of(other)
                .and_then(|r| self.neighbour_index(r))
                .ok_or(missing)?;
            lists[k].push(mine);
        }
        for l in &mut lists {
            l.sort_unstable();
            l.dedup();
        }
        Ok(lists)
    }

    /// Step 3, the exchange: sends each neighbour its ghosts whole and appends theirs.
    fn receive_ghosts(&mut self, lists: Vec<Vec<u32>>) -> Result<(), SceneError> {
        let me = self.rank;
        let send = lists
            .iter()
            .map(|l| {
                let records: Vec<ParticleRecord> = l
                    .iter()
                    .map(|&i| ParticleRecord::of(&self.local, i as usize, self.gid[i as usize]))
                    .collect();
                encode(me, &records)
            })
            .collect::<Result<Vec<_>, _>>()?;
        let got = self.comm.exchange(&self.neighbours, send)?;
        self.ghost_ranges.clear();
        for (k, bytes) in got.iter().enumerate() {
            let records: Vec<ParticleRecord> = decode(me, bytes)?;
            self.check_ids(records.iter().map(|r| r.gid))?;
            let start = self.local.len();
            for r in &records {
                r.push_to(&mut self.local);
                self.local_of[r.gid as usize] = self.gid.len() as u32;
                self.gid.push(r.gid);
                self.home.push(self.neighbours[k] as u32);
            }
            self.ghost_ranges.push(start..self.local.len());
        }
        self.send_lists = lists;
        Ok(())
    }

    /// Step 4: candidate pairs, their local indices and the rows of the sum pass.
    fn find_candidates(&mut self) -> Result<(), SceneError> {
        let n_own = self.n_own as u32;
        let margin = self.rule.margin;
        let p = &self.local;
        self.grid
            .pairs(&p.position, &p.radius, margin, &mut self.candidates);
        let gid = &self.gid;
        let mut keys: Vec<(u32, u32)> = self
            .candidates
            .iter()
            .filter(|&&(i, j)| i < n_own || j < n_own)
            .map(|&(i, j)| {
                let (a, b) = (gid[i as usize], gid[j as usize]);
                (a.min(b), a.max(b))
            })
            .collect();
        keys.sort_unstable();
        self.contacts.merge_candidates(&keys);
        if let Some((a, b)) = self.contacts.localize(&self.local_of) {
            let (particle, partner) = if self.local_of[a as usize] == ABSENT {
                (b, a)
            } else {
                (a, b)
            };
            return Err(SceneError::GhostMissing {
                rank: self.rank,
                particle,
                partner,
            });
        }
        self.contacts.rebuild_rows(self.n_own);
        if W::PRESENT {
            let mut walls: Vec<(u32, u32)> = Vec::new();
            for i in 0..self.n_own {
                for w in self.walls.ids() {
                    let x = self.walls.closest_point(w, p.position[i]);
                    let reach = p.radius[i] + margin;
                    if (x - p.position[i]).length_squared() <= reach * reach {
                        walls.push((self.gid[i], w.0));
                    }
                }
            }
            self.contacts.merge_wall_candidates(&walls);
            self.contacts.localize(&self.local_of);
        }
        Ok(())
    }
}
