//! The identity of one DEM run within a mixture's pipeline: its protocol, its strengths bit for
//! bit, for a biaxial run its confining stress and, for a lab test on another rig than the
//! pipeline's, that rig ([`LabRig`]). A run store files a finished run under it
//! ([`RunKey::stem`]); a run watcher keeps what it recorded of the run under it.

use mesodem_protocols::Protocol;
use mesodem_protocols::checkpoint::fnv1a64;

use crate::lab_rig::LabRig;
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
    /// The lab rig of a run on another rig than the pipeline's (the tension into the
    /// softening branch, the servo compression at the calibrated strengths, which share
    /// protocol and strengths with the pipeline's own runs); `None` for every other run.
    lab_rig: Option<LabRig>,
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
            lab_rig: None,
        }
    }

    /// This run on the lab rig `rig` (a key of its own, [`Self::stem`]).
    #[must_use]
    pub fn with_lab_rig(self, rig: LabRig) -> Self {
        Self {
            lab_rig: Some(rig),
            ..self
        }
    }

    /// The run's lab rig; `None` on the pipeline's rig.
    #[must_use]
    pub fn lab_rig(&self) -> Option<LabRig> {
        self.lab_rig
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
    /// hex>`, `-s3-<σ₃'s bits, hex>` for a biaxial run and `-<rig>` for a run on a lab rig
    /// ([`LabRig::tag`]: `-softening`, `-servo`). The stems of the runs on the pipeline's rig
    /// are those of the keys before the lab rigs (a ledger written then is resumed).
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
        let stem = match self.confining_stress {
            Some(sigma3) => format!("{stem}-s3-{sigma3:016x}"),
            None => stem,
        };
        match self.lab_rig {
            Some(rig) => format!("{stem}-{}", rig.tag()),
            None => stem,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stems of runs on the pipeline's rig are the ledger's names before the lab rigs:
    /// those of `paper --lab-tests` at Standard scale (47958fb, M20L30's calibrated
    /// strengths as its summary.json gives them, exact under serde_json's float_roundtrip),
    /// so a resume of that folder finds them; a lab rig's run has a key and a stem of its own.
    #[test]
    fn stems_on_the_pipeline_rig_do_not_move_and_lab_rigs_have_their_own() {
        let s = Strengths {
            tensile_strength: 13878280.988549702,
            cohesion: 124436739.41954724,
            friction_angle: 9.119516167390685e-10,
        };
        let tension = RunKey::new(Protocol::Tension, &s, 0.0);
        assert_eq!(tension.stem(), "tension-85b13a0b915e1ee7");
        assert_eq!(
            RunKey::new(Protocol::Brazilian, &s, 10e6).stem(),
            "brazilian-39aa23f743f70f86"
        );
        assert_eq!(
            RunKey::new(Protocol::Biaxial, &s, 10e6).stem(),
            "biaxial-2ba8d4da7b9e3eb1-s3-416312d000000000"
        );
        assert_eq!(
            RunKey::new(Protocol::Biaxial, &s, 0.0).stem(),
            "biaxial-2ba8d4da7b9e3eb1-s3-0000000000000000"
        );
        let soft = tension.with_lab_rig(LabRig::Softening);
        assert_eq!(soft.stem(), "tension-85b13a0b915e1ee7-softening");
        assert_ne!(soft, tension);
        assert_eq!(
            (soft.lab_rig(), tension.lab_rig()),
            (Some(LabRig::Softening), None)
        );
        assert_eq!(soft.strengths(), s);
        let compression = RunKey::new(Protocol::Compression, &s, 0.0);
        let servo = compression.with_lab_rig(LabRig::ServoCompression);
        assert_eq!(servo.stem(), format!("{}-servo", compression.stem()));
    }
}
