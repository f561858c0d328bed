//! The deterministic parallel force pass (the step order of docs/crates.md, mesodem-scene).
//!
//! 1. Contact pass: the pair list is cut into fixed chunks of [`CONTACT_CHUNK`] pairs; each pair
//!    writes its force and torques into its own slot and each chunk writes its partial energy
//!    and force sums into its own entry. No two tasks write the same memory.
//! 2. Sum pass: particles are cut into fixed chunks; each particle sums its slots in CSR order
//!    (increasing pair index).
//!
//! Chunk boundaries do not depend on the thread count and chunk sums are folded in chunk order,
//! so 1 and N threads give bitwise identical results. With one thread the same chunk loop runs
//! on the calling thread, without rayon.

use mesodem_contact::{ContactKinematics, ContactLaw, DiskArrays, DiskState, StrengthWitness};
use mesodem_core::{Particles, Real, Vec2, WallId};
use rayon::prelude::*;

use crate::Walls;
pub use crate::contact_store::CONTACT_CHUNK;
use crate::contact_store::{ContactSlot, ContactStore, PairFlag, reindex};
/// Particles per task in the sum pass.
pub const PARTICLE_CHUNK: usize = 1024;

/// The strength-dependent decisions of the contact passes since the witness was last taken:
/// `chunks` one pass's per-chunk witnesses (scratch), `total` their merge over the passes.
#[derive(Debug, Clone, Default)]
pub(crate) struct ChunkWitness {
    pub chunks: Vec<StrengthWitness>,
    pub total: StrengthWitness,
}

/// Partial sums of one chunk of contacts.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct ContactSums {
    pub stored: Real,
    pub friction: Real,
    pub breakage: Real,
    pub force: Real,
    pub active: u64,
    pub breaks: u64,
}

impl ContactSums {
    pub fn add(&mut self, o: &Self) {
        self.stored += o.stored;
        self.friction += o.friction;
        self.breakage += o.breakage;
        self.force += o.force;
        self.active += o.active;
        self.breaks += o.breaks;
    }
}

#[inline(always)]
pub(crate) fn disk(p: &Particles, i: usize) -> DiskState {
    DiskState::of_particle(p, i)
}

/// Kinematics of disk `i` against wall `w` at `x`, the wall's closest point to it (a wall
/// does not spin).
#[inline(always)]
pub(crate) fn wall_kinematics<W: Walls>(
    walls: &W,
    p: &Particles,
    w: WallId,
    i: usize,
    x: Vec2,
    dt: Real,
) -> ContactKinematics {
    ContactKinematics::disk_wall(&disk(p, i), x, walls.velocity(w), 0.0, p.thickness, dt)
}

/// Whether `x` lies beyond disk `i`'s radius plus `range` from its centre.
#[inline(always)]
pub(crate) fn beyond_reach(p: &Particles, i: usize, x: Vec2, range: Real) -> bool {
    let reach = p.radius[i] + range;
    (x - p.position[i]).length_squared() > reach * reach
}

/// What [`advance_contact`] did to a pair.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Outcome {
    /// No state and out of range: not updated, slot zeroed.
    Skipped,
    /// Updated (created first when it had no state), and it keeps its state.
    Kept,
    /// Updated, then deleted: no state, its slot holds this update's force.
    Deleted,
}

/// Where a pair's state lives in the dense store: `states` are the dense states of the pair's
/// chunk, in pair order; the pair's is `states[at]` when `active`.
pub(crate) struct DenseSlot<'a, S> {
    pub states: &'a mut Vec<S>,
    pub at: usize,
    pub active: bool,
}

