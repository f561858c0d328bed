//! Where a pipeline's DEM runs step when each runs on a scene decomposed over several ranks
//! (issue 30, `--ranks-per-run`): a [`RunRanks`] handed to a run context
//! ([`RunContext::ranks`](crate::RunContext::ranks)) makes every run of the context
//! [`run_protocol_decomposed`]. [`InProcessRanks`] steps each run on N in-process ranks
//! (threads of this process); `mesodem-runner` has the MPI run group, whose runs are
//! collective over ranks of other processes and so are made one at a time, in the same order
//! on every member ([`RunRanks::in_turn`]). A decomposed run gives the same bits on any number
//! of ranks, so the pipeline's results do not depend on N; they differ from those of plain
//! runs by rounding (the decomposed sums).

use mesodem_packing::GeneratedSpecimen;
use mesodem_protocols::{Protocol, ProtocolError};
use mesodem_scene::{SceneError, ThreadComm};

use crate::dem_runs::run_protocol_decomposed;
use crate::error::{CalibrationError, Result};
use crate::rig_configs::RigConfigs;
use crate::run_record::RunOutcome;
use crate::strengths::Strengths;

/// Makes the decomposed DEM runs of a run context (module doc). Called from the threads of
/// runs made in parallel unless [`RunRanks::in_turn`].
pub trait RunRanks: Sync {
    /// Ranks each run steps on.
    fn ranks_per_run(&self) -> usize;
    /// Whether the runs must be made one at a time, in the same order by every member of the
    /// run group (runs collective over other processes): the stages then make the runs they
    /// would make in parallel in turn, in their order.
    fn in_turn(&self) -> bool;
    /// The run of `protocol` on `specimen` at `s` with `settings`, decomposed
    /// ([`run_protocol_decomposed`]): the same outcome on every rank.
    fn run(
        &self,
        protocol: Protocol,
        specimen: &GeneratedSpecimen,
        s: &Strengths,
        settings: &RigConfigs,
    ) -> Result<RunOutcome>;
}

/// Each run on this many in-process ranks ([`ThreadComm`], one thread a rank), rank 0's
/// outcome kept (every rank has the same). Runs made in parallel each start their own ranks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct InProcessRanks {
    ranks: usize,
}

impl InProcessRanks {
    /// `ranks` in-process ranks a run; 0 is [`CalibrationError::Invalid`].
    pub fn new(ranks: usize) -> Result<Self> {
        mesodem_core::checks::at_least("ranks per run", ranks as f64, 1.0)?;
        Ok(Self { ranks })
    }
}

impl RunRanks for InProcessRanks {
    fn ranks_per_run(&self) -> usize {
        self.ranks
    }

    fn in_turn(&self) -> bool {
        false
    }

    fn run(
        &self,
        protocol: Protocol,
        specimen: &GeneratedSpecimen,
        s: &Strengths,
        settings: &RigConfigs,
    ) -> Result<RunOutcome> {
        let on_ranks = ThreadComm::run(self.ranks, |mut comm| {
            run_protocol_decomposed(protocol, specimen, s, settings, &mut comm)
        })
        .map_err(|e| CalibrationError::Protocol(ProtocolError::Scene(e)))?;
        on_ranks.into_iter().next().unwrap_or_else(|| {
            Err(CalibrationError::Protocol(ProtocolError::Scene(
                SceneError::Communication {
                    rank: 0,
                    message: format!("no in-process rank of {} ran the run", self.ranks),
                },
            )))
        })
    }
}
