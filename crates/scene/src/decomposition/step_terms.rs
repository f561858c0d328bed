//! One step's global figures on their way through the reduction: what each rank contributes
//! (exact sums, counts, the largest displacement, the lowest diverged particle), their byte
//! layout on the wire, and their merge, which is associative and commutative (so the ranks'
//! contributions may be merged in any order and give the same bits).

use mesodem_contact::ContactResponse;
use mesodem_core::Real;

use super::exact_sum::{EXACT_SUM_BYTES, ExactSum};

/// What the integrator's divergence report can name, by code (for the wire).
pub(super) const QUANTITIES: [&str; 11] = [
    "force.x",
    "force.y",
    "torque",
    "velocity.x",
    "velocity.y",
    "spin",
    "position.x",
    "position.y",
    "rotation",
    "step displacement",
    "unknown",
];

/// Exact sums in [`StepTerms`].
const SUMS: usize = 13;

/// The exact sums and counts of the contact responses one pass adds (on the pairs' owners of
/// record only).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct ResponseSums {
    stored: ExactSum,
    friction: ExactSum,
    breakage: ExactSum,
    force: ExactSum,
    active: u64,
    breaks: u64,
}

impl ResponseSums {
    /// Adds the response `r`: its stored and dissipated energies, its force magnitude, one
    /// active contact and its broken elements.
    pub(super) fn add(&mut self, r: &ContactResponse) {
        self.stored.add(r.stored_energy);
        self.friction.add(r.dissipated_friction);
        self.breakage.add(r.dissipated_breakage);
        self.force.add(r.force.length());
        self.active += 1;
        self.breaks += u64::from(r.events.count());
    }

    /// Adds the sums `o` (exact: the order of merges changes no bit).
    pub(super) fn merge(&mut self, o: &ResponseSums) {
        self.stored.merge(o.stored);
        self.friction.merge(o.friction);
        self.breakage.merge(o.breakage);
        self.force.merge(o.force);
        self.active += o.active;
        self.breaks += o.breaks;
    }
}

/// A rank's contributions to one step's global figures, then (merged over the ranks) the
/// figures themselves.
#[derive(Debug, Clone, Default)]
pub(super) struct StepTerms {
    pub(super) stored: ExactSum,
    pub(super) friction: ExactSum,
    pub(super) breakage: ExactSum,
    pub(super) contact_force: ExactSum,
    pub(super) kinetic_sync: ExactSum,
    pub(super) kinetic_half: ExactSum,
    pub(super) damping_q: ExactSum,
    pub(super) damping_p: ExactSum,
    pub(super) body_q: ExactSum,
    pub(super) body_p: ExactSum,
    pub(super) unbalanced: ExactSum,
    /// Work of the DOF constraints' reactions (trapezoid halves).
    pub(super) reaction_q: ExactSum,
    pub(super) reaction_p: ExactSum,
    pub(super) disk_active: u64,
    pub(super) wall_active: u64,
    pub(super) breaks: u64,
    pub(super) free: u64,
    /// Per wall: reaction force x, y and moment.
    pub(super) wall: Vec<[ExactSum; 3]>,
    /// Largest squared displacement since the last rebuild (m², ∞ for NaN).
    pub(super) max_d2: Real,
    /// The lowest global id that diverged: (id, code in [`QUANTITIES`], value).
    pub(super) diverged: Option<(u32, u8, Real)>,
}

impl StepTerms {
    fn sums_mut(&mut self) -> [&mut ExactSum; SUMS] {
        [
            &mut self.stored,
            &mut self.friction,
            &mut self.breakage,
            &mut self.contact_force,
            &mut self.kinetic_sync,
            &mut self.kinetic_half,
            &mut self.damping_q,
            &mut self.damping_p,
            &mut self.body_q,
            &mut self.body_p,
            &mut self.unbalanced,
            &mut self.reaction_q,
            &mut self.reaction_p,
        ]
    }

    /// Adds a pass's responses `s`: of disk–wall contacts when `walls`, else of disk–disk
    /// contacts.
    pub(super) fn add_responses(&mut self, s: &ResponseSums, walls: bool) {
        self.stored.merge(s.stored);
        self.friction.merge(s.friction);
        self.breakage.merge(s.breakage);
        self.contact_force.merge(s.force);
        match walls {
            true => self.wall_active += s.active,
            false => self.disk_active += s.active,
        }
        self.breaks += s.breaks;
    }

