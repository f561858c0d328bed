//! The contact store: candidate pairs sorted by (i, j), each with an optional contact state
//! and one force slot, and the CSR adjacency that lets every particle sum its slots in a fixed
//! order.
//!
//! A pair is *active* while it holds a state. Pairs come from the neighbour grid (all pairs
//! within the Verlet skin); a rebuild merges the new candidates with the old store, keeping
//! every pair that still holds a state even if it has left the skin (a stretched bonded joint).
//!
//! Pairs are stored twice: in the caller's particle ids (`pairs`, what the public API shows;
//! body 1 has the smaller caller id, so a contact's orientation and state never depend on the
//! scene's internal order) and in the scene's internal indices (`local`, what the force passes
//! read). Storage order is increasing internal key (min, max) of `local` for disk–disk pairs,
//! (wall, particle) for disk–wall pairs; with the identity order both coincide with `pairs`.
//!
//! The states are stored densely: the pairs are cut into the contact pass's chunks of
//! [`CONTACT_CHUNK`] pairs, each chunk keeps the states of its active pairs in pair order, and a
//! per-pair index (`NO_STATE` when inactive) finds a pair's state. The contact pass thus streams
//! only the active states (an inactive candidate within the skin, about 30 % of the pairs of a
//! dense packing, costs its one-byte flag and no `Option<S>`), and a contact created or deleted
//! moves the states of one chunk only.

use mesodem_contact::{BreakEvents, ContactKinematics, ContactResponse};
use mesodem_core::{ContactId, ParticleId, Real, Vec2};
use serde::{Deserialize, Serialize};

use crate::SceneError;
use crate::particle_order::ParticleOrder;

/// Pairs per chunk: the unit of the store's dense state blocks and a task of the contact pass
/// ([`crate::force_pass`]).
pub const CONTACT_CHUNK: usize = 512;

/// What one contact contributed in the last force pass.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ContactSlot {
    /// Force on body 2 (N); body 1 receives its negative.
    pub force: Vec2,
    /// Torque on body 1 about its centre (N·m).
    pub torque1: Real,
    /// Torque on body 2 about its centre (N·m).
    pub torque2: Real,
    /// Elements that broke in the last update.
    pub events: BreakEvents,
}

impl ContactSlot {
    /// The slot of a contact with kinematics `kin` that responded `r`.
    #[inline(always)]
    pub(crate) fn of(kin: &ContactKinematics, r: &ContactResponse) -> Self {
        let (torque1, torque2) = kin.torques(r.force, r.moment);
        Self {
            force: r.force,
            torque1,
            torque2,
            events: r.events,
        }
    }
}

/// What the contact pass knows of a pair without reading its state.
pub(crate) struct PairFlag;

impl PairFlag {
    /// No state, and a zero slot.
    pub const CLEAN: u8 = 0;
    /// Holds a state.
    pub const ACTIVE: u8 = 1;
    /// No state, but its slot still holds the force of the step in which it was deleted.
    pub const DIRTY: u8 = 2;
}

/// [`ContactStore::index`] of a pair without a state.
pub(crate) const NO_STATE: u32 = u32::MAX;

impl ContactSlot {
    /// Every bit zero, as [`ContactSlot::default`] (a −0.0 force is not zero here: the sums
    /// would see its sign).
    pub(crate) fn is_zero(&self) -> bool {
        [self.force.x, self.force.y, self.torque1, self.torque2]
            .iter()
            .all(|v| v.to_bits() == 0)
            && self.events.is_empty()
    }
}