/// Advances one contact: create when within `range`, respond, delete when its gap exceeds
/// `range` and it no longer persists (`ContactLaw::persists_at` on this update's kinematics).
/// Adds the response's energy and force terms to `sums`.
///
/// A new state is inserted at `dense.at`, a deleted one removed from there.
///
/// With `WITNESS` the law notes its strength-dependent decisions in `witness`
/// ([`ContactLaw::respond_witnessed`]); without, `witness` is not touched and the update is
/// the plain [`ContactLaw::respond`].
///
/// `again` recomputes `kin` (bitwise the same: the particles do not change during the pass)
/// for the rare creation of a state, which happens out of line: handing `kin` itself to an
/// out-of-line call would make the compiler store the whole struct on every update.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn advance_contact<L: ContactLaw, const WITNESS: bool>(
    law: &L,
    kin: &ContactKinematics,
    again: impl Fn() -> ContactKinematics,
    dense: DenseSlot<'_, L::State>,
    slot: &mut ContactSlot,
    range: Real,
    sums: &mut ContactSums,
    witness: &mut StrengthWitness,
) -> Outcome {
    let DenseSlot { states, at, active } = dense;
    if !active {
        if kin.gap > range {
            *slot = ContactSlot::default();
            return Outcome::Skipped;
        }
        new_state(law, again, states, at);
    }
    let st = &mut states[at];
    let r = if WITNESS {
        law.respond_witnessed(kin, st, witness)
    } else {
        law.respond(kin, st)
    };
    *slot = ContactSlot::of(kin, &r);
    sums.stored += r.stored_energy;
    sums.friction += r.dissipated_friction;
    sums.breakage += r.dissipated_breakage;
    sums.force += r.force.length();
    sums.active += 1;
    // x86-64 baseline has no popcnt instruction: count only when something broke
    if !r.events.is_empty() {
        sums.breaks += u64::from(r.events.count());
    }
    if kin.gap > range && !law.persists_at(kin, st) {
        delete_state(states, at);
        return Outcome::Deleted;
    }
    Outcome::Kept
}

/// Inserts the state of a contact met for the first time at `states[at]`, out of the hot loop.
#[cold]
#[inline(never)]
fn new_state<L: ContactLaw>(
    law: &L,
    kin: impl Fn() -> ContactKinematics,
    states: &mut Vec<L::State>,
    at: usize,
) {
    states.insert(at, law.new_state(&kin()));
}

/// Removes the state `states[at]` of a deleted contact, out of the hot loop.
#[cold]
#[inline(never)]
fn delete_state<S>(states: &mut Vec<S>, at: usize) {
    states.remove(at);
}

/// What every task of the contact pass reads.
struct PassInput<'a, L> {
    law: &'a L,
    p: &'a Particles,
    dt: Real,
    range: Real,
}

#[allow(clippy::too_many_arguments)]
fn contact_chunk<L: ContactLaw, const WITNESS: bool>(
    input: &PassInput<'_, L>,
    pairs: &[(u32, u32)],
    states: &mut Vec<L::State>,
    slots: &mut [ContactSlot],
    flags: &mut [u8],
    index: &mut [u32],
    sums: &mut ContactSums,
    witness: &mut StrengthWitness,
) {
    let PassInput { law, p, dt, range } = *input;
    let mut s = ContactSums::default();
    let mut w = StrengthWitness::default();
    let t = p.thickness;
    let disks = DiskArrays::of(p);
    // the chunk's states are those of its ACTIVE pairs, in order: `d` walks them
    let mut d = 0;
    let mut changed = false;
    for ((&(i, j), slot), flag) in pairs.iter().zip(slots.iter_mut()).zip(flags.iter_mut()) {
        let (i, j) = (i as usize, j as usize);
        if *flag != PairFlag::ACTIVE {
            // cheap rejection of candidate pairs that are not touching, without reading the
            // state; the slot is rewritten only when it still holds a force
            let reach = disks.radius(i) + disks.radius(j) + range;
            if (disks.position(j) - disks.position(i)).length_squared() > reach * reach {
                if *flag == PairFlag::DIRTY {
                    *slot = ContactSlot::default();
                    *flag = PairFlag::CLEAN;
                }
                continue;
            }
        }
        let kin = ContactKinematics::disk_disk(&disks.disk(i), &disks.disk(j), t, dt);
        // capturing by value, and from the store itself: a closure that borrowed `i`, `j` or
        // `disks` would keep them in memory on every pair, not only where a state is created
        let again = move || ContactKinematics::disk_disk(&disk(p, i), &disk(p, j), t, dt);
        let active = *flag == PairFlag::ACTIVE;
        let dense = DenseSlot {
            states: &mut *states,
            at: d,
            active,
        };
        match advance_contact::<L, WITNESS>(law, &kin, again, dense, slot, range, &mut s, &mut w) {
            Outcome::Kept => {
                if !active {
                    changed = true;
                    *flag = PairFlag::ACTIVE;
                }
                d += 1;
            }
            Outcome::Deleted => {
                changed = true;
                *flag = PairFlag::DIRTY;
            }
            Outcome::Skipped => *flag = PairFlag::CLEAN,
        }
    }
    debug_assert_eq!(d, states.len());
    if changed {
        reindex(flags, index);
    }
    *sums = s;
    if WITNESS {
        *witness = w;
    }
}

