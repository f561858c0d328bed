//! What every stage's runs share ([`RunContext`]): the rig settings, where progress goes, the
//! store that keeps finished runs (a resumable pipeline), the watcher of the runs' loading
//! stages (the VTK frames), the stages' trajectory stores and the ranks of decomposed runs;
//! the one call that makes a run in it ([`RunContext::run`]), the one that makes several
//! ([`RunContext::map_runs`]) and the one that makes a lab test's run on its own rig
//! ([`RunContext::lab_run`]).

use mesodem_packing::GeneratedSpecimen;
use mesodem_protocols::Protocol;

use crate::dem_runs::{
    run_protocol, run_protocol_reusing, run_protocol_watched, run_protocol_with_reading_watched,
};
use crate::error::{CalibrationError, Result};
use crate::lab_rig::LabRig;
use crate::lab_runs::LabOutcome;
use crate::progress::Progress;
use crate::rig_configs::RigConfigs;
use crate::run_key::RunKey;
use crate::run_ranks::RunRanks;
use crate::run_record::{RunOutcome, RunRecord};
use crate::run_store::RunStore;
use crate::run_watch::{RunWatch, RunWatcher};
use crate::stage_reuse::StageStores;
use crate::strengths::Strengths;

/// What every stage's runs share (module doc).
#[derive(Clone, Copy)]
pub struct RunContext<'a> {
    /// Rig settings.
    pub settings: &'a RigConfigs,
    /// Progress receiver.
    pub progress: &'a dyn Progress,
    /// Where finished runs are kept and looked up ([`RunStore`], the ledger of
    /// `mesodem-runner`); `None`: every run is made afresh.
    pub store: Option<&'a dyn RunStore>,
    /// Watches the loading stage of every run made here ([`RunWatcher`]: the in-memory VTK
    /// frames of `mesodem-outputs`, so the accepted runs' series need no replay); `None`:
    /// runs are not watched.
    pub watcher: Option<&'a dyn RunWatcher>,
    /// The stages' trajectory stores ([`StageStores`](crate::StageStores)); `None`: every run from
    /// scratch. Watched runs are not served (their watch sees every step).
    pub reuse: Option<&'a StageStores>,
    /// The ranks every run steps on, decomposed ([`RunRanks`], `--ranks-per-run`); `None`:
    /// plain scenes. Decomposed runs are neither watched nor served by trajectory stores
    /// (a context with either is refused, [`CalibrationError::NotDecomposable`]).
    pub ranks: Option<&'a dyn RunRanks>,
}

impl<'a> RunContext<'a> {
    /// A context without a store, a watcher or trajectory reuse.
    #[must_use]
    pub fn new(settings: &'a RigConfigs, progress: &'a dyn Progress) -> Self {
        Self {
            settings,
            progress,
            store: None,
            watcher: None,
            reuse: None,
            ranks: None,
        }
    }

    /// `run(k, &items[k])` for every item, results in item order: in parallel (rayon), or
    /// one after the other when the context's ranks make their runs in turn
    /// ([`RunRanks::in_turn`]). Each run is the deterministic computation it would be alone,
    /// so the results are the same either way.
    pub fn map_runs<T: Sync, R: Send>(
        &self,
        items: &[T],
        run: impl Fn(usize, &T) -> R + Sync + Send,
    ) -> Vec<R> {
        use rayon::prelude::*;
        if self.ranks.is_some_and(|r| r.in_turn()) {
            items.iter().enumerate().map(|(k, x)| run(k, x)).collect()
        } else {
            items
                .par_iter()
                .enumerate()
                .map(|(k, x)| run(k, x))
                .collect()
        }
    }

    /// This context for the `k`-th of runs made in parallel: only the first is served by the
    /// trajectory stores (and records into them), so which run a store serves, and the
    /// steps it saves, do not depend on the threads' timing.
    #[must_use]
    pub fn served_if_first(&self, k: usize) -> Self {
        Self {
            reuse: if k == 0 { self.reuse } else { None },
            ..*self
        }
    }

    /// The key of the run of `protocol` at `s` in this context.
    #[must_use]
    pub fn key(&self, protocol: Protocol, s: &Strengths) -> RunKey {
        RunKey::new(protocol, s, self.settings.biaxial.confining_stress)
    }

