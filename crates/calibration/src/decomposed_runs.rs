//! One DEM test run of the calibration on a decomposed scene (issue 30, `--ranks-per-run`):
//! the protocol of [`crate::run_protocol`] with the same specimen, law and rig settings, run
//! by `mesodem_protocols::decomposed_loading` over the ranks of a communicator. Every rank of
//! the run gets the same outcome, whatever their count.

use mesodem_contact::{FlatJointedMaterial, MaterialContact};
use mesodem_packing::{GenesisRecord, Specimen};
use mesodem_protocols::{
    Protocol, ProtocolError, run_compression_decomposed, run_flexure_decomposed,
    run_tension_decomposed,
};
use mesodem_scene::{RankComm, SceneError};

use crate::dem_runs::ProtocolRun;
use crate::error::Result;
use crate::last_particles::LastParticles;
use crate::run_reading::{RunReading, SofteningReading};
use crate::run_record::RunOutcome;
use crate::servo_reading::ServoReading;
use crate::specimens::wall_law;

impl ProtocolRun<'_> {
    /// The protocol call on `body` with `law` over the ranks of `comm` (collective), its
    /// outcome without the expected error and its reading (the servo's of a compression run,
    /// [`ServoReading::of`]; the softening reading of a tension run,
    /// [`SofteningReading::of`]); the gathered final particles go to `ends`.
    pub(crate) fn on_decomposed<const N: usize>(
        &self,
        body: &Specimen<MaterialContact<N>, GenesisRecord>,
        law: FlatJointedMaterial<N>,
        comm: &mut dyn RankComm,
        ends: &mut LastParticles,
    ) -> Result<(RunOutcome, Option<RunReading>)> {
        let (settings, base) = (self.settings, self.base);
        let n = body.particles.len();
        match self.protocol {
            Protocol::Flexure => {
                let walls = wall_law(base, settings.support_friction)?;
                let r = run_flexure_decomposed(body, law, walls, &settings.flexure, comm)?;
                ends.last = Some(r.state.particles);
                let r = r.result;
                self.finish(n, r.measurements, &r.curve, r.seating.cycles)
                    .map(|o| (o, None))
            }
            Protocol::Compression => {
                let walls = wall_law(base, settings.platen_friction)?;
                let r = run_compression_decomposed(body, law, walls, &settings.compression, comm)?;
                ends.last = Some(r.state.particles);
                let r = r.result;
                let servo = ServoReading::of(&r).map(|s| RunReading::Servo(Box::new(s)));
                self.finish(n, r.measurements, &r.curve, 0).map(|mut o| {
                    o.record.region_modulus = r.region_modulus;
                    o.record.poisson_ratio = r.poisson_ratio;
                    (o, servo)
                })
            }
            Protocol::Tension => {
                let r = run_tension_decomposed(body, law, &settings.tension, comm)?;
                ends.last = Some(r.state.particles);
                let r = r.result;
                let reading = RunReading::Softening(SofteningReading::of(&r));
                self.finish(n, r.measurements, &r.curve, 0)
                    .map(|o| (o, Some(reading)))
            }
            Protocol::Brazilian | Protocol::Biaxial => {
                Err(ProtocolError::Scene(SceneError::Unsupported {
                    what: "the Brazilian and biaxial tests on a decomposed scene",
                })
                .into())
            }
        }
    }
}