/// Contact pass over the whole store; `sums` gets one entry per chunk. With `witness`, each
/// chunk's strength-dependent decisions are noted and merged into it (maxima and minima:
/// the same for any thread count).
#[allow(clippy::too_many_arguments)]
pub(crate) fn contact_pass<L: ContactLaw>(
    pool: Option<&rayon::ThreadPool>,
    law: &L,
    p: &Particles,
    dt: Real,
    range: Real,
    store: &mut ContactStore<L::State>,
    sums: &mut Vec<ContactSums>,
    witness: Option<&mut ChunkWitness>,
) -> ContactSums {
    let chunks = store.local.len().div_ceil(CONTACT_CHUNK);
    sums.clear();
    sums.resize(chunks, ContactSums::default());
    let ContactStore {
        local: pairs,
        states,
        slots,
        flags,
        index,
        ..
    } = store;
    let input = PassInput { law, p, dt, range };
    // one pass body for both variants: `$w` the per-chunk witnesses, `$on` whether noted
    macro_rules! pass {
        ($par_w:expr, $ser_w:expr, $on:literal) => {
            match pool {
                Some(pool) => pool.install(|| {
                    pairs
                        .par_chunks(CONTACT_CHUNK)
                        .zip(states.par_iter_mut())
                        .zip(slots.par_chunks_mut(CONTACT_CHUNK))
                        .zip(flags.par_chunks_mut(CONTACT_CHUNK))
                        .zip(index.par_chunks_mut(CONTACT_CHUNK))
                        .zip(sums.par_iter_mut())
                        .zip($par_w)
                        .for_each(|((((((pc, st), sl), fl), ix), s), mut w)| {
                            contact_chunk::<L, $on>(&input, pc, st, sl, fl, ix, s, &mut w);
                        });
                }),
                None => pairs
                    .chunks(CONTACT_CHUNK)
                    .zip(states.iter_mut())
                    .zip(slots.chunks_mut(CONTACT_CHUNK))
                    .zip(flags.chunks_mut(CONTACT_CHUNK))
                    .zip(index.chunks_mut(CONTACT_CHUNK))
                    .zip(sums.iter_mut())
                    .zip($ser_w)
                    .for_each(|((((((pc, st), sl), fl), ix), s), mut w)| {
                        contact_chunk::<L, $on>(&input, pc, st, sl, fl, ix, s, &mut w);
                    }),
            }
        };
    }
    match witness {
        None => {
            // each chunk gets a copy it never writes
            let unused = StrengthWitness::default();
            pass!(
                rayon::iter::repeat_n(unused, chunks),
                std::iter::repeat_n(unused, chunks),
                false
            );
        }
        Some(w) => {
            w.chunks.clear();
            w.chunks.resize(chunks, StrengthWitness::default());
            pass!(w.chunks.par_iter_mut(), w.chunks.iter_mut(), true);
            for c in &w.chunks {
                w.total.merge(c);
            }
        }
    }
    let mut total = ContactSums::default();
    for s in sums.iter() {
        total.add(s);
    }
    total
}

/// Each particle's contact slots, in CSR: row `i` is `csr[csr_start[i]..csr_start[i + 1]]`,
/// each entry a slot index shifted left once, its low bit the particle's side (1: body 2).
/// The plain scene's [`ContactStore`] and the decomposed one's owned rows are both one.
#[derive(Clone, Copy)]
pub(crate) struct SlotRows<'a> {
    pub csr_start: &'a [u32],
    pub csr: &'a [u32],
    pub slots: &'a [ContactSlot],
}

impl<'a> SlotRows<'a> {
    /// The rows of a contact store.
    pub(crate) fn of<S>(store: &'a ContactStore<S>) -> Self {
        Self {
            csr_start: &store.csr_start,
            csr: &store.csr,
            slots: &store.slots,
        }
    }
}

