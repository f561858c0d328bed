//! The store cut into chunks for the integrator: a mutable view of a run of particles, the
//! iterator over the fixed-size chunks in index order, and the partial sums of one chunk.
//! Folding the chunks' sums in index order makes a parallel integration bitwise equal to a
//! sequential one, whatever thread ran which chunk.

use mesodem_core::{Particles, Real, Vec2};

use crate::StepSums;

/// Particles per chunk of the integrator. [`Integrator::step`] folds the sums of consecutive
/// chunks in index order, then adds the constrained particles in id order; a caller that runs
/// [`Integrator::step_free_chunk`] in parallel on the same chunks and folds in the same order
/// gets bitwise the same result.
///
/// [`Integrator::step`]: crate::Integrator::step
/// [`Integrator::step_free_chunk`]: crate::Integrator::step_free_chunk
pub const INTEGRATOR_CHUNK: usize = 2048;

/// Mutable view of particles `offset .. offset + position.len()` for one integration task.
#[derive(Debug)]
pub struct ParticleChunk<'a> {
    /// Global index of the first particle.
    pub offset: usize,
    /// Positions (advanced).
    pub position: &'a mut [Vec2],
    /// Half-step velocities (advanced).
    pub velocity: &'a mut [Vec2],
    /// Rotations (advanced).
    pub rotation: &'a mut [Real],
    /// Half-step spins (advanced).
    pub spin: &'a mut [Real],
    /// Resultant forces (read).
    pub force: &'a [Vec2],
    /// Resultant torques (read).
    pub torque: &'a [Real],
    /// Masses.
    pub mass: &'a [Real],
    /// Moments of inertia.
    pub inertia: &'a [Real],
    /// Radii (divergence guard).
    pub radius: &'a [Real],
}

impl<'a> ParticleChunk<'a> {
    /// The whole store as one chunk.
    pub fn whole(p: &'a mut Particles) -> Self {
        let n = p.position.len();
        Self::prefix(p, n)
    }

    /// The first `n` particles of the store (n ≤ its length) as one chunk.
    pub fn prefix(p: &'a mut Particles, n: usize) -> Self {
        Self {
            offset: 0,
            position: &mut p.position[..n],
            velocity: &mut p.velocity[..n],
            rotation: &mut p.rotation[..n],
            spin: &mut p.spin[..n],
            force: &p.force[..n],
            torque: &p.torque[..n],
            mass: &p.mass[..n],
            inertia: &p.inertia[..n],
            radius: &p.radius[..n],
        }
    }

    /// The store cut into chunks of [`INTEGRATOR_CHUNK`] particles, in index order (the last
    /// one shorter): the one chunk loop of [`Integrator::step`](crate::Integrator::step), and
    /// of a caller that runs the same chunks in parallel and folds their sums in the same
    /// order.
    pub fn chunks(p: &'a mut Particles) -> ParticleChunks<'a> {
        Self::whole(p).into_chunks(INTEGRATOR_CHUNK)
    }

    /// This chunk cut into chunks of `size` particles (size > 0), in index order (the last one
    /// shorter).
    pub fn into_chunks(self, size: usize) -> ParticleChunks<'a> {
        assert!(size > 0, "chunks of no particles");
        ParticleChunks { rest: self, size }
    }

    /// Particles `a..b` of this chunk (a ≤ b ≤ len) as a chunk of their own, every array cut
    /// to the same length b − a.
    #[inline(always)]
    pub(crate) fn range(&mut self, a: usize, b: usize) -> ParticleChunk<'_> {
        ParticleChunk {
            offset: self.offset + a,
            position: &mut self.position[a..b],
            velocity: &mut self.velocity[a..b],
            rotation: &mut self.rotation[a..b],
            spin: &mut self.spin[a..b],
            force: &self.force[a..b],
            torque: &self.torque[a..b],
            mass: &self.mass[a..b],
            inertia: &self.inertia[a..b],
            radius: &self.radius[a..b],
        }
    }

    /// Cuts off the first `k` particles (k ≤ len) as a chunk; `self` keeps the rest.
    fn split_off_front(&mut self, k: usize) -> Self {
        let (position, x) = std::mem::take(&mut self.position).split_at_mut(k);
        let (velocity, v) = std::mem::take(&mut self.velocity).split_at_mut(k);
        let (rotation, r) = std::mem::take(&mut self.rotation).split_at_mut(k);
        let (spin, w) = std::mem::take(&mut self.spin).split_at_mut(k);
        let (force, f) = self.force.split_at(k);
        let (torque, t) = self.torque.split_at(k);
        let (mass, m) = self.mass.split_at(k);
        let (inertia, i) = self.inertia.split_at(k);
        let (radius, rr) = self.radius.split_at(k);
        let head = Self {
            offset: self.offset,
            position,
            velocity,
            rotation,
            spin,
            force,
            torque,
            mass,
            inertia,
            radius,
        };
        *self = Self {
            offset: self.offset + k,
            position: x,
            velocity: v,
            rotation: r,
            spin: w,
            force: f,
            torque: t,
            mass: m,
            inertia: i,
            radius: rr,
        };
        head
    }
}

/// Iterator over the fixed-size chunks of a store, in index order ([`ParticleChunk::chunks`],
/// [`ParticleChunk::into_chunks`]).
#[derive(Debug)]
pub struct ParticleChunks<'a> {
    rest: ParticleChunk<'a>,
    size: usize,
}

impl<'a> Iterator for ParticleChunks<'a> {
    type Item = ParticleChunk<'a>;

    fn next(&mut self) -> Option<ParticleChunk<'a>> {
        let left = self.rest.position.len();
        if left == 0 {
            return None;
        }
        let k = self.size.min(left);
        Some(self.rest.split_off_front(k))
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let n = self.rest.position.len().div_ceil(self.size);
        (n, Some(n))
    }
}

impl ExactSizeIterator for ParticleChunks<'_> {}

/// Sums of one chunk plus the divergence flag.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PartialSums {
    /// The sums.
    pub sums: StepSums,
    /// A guard check failed somewhere in the chunk.
    pub diverged: bool,
}

impl PartialSums {
    /// Adds `o` (fold chunks in a fixed order for reproducible sums).
    pub fn add(&mut self, o: &PartialSums) {
        let (s, t) = (&mut self.sums, &o.sums);
        s.kinetic_sync += t.kinetic_sync;
        s.kinetic_half += t.kinetic_half;
        s.damping += t.damping;
        s.reaction += t.reaction;
        s.body += t.body;
        s.unbalanced += t.unbalanced;
        s.free += t.free;
        self.diverged |= o.diverged;
    }
}