    /// Runs `protocol` on `specimen` at `s` ([`run_protocol`](crate::run_protocol)), watched by
    /// the watcher, or takes it from the store ([`RunStore::run`]: the same outcome, bit for
    /// bit); with ranks, decomposed over them ([`RunRanks::run`]; the store keeps and serves
    /// those runs the same way). A context with ranks and a watcher or trajectory stores is
    /// [`CalibrationError::NotDecomposable`].
    pub fn run(
        &self,
        protocol: Protocol,
        specimen: &GeneratedSpecimen,
        s: &Strengths,
    ) -> Result<RunOutcome> {
        let key = self.key(protocol, s);
        if self.ranks.is_some() {
            let refused = |what| Err(CalibrationError::NotDecomposable { what });
            if self.watcher.is_some() {
                return refused("watching runs (VTK frames)");
            }
            if self.reuse.is_some() {
                return refused("trajectory reuse");
            }
        }
        let make = |settings: &RigConfigs, watched: bool| {
            if let Some(ranks) = self.ranks {
                return ranks.run(protocol, specimen, s, settings);
            }
            match (self.reuse, self.watcher.filter(|_| watched)) {
                (_, Some(w)) => {
                    let mut watch = w.watch(&key);
                    run_protocol_watched(protocol, specimen, s, settings, Some(watch.as_mut()))
                }
                (Some(stores), None) => {
                    run_protocol_reusing(protocol, specimen, s, settings, stores)
                }
                (None, None) => run_protocol(protocol, specimen, s, settings),
            }
        };
        match self.store {
            // a run continued from its checkpoint has no frames before it: it is not
            // watched, and its series is a replay
            Some(store) => store.run(&key, &mut |checkpoint, continued| {
                let settings = match checkpoint {
                    Some(ck) => self.settings.with_checkpoint(protocol, ck),
                    None => self.settings.clone(),
                };
                make(&settings, !continued)
            }),
            None => make(self.settings, true),
        }
    }

    /// Runs `rig`'s protocol on `specimen` at `s` on the lab rig `rig` (this context's rig
    /// changed by [`LabRig::rig`]) with its reading ([`run_protocol_with_reading_watched`]),
    /// or takes both from the store ([`RunStore::lab_run`] under this run's key on `rig`,
    /// [`RunKey::with_lab_rig`]: the same outcome and reading, bit for bit). The run is
    /// watched by the watcher under that key, as [`Self::run`]'s are (not when continued
    /// from a checkpoint: its series is a replay), and not served by the trajectory stores.
    /// A context with ranks is [`CalibrationError::NotDecomposable`] (the lab tests are not
    /// decomposed yet).
    pub fn lab_run(
        &self,
        rig: LabRig,
        specimen: &GeneratedSpecimen,
        s: &Strengths,
    ) -> Result<LabOutcome> {
        if self.ranks.is_some() {
            return Err(CalibrationError::NotDecomposable {
                what: "the lab tests' runs on their own rigs",
            });
        }
        let protocol = rig.protocol();
        let settings = rig.rig(self.settings);
        let key = self.key(protocol, s).with_lab_rig(rig);
        let make = |settings: &RigConfigs, watched: bool| {
            let mut watch = self.watcher.filter(|_| watched).map(|w| w.watch(&key));
            let watch = watch.as_mut().map(|w| w.as_mut() as &mut dyn RunWatch);
            let (outcome, reading) =
                run_protocol_with_reading_watched(protocol, specimen, s, settings, watch)?;
            match reading {
                Some(reading) if reading.rig() == rig => Ok(LabOutcome { outcome, reading }),
                _ => Err(CalibrationError::MissingInput {
                    stage: "lab tests",
                    what: "the reading of its run (a tension run, a compression run under the servo)",
                }),
            }
        };
        match self.store {
            Some(store) => store.lab_run(&key, &mut |checkpoint, continued| match checkpoint {
                Some(ck) => make(&settings.with_checkpoint(protocol, ck), !continued),
                None => make(&settings, !continued),
            }),
            None => make(&settings, true),
        }
    }

    /// Tells the watcher that the run of `record` in this context is held no more (module
    /// doc of [`RunWatcher`](crate::RunWatcher)); nothing without a watcher.
    pub fn forget(&self, record: &RunRecord) {
        if let Some(w) = self.watcher {
            w.forget(&self.key(record.protocol, &record.strengths));
        }
    }

    /// Forgets every run of `runs` but the one `kept` is the record of (the stage's answer;
    /// [`Self::forget`]).
    pub fn keep_only<'r>(&self, runs: impl IntoIterator<Item = &'r RunRecord>, kept: &RunRecord) {
        let kept = self.key(kept.protocol, &kept.strengths);
        for r in runs {
            if self.key(r.protocol, &r.strengths) != kept {
                self.forget(r);
            }
        }
    }
}
