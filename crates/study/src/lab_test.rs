//! The test a study is about, configured for one setting, and what it is run on.

use mesodem_contact::ContactLaw;
use mesodem_packing::Specimen;
use mesodem_protocols::{
    CompressionConfig, FlexureConfig, Measurements, Protocol, ProtocolError, SavableLaw,
    TensionConfig, run_compression, run_flexure, run_tension,
};
use serde::{Deserialize, Serialize};

use crate::KnobValues;

/// A protocol with its base configuration; the sweep overrides the time-step safety, the
/// loading damping, the loading velocity and the sampling interval of each run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum LabTest {
    /// Four-point flexure (seating settings, beam geometry and step cap kept).
    Flexure(FlexureConfig),
    /// Uniaxial compression.
    Compression(CompressionConfig),
    /// Direct tension.
    Tension(TensionConfig),
}

impl LabTest {
    /// Which protocol.
    #[must_use]
    pub fn protocol(&self) -> Protocol {
        match self {
            LabTest::Flexure(_) => Protocol::Flexure,
            LabTest::Compression(_) => Protocol::Compression,
            LabTest::Tension(_) => Protocol::Tension,
        }
    }

    /// The configuration of a run at `s`, sampling every `sample_every` steps; the loading
    /// velocity is `s.velocity_factor` × [`Protocol::paper_velocity`].
    #[must_use]
    pub fn configured(&self, s: &KnobValues, sample_every: u64) -> LabTest {
        let v = self.protocol().paper_velocity() * s.velocity_factor;
        let mut t = self.clone();
        let run = match &mut t {
            LabTest::Flexure(c) => {
                c.punch_velocity = v;
                &mut c.run
            }
            LabTest::Compression(c) => {
                c.platen_velocity = v;
                &mut c.run
            }
            LabTest::Tension(c) => {
                c.grip_velocity = v;
                &mut c.run
            }
        };
        run.time_step_safety = s.time_step_safety;
        run.damping = s.damping;
        run.time_step = None;
        run.sample_every = sample_every.max(1);
        t
    }

    /// Runs the test on `case`: its measurements and the seating cycles (flexure; 0 otherwise).
    pub(crate) fn run<L, WL, P>(
        &self,
        case: &Case<L, WL, P>,
    ) -> Result<(Measurements, u64), ProtocolError>
    where
        L: SavableLaw + Clone,
        WL: SavableLaw + Clone,
    {
        let (sp, law, wl) = (&case.specimen, case.law.clone(), case.wall_law.clone());
        Ok(match self {
            LabTest::Flexure(c) => {
                let r = run_flexure(sp, law, wl, c)?;
                (r.measurements, r.seating.cycles)
            }
            LabTest::Compression(c) => (run_compression(sp, law, wl, c)?.measurements, 0),
            LabTest::Tension(c) => (run_tension(sp, law, c)?.measurements, 0),
        })
    }
}

/// What one setting is run on: the specimen, its law and the law of walls (unused by tension).
#[derive(Debug, Clone)]
pub struct Case<L: ContactLaw, WL, P = ()> {
    /// The specimen.
    pub specimen: Specimen<L::State, P>,
    /// Its contact law.
    pub law: L,
    /// Law of the particle–wall contacts (platens, supports, punches).
    pub wall_law: WL,
}