/// Pairs, states, slots and per-particle adjacency.
#[derive(Debug, Clone)]
pub struct ContactStore<S> {
    /// Pairs in caller ids, storage order.
    pub(crate) pairs: Vec<(u32, u32)>,
    /// The same pairs in internal indices (body 1, body 2 as in `pairs`).
    pub(crate) local: Vec<(u32, u32)>,
    /// Dense states: entry `c` holds, in pair order, the states of the active pairs among
    /// pairs `c·CONTACT_CHUNK .. (c + 1)·CONTACT_CHUNK` (one entry per chunk).
    pub(crate) states: Vec<Vec<S>>,
    /// Per pair: the position of its state in its chunk's entry of `states`, [`NO_STATE`]
    /// when it holds none. Not read by the contact pass (which walks each chunk's states
    /// with the flags), rewritten for the chunks whose active set changed.
    pub(crate) index: Vec<u32>,
    pub(crate) slots: Vec<ContactSlot>,
    /// One [`PairFlag`] per pair (`ACTIVE` exactly when `index` is not [`NO_STATE`]), so
    /// that the contact pass reads a candidate pair's 1-byte flag instead of looking for its
    /// state and rewrites its slot only when it holds a force.
    pub(crate) flags: Vec<u8>,
    /// CSR row starts, one per particle plus one.
    pub(crate) csr_start: Vec<u32>,
    /// CSR entries `pair << 1 | side`, side 1 when the particle is body 2; increasing pair
    /// order within a row.
    pub(crate) csr: Vec<u32>,
    merged_pairs: Vec<(u32, u32)>,
    merged_local: Vec<(u32, u32)>,
    merged_states: Vec<Option<S>>,
    /// Scratch for the old states during a merge.
    old_states: Vec<Option<S>>,
}

impl<S> Default for ContactStore<S> {
    fn default() -> Self {
        Self {
            pairs: Vec::new(),
            local: Vec::new(),
            states: Vec::new(),
            index: Vec::new(),
            slots: Vec::new(),
            flags: Vec::new(),
            csr_start: vec![0],
            csr: Vec::new(),
            merged_pairs: Vec::new(),
            merged_local: Vec::new(),
            merged_states: Vec::new(),
            old_states: Vec::new(),
        }
    }
}

impl<S> ContactStore<S> {
    /// An empty store.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of candidate pairs (active or not).
    #[must_use]
    pub fn pair_count(&self) -> usize {
        self.pairs.len()
    }

    /// Number of active contacts (pairs holding a state). O(pairs / CONTACT_CHUNK).
    #[must_use]
    pub fn active_count(&self) -> usize {
        self.states.iter().map(Vec::len).sum()
    }

    /// The two particles of pair `id` (valid until the next neighbour rebuild).
    #[must_use]
    pub fn particles(&self, id: ContactId) -> Option<(ParticleId, ParticleId)> {
        self.pairs
            .get(id.index())
            .map(|&(i, j)| (ParticleId(i), ParticleId(j)))
    }

    /// The state of pair `id`, `None` when inactive or unknown.
    #[must_use]
    pub fn state(&self, id: ContactId) -> Option<&S> {
        self.state_at(id.index())
    }

    /// The state of pair `k` (storage index), `None` when inactive or out of range.
    #[inline]
    pub(crate) fn state_at(&self, k: usize) -> Option<&S> {
        match self.index.get(k) {
            Some(&d) if d != NO_STATE => Some(&self.states[k / CONTACT_CHUNK][d as usize]),
            _ => None,
        }
    }

    /// The slot of pair `id` from the last force pass.
    #[must_use]
    pub fn slot(&self, id: ContactId) -> Option<&ContactSlot> {
        self.slots.get(id.index())
    }