/// The sign bits that [`sum_chunk`] flips in a slot's force, by side (0: body 1, which gets
/// −F; 1: body 2, which gets +F), one 16-byte mask for both components: loaded whole, it
/// replaces building the mask from the side bit on every entry.
#[repr(align(16))]
struct SideSign([[u64; 2]; 2]);

static SIDE_SIGN: SideSign = SideSign([[1 << 63, 1 << 63], [0, 0]]);

fn sum_chunk(rows: SlotRows<'_>, base: usize, force: &mut [Vec2], torque: &mut [Real]) {
    // row i runs from csr_start[i] to csr_start[i + 1]: the chunk's bounds, cut out once
    let starts = &rows.csr_start[base..=base + force.len()];
    let particles = force.iter_mut().zip(torque.iter_mut());
    for ((f, t), w) in particles.zip(starts.windows(2)) {
        let (a, b) = (w[0] as usize, w[1] as usize);
        let mut fi = Vec2::ZERO;
        let mut ti = 0.0;
        for &e in &rows.csr[a..b] {
            let slot = &rows.slots[(e >> 1) as usize];
            // without a branch (the side alternates unpredictably): body 2 gets +F and τ₂,
            // body 1 gets −F, by flipping the sign bits, and τ₁, whose address the side picks
            // (the choice of a reference compiles to an indexed load); x + (−y) is x − y
            // exactly (IEEE 754), so the sums are bitwise those of `fi -= F`
            let side = e & 1;
            let flip = SIDE_SIGN.0[side as usize];
            let f = Vec2::new(
                Real::from_bits(slot.force.x.to_bits() ^ flip[0]),
                Real::from_bits(slot.force.y.to_bits() ^ flip[1]),
            );
            fi += f;
            ti += *if side == 1 {
                &slot.torque2
            } else {
                &slot.torque1
            };
        }
        *f = fi;
        *t = ti;
    }
}

/// Sets the force and torque of every particle of `rows` (those of `force` and `torque`) to
/// the sum of its contact slots, in row order, from +0.
pub(crate) fn sum_pass(
    pool: Option<&rayon::ThreadPool>,
    rows: SlotRows<'_>,
    force: &mut [Vec2],
    torque: &mut [Real],
) {
    match pool {
        Some(pool) => pool.install(|| {
            force
                .par_chunks_mut(PARTICLE_CHUNK)
                .zip(torque.par_chunks_mut(PARTICLE_CHUNK))
                .enumerate()
                .for_each(|(c, (f, t))| sum_chunk(rows, c * PARTICLE_CHUNK, f, t));
        }),
        None => force
            .chunks_mut(PARTICLE_CHUNK)
            .zip(torque.chunks_mut(PARTICLE_CHUNK))
            .enumerate()
            .for_each(|(c, (f, t))| sum_chunk(rows, c * PARTICLE_CHUNK, f, t)),
    }
}

/// Largest squared displacement since `reference` (m²); a max is order-independent.
pub(crate) fn max_displacement2(
    pool: Option<&rayon::ThreadPool>,
    x: &[Vec2],
    reference: &[Vec2],
) -> Real {
    let chunk = |(a, b): (&[Vec2], &[Vec2])| {
        a.iter().zip(b).fold(0.0, |m: Real, (x, r)| {
            let d = (*x - *r).length_squared();
            // NaN counts as infinitely far, so a broken state forces a rebuild, not a skip.
            // Neither d nor m is NaN at the comparison (m starts at 0 and only takes such
            // values) and neither is −0 (a sum of squares), so the larger one is `m.max(d)`
            // exactly, without the NaN case that `max` compiles to five extra instructions for
            if d.is_nan() {
                Real::INFINITY
            } else if d > m {
                d
            } else {
                m
            }
        })
    };
    match pool {
        Some(pool) => pool.install(|| {
            x.par_chunks(4 * PARTICLE_CHUNK)
                .zip(reference.par_chunks(4 * PARTICLE_CHUNK))
                .map(chunk)
                .reduce(|| 0.0, Real::max)
        }),
        None => x
            .chunks(4 * PARTICLE_CHUNK)
            .zip(reference.chunks(4 * PARTICLE_CHUNK))
            .map(chunk)
            .fold(0.0, Real::max),
    }
}
