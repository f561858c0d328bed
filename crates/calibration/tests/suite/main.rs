//! Every integration test of `mesodem-calibration` in one test binary: one build and one link, not
//! one per file. Each module is a former test file and names its tests `<module>::<test>`;
//! `cargo test -p mesodem-calibration --test suite <module>::` runs one module.

mod common;
mod decomposed_stages;
mod elastic_probe;
mod forward_threads;
mod lean_state;
mod stage_reuse;
