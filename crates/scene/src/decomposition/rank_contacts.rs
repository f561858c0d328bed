//! The contacts of one rank: every disk–disk pair with at least one owned member and every
//! disk–wall pair of an owned particle, keyed by global ids, and the adjacency that lets each
//! owned particle sum its contacts in increasing partner global id.
//!
//! Disk–disk pairs are stored sorted by (body 1, body 2), body 1 the smaller global id (the
//! orientation docs/scale-out.md, "Contacts across a face", prescribes, and the one the plain
//! scene's store uses). Appending each pair to its members' rows in that order gives every row
//! in increasing partner id: the pairs (a, g) with a < g come before the pairs (g, b), each run
//! sorted by the partner. Disk–wall pairs are sorted by (particle, wall), so each particle
//! meets its walls in increasing wall id, as in the plain scene's wall pass. Neither order
//! depends on the partition.
//!
//! Disk–disk pairs are stored as a structure of arrays; states are kept per pair (`Option`),
//! without the plain store's dense chunk blocks: simpler, at the price of streaming the
//! inactive candidates' state slots too.

use crate::ContactSlot;

/// No local index (a particle not on this rank).
pub(crate) const ABSENT: u32 = u32::MAX;

/// The disk–disk pairs, structure of arrays (the contact pass streams `local`, `state` and
/// `slot`, the sum pass reads only `slot`), sorted by `gid`.
#[derive(Debug, Clone)]
pub(crate) struct DiskPairs<S> {
    /// Global ids, body 1 the smaller.
    pub gid: Vec<(u32, u32)>,
    /// Local indices of body 1 and body 2.
    pub local: Vec<(u32, u32)>,
    pub state: Vec<Option<S>>,
    pub slot: Vec<ContactSlot>,
}

impl<S> Default for DiskPairs<S> {
    fn default() -> Self {
        Self {
            gid: Vec::new(),
            local: Vec::new(),
            state: Vec::new(),
            slot: Vec::new(),
        }
    }
}

impl<S> DiskPairs<S> {
    /// Number of pairs.
    pub fn len(&self) -> usize {
        self.gid.len()
    }

    /// Appends a pair (its local indices unknown, its slot zero); the caller keeps the order.
    pub fn push(&mut self, gid: (u32, u32), state: Option<S>) {
        self.gid.push(gid);
        self.local.push((ABSENT, ABSENT));
        self.state.push(state);
        self.slot.push(ContactSlot::default());
    }

    /// The pairs holding a state: `(global ids, state)`, in order.
    pub fn stateful(&self) -> impl Iterator<Item = (usize, (u32, u32), &S)> + '_ {
        self.gid
            .iter()
            .zip(&self.state)
            .enumerate()
            .filter_map(|(k, (&g, s))| s.as_ref().map(|s| (k, g, s)))
    }

    /// Keeps the pairs that hold a state and satisfy `keep(global ids)`, in order.
    pub fn retain_stateful(&mut self, keep: impl Fn((u32, u32)) -> bool) {
        let old = std::mem::take(self);
        for (((g, l), st), sl) in old
            .gid
            .into_iter()
            .zip(old.local)
            .zip(old.state)
            .zip(old.slot)
        {
            if st.is_some() && keep(g) {
                self.gid.push(g);
                self.local.push(l);
                self.state.push(st);
                self.slot.push(sl);
            }
        }
    }

    /// Adds the pairs `(global ids, state)` not held yet (a held pair keeps its own state)
    /// and restores the order.
    pub fn insert_missing(&mut self, pairs: Vec<((u32, u32), S)>) {
        if pairs.is_empty() {
            return;
        }
        let n = self.len();
        for (g, st) in pairs {
            if self.gid[..n].binary_search(&g).is_err() {
                self.push(g, Some(st));
            }
        }
        // held pairs first, then the new ones by arrival: a stable sort, then one of equals
        let mut idx: Vec<usize> = (0..self.len()).collect();
        idx.sort_by_key(|&k| self.gid[k]);
        idx.dedup_by_key(|k| self.gid[*k]);
        let mut old = std::mem::take(self);
        for k in idx {
            self.gid.push(old.gid[k]);
            self.local.push(old.local[k]);
            self.state.push(old.state[k].take());
            self.slot.push(old.slot[k]);
        }
    }
}

