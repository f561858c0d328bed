//! The identity of one DEM run within a mixture's pipeline: its protocol, its strengths bit for
//! bit and, for a biaxial run, its confining stress. A run store files a finished run under it
//! ([`RunKey::stem`]); a run watcher keeps what it recorded of the run under it.

use mesodem_protocols::Protocol;
use mesodem_protocols::checkpoint::fnv1a64;

use crate::strengths::Strengths;

/// Which run of a mixture's pipeline (module doc). Two runs of one specimen and rig with the
/// same key are the same computation, so they give the same bits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct RunKey {
    protocol: Protocol,
    /// σ_t, c, φ as bits.
    strengths: [u64; 3],
    /// The confining stress's bits, biaxial runs only (one run per σ₃ at the same strengths).
    confining_stress: Option<u64>,
}

impl RunKey {
    /// The run of `protocol` at `s`; `confining_stress` (Pa) is part of a biaxial run's key
    /// and ignored for the other protocols.
    #[must_use]
    pub fn new(protocol: Protocol, s: &Strengths, confining_stress: f64) -> Self {
        Self {
            protocol,
            strengths: [
                s.tensile_strength.to_bits(),
                s.cohesion.to_bits(),
                s.friction_angle.to_bits(),
            ],
            confining_stress: (protocol == Protocol::Biaxial).then(|| confining_stress.to_bits()),
        }
    }

    /// The run's protocol.
    #[must_use]
    pub fn protocol(&self) -> Protocol {
        self.protocol
    }

    /// The run's strengths (bit for bit those it was made with).
    #[must_use]
    pub fn strengths(&self) -> Strengths {
        Strengths {
            tensile_strength: f64::from_bits(self.strengths[0]),
            cohesion: f64::from_bits(self.strengths[1]),
            friction_angle: f64::from_bits(self.strengths[2]),
        }
    }

    /// A file stem for the run: `<protocol>-<FNV-1a of the protocol and the strengths' bits,
    /// hex>`, and `-s3-<σ₃'s bits, hex>` for a biaxial run.
    #[must_use]
    pub fn stem(&self) -> String {
        let key = [
            self.protocol as u64,
            self.strengths[0],
            self.strengths[1],
            self.strengths[2],
        ];
        let bytes: Vec<u8> = key.iter().flat_map(|k| k.to_le_bytes()).collect();
        let stem = format!("{}-{:016x}", self.protocol.name(), fnv1a64(&bytes));
        match self.confining_stress {
            Some(sigma3) => format!("{stem}-s3-{sigma3:016x}"),
            None => stem,
        }
    }
}
