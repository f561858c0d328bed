//! Progress reporting of the long stages, behind a tiny trait so the library stays silent by
//! default ([`NoProgress`]) and a program can show bars on a terminal or plain lines in a log
//! (`mesodem-runner`'s `Bars` and `Lines`).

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
