//! A specimen: everything needed to start (or restart) a test on a packed, jointed assembly —
//! particles, contacts with their law states, the bounding box, and a record of how it was
//! made. Saved as JSON (readable) or as compact binary (a signed, versioned header and a postcard
//! payload, [`SPECIMEN_MAGIC`], [`SPECIMEN_BINARY_FORMAT`]); loading validates it.

use std::path::Path;

use mesodem_contact::MaterialContact;
use mesodem_core::{Particles, Real, Vec2};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::PackingError;

/// Signature of a binary specimen file (its first 8 bytes).
pub const SPECIMEN_MAGIC: [u8; 8] = *b"MESOSPEC";

/// Version of the binary specimen container this build writes and reads: 2 (postcard behind
/// [`SPECIMEN_MAGIC`]). Binary format 1 (mesodem 0.1) was bincode without a signature; such a
/// file is refused as [`PackingError::InvalidSpecimen`] with a message that says so, and a
/// signed file of another version as [`PackingError::SpecimenFormat`]. JSON files are not
/// affected (their layout is [`SPECIMEN_FORMAT`]).
pub const SPECIMEN_BINARY_FORMAT: u32 = 2;

/// Version of the specimen layout (the `format` field, JSON and binary payload alike) written
/// by this crate.
pub const SPECIMEN_FORMAT: u32 = 1;

/// A specimen's provenance record, checked whenever a specimen is loaded (a record read from
/// a file is as untrusted as the particles it describes).
pub trait Provenance {
    /// Checks the record; the error names the field and what it must be.
    fn validate(&self) -> Result<(), PackingError>;
}

/// No record: nothing to check.
impl Provenance for () {
    fn validate(&self) -> Result<(), PackingError> {
        Ok(())
    }
}

/// One contact of a specimen: the particle indices (i < j) and the law state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpecimenContact<S> {
    /// Index of body 1.
    pub i: u32,
    /// Index of body 2.
    pub j: u32,
    /// Contact-law state (for the flat-jointed material: linear contact or flat joint).
    pub state: S,
}

/// A packed specimen with its contact states `S` and a provenance record `P` (the generator's
/// parameters and seed).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Specimen<S, P = ()> {
    /// File layout version ([`SPECIMEN_FORMAT`]).
    pub format: u32,
    /// The particles (positions, radii, masses, phases; velocities as saved).
    pub particles: Particles,
    /// Contacts sorted by (i, j).
    pub contacts: Vec<SpecimenContact<S>>,
    /// Lower-left corner of the specimen's nominal outline (m).
    pub min: Vec2,
    /// Upper-right corner of the specimen's nominal outline (m).
    pub max: Vec2,
    /// How it was made (parameters, seed, measured statistics).
    pub provenance: P,
}

impl<S, P> Specimen<S, P> {
    /// Width of the nominal outline (m).
    #[must_use]
    pub fn width(&self) -> Real {
        self.max.x - self.min.x
    }

    /// Height of the nominal outline (m).
    #[must_use]
    pub fn height(&self) -> Real {
        self.max.y - self.min.y
    }

    /// The same specimen with another provenance (e.g. `()` to drop a genesis record).
    #[must_use]
    pub fn with_provenance<Q>(self, provenance: Q) -> Specimen<S, Q> {
        Specimen {
            format: self.format,
            particles: self.particles,
            contacts: self.contacts,
            min: self.min,
            max: self.max,
            provenance,
        }
    }

    /// Checks the layout version, the outline, the particle arrays and the contact indices
    /// (in range, i < j, strictly increasing pairs).
    pub fn validate(&self) -> Result<(), PackingError> {
        let bad = |message: String| Err(PackingError::InvalidSpecimen(message));
        if self.format != SPECIMEN_FORMAT {
            return bad(format!(
                "format {} is not the supported format {SPECIMEN_FORMAT}",
                self.format
            ));
        }
        if !(self.min.is_finite()
            && self.max.is_finite()
            && self.max.x > self.min.x
            && self.max.y > self.min.y)
        {
            return bad(format!(
                "outline {:?}–{:?} is empty or not finite",
                self.min, self.max
            ));
        }
        let p = &self.particles;
        if !p.is_consistent() {
            return bad("particle arrays differ in length or hold non-finite values".into());
        }
        if !(p.thickness.is_finite() && p.thickness > 0.0) {
            return bad(format!("thickness {} must be finite and > 0", p.thickness));
        }
        for k in 0..p.len() {
            if !(p.radius[k] > 0.0 && p.mass[k] > 0.0 && p.inertia[k] > 0.0) {
                return bad(format!(
                    "particle {k} has a non-positive radius, mass or inertia"
                ));
            }
        }
        let n = p.len() as u64;
        let mut last: Option<(u32, u32)> = None;
        for (k, c) in self.contacts.iter().enumerate() {
            if u64::from(c.j) >= n || c.i >= c.j {
                return bad(format!(
                    "contact {k} joins particles {} and {} (count {n}; need i < j < count)",
                    c.i, c.j
                ));
            }
            if last.is_some_and(|l| l >= (c.i, c.j)) {
                return bad(format!(
                    "contact {k} ({}, {}) is out of order or repeated",
                    c.i, c.j
                ));
            }
            last = Some((c.i, c.j));
        }
        Ok(())
    }
}