    pub(super) fn merge(&mut self, o: &StepTerms) {
        let theirs = o.clone().sums();
        for (a, b) in self.sums_mut().into_iter().zip(theirs) {
            a.merge(b);
        }
        self.disk_active += o.disk_active;
        self.wall_active += o.wall_active;
        self.breaks += o.breaks;
        self.free += o.free;
        if self.wall.len() < o.wall.len() {
            self.wall.resize(o.wall.len(), [ExactSum::ZERO; 3]);
        }
        for (a, b) in self.wall.iter_mut().zip(&o.wall) {
            for k in 0..3 {
                a[k].merge(b[k]);
            }
        }
        self.max_d2 = self.max_d2.max(o.max_d2);
        self.diverged = match (self.diverged, o.diverged) {
            (Some(a), Some(b)) => Some(if b.0 < a.0 { b } else { a }),
            (a, b) => a.or(b),
        };
    }

    fn sums(mut self) -> [ExactSum; SUMS] {
        self.sums_mut().map(|s| *s)
    }

    pub(super) fn to_bytes(&self) -> Vec<u8> {
        let mut b =
            Vec::with_capacity(SUMS * EXACT_SUM_BYTES + 64 + 3 * EXACT_SUM_BYTES * self.wall.len());
        for s in self.clone().sums() {
            s.to_bytes(&mut b);
        }
        for c in [self.disk_active, self.wall_active, self.breaks, self.free] {
            b.extend_from_slice(&c.to_le_bytes());
        }
        b.extend_from_slice(&self.max_d2.to_le_bytes());
        let (id, code, value) = self.diverged.unwrap_or((u32::MAX, u8::MAX, 0.0));
        b.extend_from_slice(&id.to_le_bytes());
        b.push(code);
        b.extend_from_slice(&value.to_le_bytes());
        b.extend_from_slice(&(self.wall.len() as u32).to_le_bytes());
        for w in &self.wall {
            for s in w {
                s.to_bytes(&mut b);
            }
        }
        b
    }

    pub(super) fn from_bytes(b: &[u8]) -> Option<Self> {
        let mut r = Reader { b, at: 0 };
        let mut t = StepTerms::default();
        for s in t.sums_mut() {
            *s = r.sum()?;
        }
        t.disk_active = r.word()?;
        t.wall_active = r.word()?;
        t.breaks = r.word()?;
        t.free = r.word()?;
        t.max_d2 = Real::from_bits(r.word()?);
        let id = u32::from_le_bytes(r.take(4)?.try_into().ok()?);
        let code = r.take(1)?[0];
        let value = Real::from_bits(r.word()?);
        t.diverged = (code != u8::MAX).then_some((id, code, value));
        let walls = u32::from_le_bytes(r.take(4)?.try_into().ok()?) as usize;
        for _ in 0..walls {
            t.wall.push([r.sum()?, r.sum()?, r.sum()?]);
        }
        Some(t)
    }
}

/// A cursor over received bytes.
struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        let s = self.b.get(self.at..self.at + n)?;
        self.at += n;
        Some(s)
    }

    fn sum(&mut self) -> Option<ExactSum> {
        ExactSum::from_bytes(self.take(EXACT_SUM_BYTES)?)
    }

    fn word(&mut self) -> Option<u64> {
        Some(u64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_terms_round_trip_and_merge_in_any_order() {
        // two walls, a displacement and a diverged particle
        let terms = |max_d2, diverged| StepTerms {
            wall: vec![[ExactSum::ZERO; 3]; 2],
            max_d2,
            diverged: Some(diverged),
            ..StepTerms::default()
        };
        let mut a = StepTerms {
            free: 4,
            ..terms(1e-12, (9, 3, 1.5))
        };
        a.stored.add(1e-9);
        a.wall[1][2].add(-0.25);
        let mut b = StepTerms {
            breaks: 3,
            ..terms(4e-12, (2, 9, 0.7))
        };
        b.stored.add(3.0);
        let back = StepTerms::from_bytes(&a.to_bytes()).unwrap();
        assert_eq!(back.to_bytes(), a.to_bytes());
        let (mut ab, mut ba) = (a.clone(), b.clone());
        ab.merge(&b);
        ba.merge(&a);
        assert_eq!(ab.to_bytes(), ba.to_bytes());
        assert_eq!(ab.diverged.map(|d| d.0), Some(2));
        assert!(StepTerms::from_bytes(&[0; 10]).is_none());
    }
}
