//! The messages of a decomposed run, as bytes.
//!
//! * Every step, a ghost's moving state: position, velocity, rotation and spin, six `f64`
//!   little-endian (48 bytes, docs/scale-out.md, "Ghost layers and their width"), in the order
//!   of the sender's ghost list, which the receiver learnt at the last rebuild.
//! * At a rebuild, whole particles ([`ParticleRecord`]: their integrator state and fixed
//!   properties) and the contacts that travel with migrants ([`Migrants`]), encoded with
//!   postcard (serde; every `f64` as its 8 bytes, so a copy is bitwise).

use mesodem_core::{Particles, Phase, Real, Vec2};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::SceneError;

/// Bytes of one ghost's state in the per-step exchange.
pub(crate) const GHOST_STATE_BYTES: usize = 48;

/// One particle as it travels: its global id, state, fixed properties and last resultant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct ParticleRecord {
    pub gid: u32,
    pub position: Vec2,
    pub velocity: Vec2,
    pub rotation: Real,
    pub spin: Real,
    pub radius: Real,
    pub mass: Real,
    pub inertia: Real,
    pub phase: Phase,
    pub force: Vec2,
    pub torque: Real,
}

impl ParticleRecord {
    /// Particle `i` of `p`, global id `gid`.
    pub fn of(p: &Particles, i: usize, gid: u32) -> Self {
        Self {
            gid,
            position: p.position[i],
            velocity: p.velocity[i],
            rotation: p.rotation[i],
            spin: p.spin[i],
            radius: p.radius[i],
            mass: p.mass[i],
            inertia: p.inertia[i],
            phase: p.phase[i],
            force: p.force[i],
            torque: p.torque[i],
        }
    }

    /// Appends the particle to `p` (no checks: it came from a valid store).
    pub fn push_to(&self, p: &mut Particles) {
        p.position.push(self.position);
        p.velocity.push(self.velocity);
        p.rotation.push(self.rotation);
        p.spin.push(self.spin);
        p.radius.push(self.radius);
        p.mass.push(self.mass);
        p.inertia.push(self.inertia);
        p.phase.push(self.phase);
        p.force.push(self.force);
        p.torque.push(self.torque);
    }
}

/// What a rank sends a neighbour at a rebuild: the particles whose centres moved into the
/// neighbour's slab or cell, every disk–disk contact holding a state that involves one of
/// them (`(body 1, body 2, state)`, global ids, body 1 the smaller), the new owners of those
/// contacts' members as the sender places them (`(global id, rank)`, from their centres) and
/// the particles' disk–wall contacts (`(particle, wall, state)`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct Migrants<S, WS> {
    pub particles: Vec<ParticleRecord>,
    pub contacts: Vec<(u32, u32, S)>,
    pub owners: Vec<(u32, u32)>,
    pub wall_contacts: Vec<(u32, u32, WS)>,
}

/// The encoding of `value`.
pub(crate) fn encode<T: Serialize>(rank: usize, value: &T) -> Result<Vec<u8>, SceneError> {
    postcard::to_allocvec(value).map_err(|e| SceneError::Communication {
        rank,
        message: format!("cannot encode a message: {e}"),
    })
}

/// The value `bytes` encode.
pub(crate) fn decode<T: DeserializeOwned>(rank: usize, bytes: &[u8]) -> Result<T, SceneError> {
    postcard::from_bytes(bytes).map_err(|e| SceneError::Communication {
        rank,
        message: format!("cannot read a message: {e}"),
    })
}

/// Appends the moving state of particle `i` of `p` to `out`.
#[inline]
pub(crate) fn pack_ghost_state(p: &Particles, i: usize, out: &mut Vec<u8>) {
    for v in [
        p.position[i].x,
        p.position[i].y,
        p.velocity[i].x,
        p.velocity[i].y,
        p.rotation[i],
        p.spin[i],
    ] {
        out.extend_from_slice(&v.to_le_bytes());
    }
}

/// Writes one ghost's state (`GHOST_STATE_BYTES` bytes) into particle `i` of `p`.
#[inline]
pub(crate) fn unpack_ghost_state(bytes: &[u8], p: &mut Particles, i: usize) {
    let mut w = bytes
        .chunks_exact(8)
        .map(|b| Real::from_le_bytes(b.try_into().unwrap_or([0; 8])));
    let mut next = || w.next().unwrap_or(Real::NAN);
    p.position[i] = Vec2::new(next(), next());
    p.velocity[i] = Vec2::new(next(), next());
    p.rotation[i] = next();
    p.spin[i] = next();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ghost_states_and_records_are_copied_bitwise() {
        let mut p = Particles::new(1.0);
        p.push_disk(Vec2::new(0.1, -0.2), 1e-3, 2500.0, Phase::Aggregate)
            .unwrap();
        p.velocity[0] = Vec2::new(1.0 / 3.0, -0.0);
        p.spin[0] = f64::MIN_POSITIVE;
        p.rotation[0] = -1e300;
        let mut b = Vec::new();
        pack_ghost_state(&p, 0, &mut b);
        assert_eq!(b.len(), GHOST_STATE_BYTES);
        let mut q = p.clone();
        q.position[0] = Vec2::ZERO;
        q.velocity[0] = Vec2::ZERO;
        unpack_ghost_state(&b, &mut q, 0);
        assert_eq!(format!("{p:?}"), format!("{q:?}"));
        assert_eq!(q.velocity[0].y.to_bits(), (-0.0f64).to_bits());
        let r = ParticleRecord::of(&p, 0, 7);
        let back: ParticleRecord = decode(0, &encode(0, &r).unwrap()).unwrap();
        assert_eq!(format!("{r:?}"), format!("{back:?}"));
        assert!(decode::<ParticleRecord>(0, &[1, 2]).is_err());
    }
}