impl<S: Serialize + DeserializeOwned, P: Serialize + DeserializeOwned + Provenance> Specimen<S, P> {
    /// Writes the specimen as pretty JSON to `path` (via a temporary file and a rename, so an
    /// interrupted write never leaves a truncated file).
    pub fn save_json(&self, path: &Path) -> Result<(), PackingError> {
        let text = serde_json::to_vec_pretty(self)
            .map_err(|e| PackingError::InvalidSpecimen(e.to_string()))?;
        write_atomic_named(path, &text)
    }

    /// Reads and validates a JSON specimen (layout, particles, contacts and the provenance
    /// record, [`Provenance::validate`]).
    pub fn load_json(path: &Path) -> Result<Self, PackingError> {
        Self::decode_json(&read(path)?, &path.display().to_string())
    }

    /// Parses and validates a JSON specimen from `bytes` (any bytes: malformed input is an
    /// error, never a panic).
    pub fn from_json_bytes(bytes: &[u8]) -> Result<Self, PackingError> {
        Self::decode_json(bytes, "specimen JSON")
    }

    fn decode_json(bytes: &[u8], origin: &str) -> Result<Self, PackingError> {
        let s: Self = serde_json::from_slice(bytes)
            .map_err(|e| PackingError::InvalidSpecimen(format!("{origin}: {e}")))?;
        s.validate_loaded(origin)?;
        Ok(s)
    }

    /// [`Specimen::validate`] and the record's [`Provenance::validate`], the message prefixed
    /// with where the specimen came from.
    /// A loaded file that fails validation is [`PackingError::InvalidSpecimen`] naming the
    /// file, whatever the check that refused it (a genesis record's out-of-range setting is
    /// a damaged file here, not a caller's bad argument).
    fn validate_loaded(&self, origin: &str) -> Result<(), PackingError> {
        self.validate()
            .and_then(|()| self.provenance.validate())
            .map_err(|e| match e {
                PackingError::InvalidSpecimen(m) => {
                    PackingError::InvalidSpecimen(format!("{origin}: {m}"))
                }
                other => PackingError::InvalidSpecimen(format!("{origin}: {other}")),
            })
    }

    /// The specimen as binary file bytes: [`SPECIMEN_MAGIC`] (8 bytes),
    /// [`SPECIMEN_BINARY_FORMAT`] (u32 little-endian), then the specimen in postcard (serde; f64 verbatim, integers as
    /// varints).
    pub fn to_binary_bytes(&self) -> Result<Vec<u8>, PackingError> {
        let payload =
            postcard::to_stdvec(self).map_err(|e| PackingError::InvalidSpecimen(e.to_string()))?;
        let mut out = Vec::with_capacity(12 + payload.len());
        out.extend_from_slice(&SPECIMEN_MAGIC);
        out.extend_from_slice(&SPECIMEN_BINARY_FORMAT.to_le_bytes());
        out.extend_from_slice(&payload);
        Ok(out)
    }

    /// Writes the specimen as compact binary ([`Specimen::to_binary_bytes`]), via a temporary
    /// file and a rename.
    pub fn save_binary(&self, path: &Path) -> Result<(), PackingError> {
        write_atomic_named(path, &self.to_binary_bytes()?)
    }

    /// Reads and validates a binary specimen. A signed file of another container version is
    /// [`PackingError::SpecimenFormat`]; a file without the signature (binary format 1 of
    /// mesodem 0.1, or not a specimen) or with a corrupted payload is
    /// [`PackingError::InvalidSpecimen`], never an allocation failure (sequence lengths are
    /// bounded by the bytes present).
    pub fn load_binary(path: &Path) -> Result<Self, PackingError> {
        Self::decode_binary(&read(path)?, &path.display().to_string())
    }

    /// Decodes and validates a binary specimen from `bytes` (see [`Specimen::load_binary`]).
    pub fn from_binary_bytes(bytes: &[u8]) -> Result<Self, PackingError> {
        Self::decode_binary(bytes, "binary specimen")
    }