/// One disk–wall pair of an owned particle.
#[derive(Debug, Clone)]
pub(crate) struct WallPair<S> {
    /// Global id of the particle.
    pub gid: u32,
    pub wall: u32,
    /// Local index of the particle.
    pub local: u32,
    pub state: Option<S>,
    pub slot: ContactSlot,
}

/// The pairs of one rank (see the module doc).
#[derive(Debug, Clone)]
pub(crate) struct RankContacts<S, WS> {
    pub disk: DiskPairs<S>,
    pub wall: Vec<WallPair<WS>>,
    /// Row starts of the owned particles (local indices 0..n_own), plus one.
    pub csr_start: Vec<u32>,
    /// Row entries `pair << 1 | side`, side 1 when the owned particle is body 2.
    pub csr: Vec<u32>,
}

impl<S, WS> Default for RankContacts<S, WS> {
    fn default() -> Self {
        Self {
            disk: DiskPairs::default(),
            wall: Vec::new(),
            csr_start: vec![0],
            csr: Vec::new(),
        }
    }
}

impl<S, WS> RankContacts<S, WS> {
    /// Keeps the disk–disk pairs holding a state and adds the `candidates` (global-id pairs,
    /// sorted, unique, body 1 the smaller) that are not among them, without a state. The
    /// local indices are left to [`RankContacts::localize`].
    pub fn merge_candidates(&mut self, candidates: &[(u32, u32)]) {
        let old = std::mem::take(&mut self.disk);
        let out = &mut self.disk;
        let mut old = old
            .gid
            .into_iter()
            .zip(old.state)
            .filter(|(_, s)| s.is_some())
            .peekable();
        let mut cand = candidates.iter().copied().peekable();
        loop {
            match (old.peek().map(|p| p.0), cand.peek().copied()) {
                (Some(o), Some(c)) if o == c => {
                    let (g, s) = old.next().expect("peeked");
                    out.push(g, s);
                    cand.next();
                }
                (Some(o), Some(c)) if o < c => {
                    let (g, s) = old.next().expect("peeked");
                    out.push(g, s);
                }
                (Some(_), None) => {
                    let (g, s) = old.next().expect("peeked");
                    out.push(g, s);
                }
                (_, Some(c)) => {
                    cand.next();
                    out.push(c, None);
                }
                (None, None) => break,
            }
        }
    }

    /// The same for disk–wall pairs; `candidates` are `(particle, wall)`, sorted, unique.
    pub fn merge_wall_candidates(&mut self, candidates: &[(u32, u32)]) {
        let old = std::mem::take(&mut self.wall);
        let mut out = Vec::with_capacity(candidates.len());
        let mut old = old.into_iter().filter(|p| p.state.is_some()).peekable();
        let mut cand = candidates.iter().copied().peekable();
        loop {
            match (old.peek().map(|p| (p.gid, p.wall)), cand.peek().copied()) {
                (Some(o), Some(c)) if o == c => {
                    out.push(old.next().expect("peeked"));
                    cand.next();
                }
                (Some(o), Some(c)) if o < c => out.push(old.next().expect("peeked")),
                (Some(_), None) => out.push(old.next().expect("peeked")),
                (_, Some((gid, wall))) => {
                    cand.next();
                    out.push(WallPair {
                        gid,
                        wall,
                        local: ABSENT,
                        state: None,
                        slot: ContactSlot::default(),
                    });
                }
                (None, None) => break,
            }
        }
        self.wall = out;
    }