    /// Active contacts: `(id, particle 1, particle 2, state, slot)` in store order.
    pub fn iter(
        &self,
    ) -> impl Iterator<Item = (ContactId, ParticleId, ParticleId, &S, &ContactSlot)> + '_ {
        self.pairs
            .iter()
            .zip(&self.slots)
            .enumerate()
            .filter_map(|(k, (&(i, j), slot))| {
                self.state_at(k)
                    .map(|s| (ContactId(k as u32), ParticleId(i), ParticleId(j), s, slot))
            })
    }

    /// Replaces the store by `contacts` (pairs `(i, j)` of caller ids with i < j < n, strictly
    /// increasing, each with its state), as when a specimen is loaded. The pairs are then kept
    /// through every rebuild while they hold a state.
    pub(crate) fn seed(
        &mut self,
        contacts: Vec<(u32, u32, S)>,
        n: usize,
        order: &ParticleOrder,
    ) -> Result<(), crate::SceneError> {
        let mut last: Option<(u32, u32)> = None;
        for &(i, j, _) in &contacts {
            if i >= j || j as usize >= n || last.is_some_and(|l| l >= (i, j)) {
                return Err(mesodem_core::InvalidValue {
                    name: "seeded contact (i, j): need i < j < particle count, strictly increasing",
                    value: f64::from(j),
                    range: mesodem_core::Interval::closed(0.0, n as f64),
                }
                .into());
            }
            last = Some((i, j));
        }
        self.pairs.clear();
        let mut states = Vec::with_capacity(contacts.len());
        for (i, j, st) in contacts {
            self.pairs.push((i, j));
            states.push(Some(st));
        }
        self.put_states(&mut states);
        self.slots.clear();
        self.slots.resize(self.pairs.len(), ContactSlot::default());
        self.reorder(order, true);
        self.rebuild_csr(n);
        self.refresh_flags();
        Ok(())
    }

    /// Active contacts as `(i, j, state)` (caller ids, i < j), sorted by (i, j) (for saving a
    /// specimen; ready for [`crate::SceneBuilder::contacts`]).
    #[must_use]
    pub fn to_states(&self) -> Vec<(u32, u32, S)>
    where
        S: Clone,
    {
        let mut v: Vec<(u32, u32, S)> = self
            .pairs
            .iter()
            .enumerate()
            .filter_map(|(k, &(i, j))| self.state_at(k).map(|s| (i, j, s.clone())))
            .collect();
        // storage order is the scene's internal order; stable and linear when already sorted
        v.sort_by_key(|&(i, j, _)| (i, j));
        v
    }

    /// Replaces the pair list by the union of `candidates` (internal indices, sorted, unique)
    /// and every old pair that holds a state; states move with their pairs, new pairs start
    /// inactive. Then rebuilds the CSR adjacency for `n` particles. O(pairs + n).
    pub(crate) fn merge(&mut self, candidates: &[(u32, u32)], n: usize, order: &ParticleOrder) {
        self.merge_pairs(candidates, n, order, true);
        self.rebuild_csr(n);
    }

    /// [`Self::merge`] without the CSR (disk–wall pairs `(wall, particle)`).
    pub(crate) fn merge_without_adjacency(
        &mut self,
        candidates: &[(u32, u32)],
        n: usize,
        order: &ParticleOrder,
    ) {
        self.merge_pairs(candidates, n, order, false);
    }

    /// Storage key of a pair in internal indices.
    #[inline]
    fn key(local: (u32, u32), ordered: bool) -> (u32, u32) {
        if ordered {
            (local.0.min(local.1), local.0.max(local.1))
        } else {
            local
        }
    }

    /// The caller pair and internal pair of candidate `c` (internal indices).
    #[inline]
    fn from_candidate(
        c: (u32, u32),
        order: &ParticleOrder,
        ordered: bool,
    ) -> ((u32, u32), (u32, u32)) {
        if !ordered {
            return ((c.0, order.caller(c.1 as usize)), c);
        }
        let (a, b) = (order.caller(c.0 as usize), order.caller(c.1 as usize));
        if a < b {
            ((a, b), c)
        } else {
            ((b, a), (c.1, c.0))
        }
    }

    fn merge_pairs(
        &mut self,
        candidates: &[(u32, u32)],
        n: usize,
        order: &ParticleOrder,
        ordered: bool,
    ) {
        let old_pairs = std::mem::take(&mut self.pairs);
        let old_local = std::mem::take(&mut self.local);
        let mut old_states = std::mem::take(&mut self.old_states);
        self.take_states_into(&mut old_states);
        let mut pairs = std::mem::take(&mut self.merged_pairs);
        let mut local = std::mem::take(&mut self.merged_local);
        let mut states = std::mem::take(&mut self.merged_states);
        pairs.clear();
        local.clear();
        states.clear();
        let mut old = old_pairs
            .iter()
            .copied()
            .zip(old_local.iter().copied())
            .zip(old_states.drain(..))
            .peekable();
        let mut cand = candidates.iter().copied().peekable();
        loop {
            let next_old = old.peek().map(|&((_, l), _)| Self::key(l, ordered));
            match (next_old, cand.peek()) {
                (Some(ko), Some(&kc)) if ko == kc => {
                    let ((p, l), s) = old.next().expect("peeked");
                    cand.next();
                    pairs.push(p);
                    local.push(l);
                    states.push(s);
                }
                (Some(ko), Some(&kc)) if ko < kc => {
                    let ((p, l), s) = old.next().expect("peeked");
                    if s.is_some() && (p.1 as usize) < n {
                        pairs.push(p);
                        local.push(l);
                        states.push(s);
                    }
                }
                (_, Some(_)) => {
                    let (p, l) = Self::from_candidate(cand.next().expect("peeked"), order, ordered);
                    pairs.push(p);
                    local.push(l);
                    states.push(None);
                }
                (Some(_), None) => {
                    let ((p, l), s) = old.next().expect("peeked");
                    if s.is_some() && (p.1 as usize) < n {
                        pairs.push(p);
                        local.push(l);
                        states.push(s);
                    }
                }
                (None, None) => break,
            }
        }
        drop(old);
        let (mut old_pairs, mut old_local) = (old_pairs, old_local);
        old_pairs.clear();
        old_local.clear();
        self.merged_pairs = old_pairs;
        self.merged_local = old_local;
        self.old_states = old_states;
        self.pairs = pairs;
        self.local = local;
        self.put_states(&mut states);
        self.merged_states = states;
        self.slots.clear();
        self.slots.resize(self.pairs.len(), ContactSlot::default());
        self.refresh_flags();
    }

    /// Recomputes the internal pairs after the scene changed its order and sorts the store
    /// by the new internal key (states and slots move with their pairs). The CSR is not
    /// rebuilt. O(pairs log pairs), allocates: called at a reorder, not per step.
    pub(crate) fn reorder(&mut self, order: &ParticleOrder, ordered: bool) {
        self.local.clear();
        self.local.extend(self.pairs.iter().map(|&(a, b)| {
            let b = order.internal(b as usize);
            if ordered {
                (order.internal(a as usize), b)
            } else {
                (a, b)
            }
        }));
        if order.is_identity() {
            return;
        }
        let mut idx: Vec<u32> = (0..self.pairs.len() as u32).collect();
        idx.sort_unstable_by_key(|&k| Self::key(self.local[k as usize], ordered));
        let mut states = self.take_states();
        self.pairs = idx.iter().map(|&k| self.pairs[k as usize]).collect();
        self.local = idx.iter().map(|&k| self.local[k as usize]).collect();
        self.slots = idx.iter().map(|&k| self.slots[k as usize]).collect();
        let mut sorted: Vec<Option<S>> = idx.iter().map(|&k| states[k as usize].take()).collect();
        self.put_states(&mut sorted);
        self.refresh_flags();
    }

    /// Recomputes every flag from the states and slots (after anything but the contact pass
    /// changed them).
    pub(crate) fn refresh_flags(&mut self) {
        self.flags.clear();
        self.flags
            .extend(self.index.iter().zip(&self.slots).map(|(&d, slot)| {
                if d != NO_STATE {
                    PairFlag::ACTIVE
                } else if slot.is_zero() {
                    PairFlag::CLEAN
                } else {
                    PairFlag::DIRTY
                }
            }));
    }

    /// The pairs (caller ids), states and slots in storage order, for a snapshot.
    pub(crate) fn to_store_state(&self) -> StoreState<S>
    where
        S: Clone,
    {
        StoreState {
            pairs: self.pairs.clone(),
            states: (0..self.pairs.len())
                .map(|k| self.state_at(k).cloned())
                .collect(),
            slots: self.slots.clone(),
        }
    }

    /// Replaces the store by `state` after checking it: equal lengths, pairs with
    /// `a < first_bound`, `b < n`, and `a < b` when `ordered` (disk–disk pairs), strictly
    /// increasing in the storage key under `order`. With `adjacency` the CSR rows of `n`
    /// particles are rebuilt. On error the store is unchanged.
    pub(crate) fn restore(
        &mut self,
        state: StoreState<S>,
        n: usize,
        first_bound: usize,
        ordered: bool,
        adjacency: bool,
        order: &ParticleOrder,
    ) -> Result<(), SceneError> {
        let StoreState {
            pairs,
            mut states,
            slots,
        } = state;
        if states.len() != pairs.len() || slots.len() != pairs.len() {
            return Err(SceneError::SnapshotMismatch {
                what: "contact states or slots per pair",
                snapshot: states.len().min(slots.len()) as f64,
                scene: pairs.len() as f64,
            });
        }
        let mut local = Vec::with_capacity(pairs.len());
        for (k, &(a, b)) in pairs.iter().enumerate() {
            let in_range = (a as usize) < first_bound && (b as usize) < n && (!ordered || a < b);
            if !in_range {
                return Err(SceneError::InvalidSnapshot {
                    what: "contact pair out of range, out of order or repeated",
                    index: k,
                });
            }
            let b = order.internal(b as usize);
            let l = if ordered {
                (order.internal(a as usize), b)
            } else {
                (a, b)
            };
            if k > 0 && Self::key(local[k - 1], ordered) >= Self::key(l, ordered) {
                return Err(SceneError::InvalidSnapshot {
                    what: "contact pair out of range, out of order or repeated",
                    index: k,
                });
            }
            local.push(l);
        }
        self.pairs = pairs;
        self.local = local;
        self.put_states(&mut states);
        self.slots = slots;
        self.refresh_flags();
        if adjacency {
            self.rebuild_csr(n);
        }
        Ok(())
    }

    /// The states in pair order (`None`: no state), moved out of the dense store, which is
    /// left with no state; [`Self::put_states`] puts them back. O(pairs).
    pub(crate) fn take_states(&mut self) -> Vec<Option<S>> {
        let mut out = Vec::with_capacity(self.index.len());
        self.take_states_into(&mut out);
        out
    }

    /// [`Self::take_states`] into `out` (cleared first).
    fn take_states_into(&mut self, out: &mut Vec<Option<S>>) {
        out.clear();
        for (chunk, index) in self.states.iter_mut().zip(self.index.chunks(CONTACT_CHUNK)) {
            let mut dense = chunk.drain(..);
            out.extend(
                index
                    .iter()
                    .map(|&d| if d == NO_STATE { None } else { dense.next() }),
            );
        }
        self.index.fill(NO_STATE);
    }

    /// Replaces the dense states and the index by `states` (one per pair, pair order), which
    /// is left empty (its allocation kept). The flags are not refreshed.
    pub(crate) fn put_states(&mut self, states: &mut Vec<Option<S>>) {
        let chunks = states.len().div_ceil(CONTACT_CHUNK);
        self.states.truncate(chunks);
        for chunk in &mut self.states {
            chunk.clear();
        }
        self.states.resize_with(chunks, Vec::new);
        self.index.clear();
        for (k, s) in states.drain(..).enumerate() {
            let chunk = &mut self.states[k / CONTACT_CHUNK];
            self.index.push(match s {
                Some(s) => {
                    chunk.push(s);
                    (chunk.len() - 1) as u32
                }
                None => NO_STATE,
            });
        }
    }

    /// Rebuilds the CSR rows of `n` particles (internal indices) from the internal pairs.
    pub(crate) fn rebuild_csr(&mut self, n: usize) {
        self.csr_start.clear();
        self.csr_start.resize(n + 1, 0);
        for &(i, j) in &self.local {
            self.csr_start[i as usize + 1] += 1;
            self.csr_start[j as usize + 1] += 1;
        }
        for k in 0..n {
            self.csr_start[k + 1] += self.csr_start[k];
        }
        self.csr.clear();
        self.csr.resize(2 * self.local.len(), 0);
        let mut fill: Vec<u32> = self.csr_start[..n].to_vec();
        for (k, &(i, j)) in self.local.iter().enumerate() {
            let k = k as u32;
            self.csr[fill[i as usize] as usize] = k << 1;
            fill[i as usize] += 1;
            self.csr[fill[j as usize] as usize] = (k << 1) | 1;
            fill[j as usize] += 1;
        }
    }
}

/// Rewrites the index of one chunk's pairs from their flags (after the chunk's active set
/// changed): the `ACTIVE` pairs, in order, hold the chunk's states 0, 1, 2, …
pub(crate) fn reindex(flags: &[u8], index: &mut [u32]) {
    let mut d = 0;
    for (&f, x) in flags.iter().zip(index.iter_mut()) {
        *x = if f == PairFlag::ACTIVE {
            d += 1;
            d - 1
        } else {
            NO_STATE
        };
    }
}

/// A contact store as saved in a snapshot: the pairs in storage order, their states (`None`:
/// a candidate pair not in contact) and the slots of the last force pass.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StoreState<S> {
    /// Pairs `(i, j)` (disk–disk, i < j) or `(wall, particle)` in caller ids, in storage
    /// order: strictly increasing in the scene's internal indices (the snapshot's
    /// `storage_order`), which for the identity order is increasing `(i, j)`.
    pub pairs: Vec<(u32, u32)>,
    /// One state per pair.
    pub states: Vec<Option<S>>,
    /// One slot per pair.
    pub slots: Vec<ContactSlot>,
}