    fn decode_binary(bytes: &[u8], origin: &str) -> Result<Self, PackingError> {
        if bytes.len() < 12 || bytes[..8] != SPECIMEN_MAGIC {
            return Err(PackingError::InvalidSpecimen(format!(
                "{origin}: no binary specimen signature; binary format 1 (mesodem 0.1, bincode, \
                 unsigned) is no longer read: load such a file with mesodem 0.1 and save it as JSON"
            )));
        }
        let mut version = [0u8; 4];
        version.copy_from_slice(&bytes[8..12]);
        let found = u32::from_le_bytes(version);
        if found != SPECIMEN_BINARY_FORMAT {
            return Err(PackingError::SpecimenFormat {
                origin: origin.to_string(),
                found,
                supported: SPECIMEN_BINARY_FORMAT,
            });
        }
        let (s, _rest): (Self, &[u8]) = postcard::take_from_bytes(&bytes[12..])
            .map_err(|e| PackingError::InvalidSpecimen(format!("{origin}: {e}")))?;
        s.validate_loaded(origin)?;
        Ok(s)
    }
}

fn read(path: &Path) -> Result<Vec<u8>, PackingError> {
    std::fs::read(path).map_err(|source| PackingError::Io {
        path: path.display().to_string(),
        source,
    })
}

/// [`mesodem_core::write_atomic`] (temporary file next to `path`, synced, renamed over it,
/// folder synced) with an error that names the file: a [`PackingError::Io`] with `path`.
fn write_atomic_named(path: &Path, bytes: &[u8]) -> Result<(), PackingError> {
    mesodem_core::write_atomic(path, bytes).map_err(|source| PackingError::Io {
        path: path.display().to_string(),
        source,
    })
}

impl<P: Clone> Specimen<MaterialContact, P> {
    /// The specimen restricted to its largest cluster of particles connected by flat joints
    /// ([`largest_joint_cluster`]), bounds and provenance kept.
    #[must_use]
    pub fn largest_joint_cluster(&self) -> Self {
        let (particles, contacts) = largest_joint_cluster(&self.particles, &self.contacts);
        Self {
            format: self.format,
            particles,
            contacts,
            min: self.min,
            max: self.max,
            provenance: self.provenance.clone(),
        }
    }
}

/// The particles of the largest cluster connected by flat joints with at least one bonded
/// element (union–find over the joint graph, O(N + C·α(N)), Tarjan 1975; ties: the cluster
/// holding the lowest index), and the contacts among them re-indexed in the same (i, j) order.
/// Particle order is kept, so the result is deterministic. A genesis leaves floaters (no joint)
/// and, in small specimens, jointed islands that nothing holds; PFC practice is to delete them
/// before a test. The number removed is `particles.len()` minus the kept count.
#[must_use]
pub fn largest_joint_cluster(
    particles: &Particles,
    contacts: &[SpecimenContact<MaterialContact>],
) -> (Particles, Vec<SpecimenContact<MaterialContact>>) {
    fn root(parent: &mut [usize], mut k: usize) -> usize {
        while parent[k] != k {
            parent[k] = parent[parent[k]];
            k = parent[k];
        }
        k
    }
    let n = particles.len();
    let mut parent: Vec<usize> = (0..n).collect();
    for c in contacts {
        if let MaterialContact::Joint(joint) = &c.state
            && joint.bonded != 0
        {
            let (a, b) = (
                root(&mut parent, c.i as usize),
                root(&mut parent, c.j as usize),
            );
            parent[a.max(b)] = a.min(b);
        }
    }
    let mut size = vec![0usize; n];
    for k in 0..n {
        size[root(&mut parent, k)] += 1;
    }
    let best = (0..n).max_by_key(|&k| (size[k], std::cmp::Reverse(k)));
    let mut index = vec![u32::MAX; n];
    let mut kept = Particles::new(particles.thickness);
    for (k, slot) in index.iter_mut().enumerate() {
        if Some(root(&mut parent, k)) != best {
            continue;
        }
        // a valid specimen's indices fit u32 (its contacts store them so)
        *slot = kept.len() as u32;
        kept.position.push(particles.position[k]);
        kept.velocity.push(particles.velocity[k]);
        kept.rotation.push(particles.rotation[k]);
        kept.spin.push(particles.spin[k]);
        kept.radius.push(particles.radius[k]);
        kept.mass.push(particles.mass[k]);
        kept.inertia.push(particles.inertia[k]);
        kept.phase.push(particles.phase[k]);
        kept.force.push(particles.force[k]);
        kept.torque.push(particles.torque[k]);
    }
    let contacts = contacts
        .iter()
        .filter(|c| index[c.i as usize] != u32::MAX && index[c.j as usize] != u32::MAX)
        .map(|c| SpecimenContact {
            i: index[c.i as usize],
            j: index[c.j as usize],
            state: c.state,
        })
        .collect();
    (kept, contacts)
}
