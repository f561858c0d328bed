//! Progress reporting of the long stages, behind a tiny trait so the library stays silent by
//! default ([`NoProgress`]) and a program can show bars ([`Bars`], indicatif).

use std::collections::HashMap;
use std::sync::Mutex;

use indicatif::{MultiProgress, ProgressBar, ProgressStyle};

/// Receives the progress of named stages (`"M20L30 flexure grid"`). Called from several
/// threads when stages run in parallel.
pub trait Progress: Sync {
    /// A stage of `total` units starts.
    fn begin(&self, stage: &str, total: u64);
    /// One unit of `stage` is done; `message` says what it gave.
    fn advance(&self, stage: &str, message: &str);
    /// `stage` is over.
    fn end(&self, stage: &str);
}

/// Reports nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;

impl Progress for NoProgress {
    fn begin(&self, _: &str, _: u64) {}
    fn advance(&self, _: &str, _: &str) {}
    fn end(&self, _: &str) {}
}

/// One indicatif bar per stage, stacked.
#[derive(Debug, Default)]
pub struct Bars {
    multi: MultiProgress,
    bars: Mutex<HashMap<String, ProgressBar>>,
}

impl Bars {
    /// No bars yet.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    fn with<F: FnOnce(&ProgressBar)>(&self, stage: &str, f: F) {
        if let Ok(map) = self.bars.lock() {
            if let Some(b) = map.get(stage) {
                f(b);
            }
        }
    }
}

impl Progress for Bars {
    fn begin(&self, stage: &str, total: u64) {
        let bar = self.multi.add(ProgressBar::new(total));
        let style = ProgressStyle::with_template(
            "{prefix:<32} [{elapsed_precise}] {bar:30} {pos}/{len} {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar());
        bar.set_style(style);
        bar.set_prefix(stage.to_string());
        bar.tick();
        if let Ok(mut map) = self.bars.lock() {
            map.insert(stage.to_string(), bar);
        }
    }

    fn advance(&self, stage: &str, message: &str) {
        self.with(stage, |b| {
            b.set_message(message.to_string());
            b.inc(1);
        });
    }

    fn end(&self, stage: &str) {
        self.with(stage, ProgressBar::finish);
    }
}
