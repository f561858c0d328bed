//! Exact trajectory reuse across the runs of a stage (issue 27, point 2).
//!
//! A stage's root finder runs one protocol on one specimen at successive strengths. Each
//! protocol keeps a [`TrajectoryStore`] ([`mesodem_protocols::trajectory_store`]): a run
//! restarts from the latest snapshot of an earlier run before which no strength-dependent
//! decision would have gone otherwise under its strengths, bit for bit the run from scratch,
//! so no number of the pipeline changes. What the stores saved is reported per stage as the
//! loading steps not recomputed over the loading steps of all the stage's runs
//! ([`StageReuse`]).
//!
//! Runs made in parallel (the flexure bracket's two ends, the paper grid) are served only in
//! their first run ([`crate::RunContext::served_if_first`]); the others run from
//! scratch and record nothing, so the saved steps do not depend on the threads' timing. A store
//! is taken for the length of a run; a run that finds it taken (not the case in the pipeline's
//! stages) runs from scratch.

use std::sync::Mutex;

use mesodem_protocols::{ReuseTotals, TrajectoryStore};
use serde::{Deserialize, Serialize};

use crate::error::{CalibrationError, Result};
use mesodem_protocols::Protocol;

/// Snapshot cadence and store size of the pipeline's trajectory reuse (a run setting: it
/// changes no result).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ReuseSettings {
    /// Loading steps between snapshots; 0 turns reuse off.
    pub every_steps: u64,
    /// Trajectories kept per protocol, each of at most
    /// [`mesodem_protocols::trajectory_store::MAX_STOPS`] snapshots, in memory.
    pub trajectories: usize,
}

impl Default for ReuseSettings {
    /// A snapshot every 2,000 loading steps, the last two runs kept.
    fn default() -> Self {
        Self {
            every_steps: 2_000,
            trajectories: 2,
        }
    }
}

/// Loading steps reused per stage: flexure (stage b), compression (stage c), tension (the
/// prediction at the calibrated strengths).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct StageReuse {
    /// Flexure runs.
    pub flexure: ReuseTotals,
    /// Compression runs.
    pub compression: ReuseTotals,
    /// Tension runs.
    pub tension: ReuseTotals,
}

/// One protocol's store (absent while a run holds it) and its totals.
struct Slot {
    protocol: Protocol,
    store: Option<TrajectoryStore>,
    totals: ReuseTotals,
}

/// The trajectory stores of a pipeline's stages, one per protocol (module docs).
pub struct StageStores {
    settings: ReuseSettings,
    slots: Mutex<Vec<Slot>>,
}

impl StageStores {
    /// Stores with `settings`; `None` when `settings.every_steps` is 0 (reuse off).
    pub fn new(settings: ReuseSettings) -> Result<Option<Self>> {
        if settings.every_steps == 0 {
            return Ok(None);
        }
        // checked here once: every store is made with these settings
        TrajectoryStore::new(settings.every_steps, settings.trajectories)
            .map_err(|e| CalibrationError::Protocol(e.into()))?;
        Ok(Some(Self {
            settings,
            slots: Mutex::new(Vec::new()),
        }))
    }

    fn slots(&self) -> std::sync::MutexGuard<'_, Vec<Slot>> {
        // a run that panicked while holding the lock left the slots consistent (they are
        // only swapped whole)
        self.slots
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// The store of `protocol` for one run, `None` while another run holds it.
    pub fn take(&self, protocol: Protocol) -> Option<TrajectoryStore> {
        let mut slots = self.slots();
        match slots.iter_mut().find(|s| s.protocol == protocol) {
            Some(s) => s.store.take(),
            None => {
                slots.push(Slot {
                    protocol,
                    store: None,
                    totals: ReuseTotals::default(),
                });
                // the settings were checked in `new`
                TrajectoryStore::new(self.settings.every_steps, self.settings.trajectories).ok()
            }
        }
    }

    /// Hands back the store of `protocol` (if the run held it) and counts the run when it
    /// finished: `(loading steps, reused steps)`.
    pub fn finish(
        &self,
        protocol: Protocol,
        store: Option<TrajectoryStore>,
        run: Option<(u64, u64)>,
    ) {
        let mut slots = self.slots();
        if let Some(s) = slots.iter_mut().find(|s| s.protocol == protocol) {
            if store.is_some() {
                s.store = store;
            }
            if let Some((steps, reused)) = run {
                s.totals = s.totals.with_run(steps, reused);
            }
        }
    }

    /// The totals of `protocol`'s runs so far.
    #[must_use]
    pub fn totals(&self, protocol: Protocol) -> ReuseTotals {
        self.slots()
            .iter()
            .find(|s| s.protocol == protocol)
            .map_or_else(ReuseTotals::default, |s| s.totals)
    }

    /// The totals of the three calibration stages.
    #[must_use]
    pub fn stages(&self) -> StageReuse {
        StageReuse {
            flexure: self.totals(Protocol::Flexure),
            compression: self.totals(Protocol::Compression),
            tension: self.totals(Protocol::Tension),
        }
    }
}