    /// Sets every pair's local indices from `local_of` (global id → local index, [`ABSENT`]
    /// when not on this rank). Returns the first disk–disk pair with a member absent.
    pub fn localize(&mut self, local_of: &[u32]) -> Option<(u32, u32)> {
        let at = |g: u32| local_of.get(g as usize).copied().unwrap_or(ABSENT);
        let mut missing = None;
        for (l, &g) in self.disk.local.iter_mut().zip(&self.disk.gid) {
            *l = (at(g.0), at(g.1));
            if missing.is_none() && (l.0 == ABSENT || l.1 == ABSENT) {
                missing = Some(g);
            }
        }
        for p in &mut self.wall {
            p.local = at(p.gid);
        }
        missing
    }

    /// Rebuilds the rows of the owned particles 0..`n_own` (local indices).
    pub fn rebuild_rows(&mut self, n_own: usize) {
        let owned = |l: u32| (l as usize) < n_own;
        self.csr_start.clear();
        self.csr_start.resize(n_own + 1, 0);
        for &(a, b) in &self.disk.local {
            for l in [a, b] {
                if owned(l) {
                    self.csr_start[l as usize + 1] += 1;
                }
            }
        }
        for k in 0..n_own {
            self.csr_start[k + 1] += self.csr_start[k];
        }
        self.csr.clear();
        self.csr.resize(self.csr_start[n_own] as usize, 0);
        let mut fill: Vec<u32> = self.csr_start[..n_own].to_vec();
        for (k, &(a, b)) in self.disk.local.iter().enumerate() {
            for (side, l) in [(0u32, a), (1, b)] {
                if owned(l) {
                    self.csr[fill[l as usize] as usize] = ((k as u32) << 1) | side;
                    fill[l as usize] += 1;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_list_partners_in_increasing_global_id() {
        let mut c: RankContacts<(), ()> = RankContacts::default();
        c.merge_candidates(&[(0, 5), (2, 3), (2, 5), (5, 9)]);
        // locals: gid 5 → 0 (owned), 2 → 1 (owned), others ghosts
        let mut local_of = vec![ABSENT; 10];
        for (g, l) in [(5, 0), (2, 1), (0, 2), (3, 3), (9, 4)] {
            local_of[g] = l;
        }
        assert_eq!(c.localize(&local_of), None);
        c.rebuild_rows(2);
        let partners = |row: usize| -> Vec<u32> {
            let (a, b) = (c.csr_start[row] as usize, c.csr_start[row + 1] as usize);
            c.csr[a..b]
                .iter()
                .map(|&e| {
                    let g = c.disk.gid[(e >> 1) as usize];
                    if e & 1 == 1 { g.0 } else { g.1 }
                })
                .collect()
        };
        assert_eq!(partners(0), vec![0, 2, 9]);
        assert_eq!(partners(1), vec![3, 5]);
    }

    #[test]
    fn stateful_pairs_survive_a_merge_and_stateless_ones_do_not() {
        let mut c: RankContacts<u8, ()> = RankContacts::default();
        c.merge_candidates(&[(1, 2), (3, 4)]);
        c.disk.state[0] = Some(7);
        c.merge_candidates(&[(0, 1), (3, 4)]);
        let kept = |c: &RankContacts<u8, ()>| -> Vec<_> {
            c.disk
                .gid
                .iter()
                .copied()
                .zip(c.disk.state.clone())
                .collect()
        };
        assert_eq!(
            kept(&c),
            vec![((0, 1), None), ((1, 2), Some(7)), ((3, 4), None)]
        );
        assert_eq!(c.localize(&[0, 1, ABSENT, 2, 3]), Some((1, 2)));
        // arrivals: a held pair keeps its own state, a new one joins in order
        c.disk
            .insert_missing(vec![((1, 2), 9), ((0, 5), 4), ((0, 5), 4)]);
        assert_eq!(
            kept(&c),
            vec![
                ((0, 1), None),
                ((0, 5), Some(4)),
                ((1, 2), Some(7)),
                ((3, 4), None)
            ]
        );
        c.disk.retain_stateful(|g| g.0 == 1);
        assert_eq!(c.disk.gid, vec![(1, 2)]);
        assert_eq!(c.disk.len(), 1);
    }
}
