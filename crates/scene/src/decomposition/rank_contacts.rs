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
//! States are kept per pair (`Option`): a rank holds far fewer pairs than a whole scene and
//! deletion is rare, so the plain store's dense chunk blocks are not needed here.

use crate::ContactSlot;

/// No local index (a particle not on this rank).
pub(crate) const ABSENT: u32 = u32::MAX;

/// One disk–disk pair.
#[derive(Debug, Clone)]
pub(crate) struct DiskPair<S> {
    /// Global ids, body 1 the smaller.
    pub gid: (u32, u32),
    /// Local indices of body 1 and body 2.
    pub local: (u32, u32),
    pub state: Option<S>,
    pub slot: ContactSlot,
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
    pub disk: Vec<DiskPair<S>>,
    pub wall: Vec<WallPair<WS>>,
    /// Row starts of the owned particles (local indices 0..n_own), plus one.
    pub csr_start: Vec<u32>,
    /// Row entries `pair << 1 | side`, side 1 when the owned particle is body 2.
    pub csr: Vec<u32>,
}

impl<S, WS> Default for RankContacts<S, WS> {
    fn default() -> Self {
        Self {
            disk: Vec::new(),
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
        let mut out = Vec::with_capacity(candidates.len() + old.len() / 8);
        let mut old = old.into_iter().filter(|p| p.state.is_some()).peekable();
        let mut cand = candidates.iter().copied().peekable();
        loop {
            match (old.peek().map(|p| p.gid), cand.peek().copied()) {
                (Some(o), Some(c)) if o == c => {
                    out.push(old.next().expect("peeked"));
                    cand.next();
                }
                (Some(o), Some(c)) if o < c => out.push(old.next().expect("peeked")),
                (Some(_), None) => out.push(old.next().expect("peeked")),
                (_, Some(c)) => {
                    cand.next();
                    out.push(DiskPair {
                        gid: c,
                        local: (ABSENT, ABSENT),
                        state: None,
                        slot: ContactSlot::default(),
                    });
                }
                (None, None) => break,
            }
        }
        self.disk = out;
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
        for p in &mut self.disk {
            p.local = (at(p.gid.0), at(p.gid.1));
            if missing.is_none() && (p.local.0 == ABSENT || p.local.1 == ABSENT) {
                missing = Some(p.gid);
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
        for p in &self.disk {
            for l in [p.local.0, p.local.1] {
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
        for (k, p) in self.disk.iter().enumerate() {
            for (side, l) in [(0u32, p.local.0), (1, p.local.1)] {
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
                    let p = &c.disk[(e >> 1) as usize];
                    if e & 1 == 1 { p.gid.0 } else { p.gid.1 }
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
        c.disk[0].state = Some(7);
        c.merge_candidates(&[(0, 1), (3, 4)]);
        let kept: Vec<_> = c.disk.iter().map(|p| (p.gid, p.state)).collect();
        assert_eq!(
            kept,
            vec![((0, 1), None), ((1, 2), Some(7)), ((3, 4), None)]
        );
        assert_eq!(c.localize(&[0, 1, ABSENT, 2, 3]), Some((1, 2)));
    }
}
