//! Shared helpers of the runner tests.
#![allow(dead_code)]

use mesodem_outputs::RunMeta;

/// The metadata of a test run: command and version `"test"`, one thread, one rank, 1 s.
pub fn test_meta() -> RunMeta {
    RunMeta {
        command: "test".into(),
        threads: 1,
        ranks: 1,
        wall_seconds: 1.0,
        version: "test".into(),
        notes: Vec::new(),
    }
}
