//! Every integration test of `mesodem-protocols` in one test binary: one build and one link, not
//! one per file. Each module is a former test file and names its tests `<module>::<test>`;
//! `cargo test -p mesodem-protocols --test suite <module>::` runs one module.

mod biaxial;
mod brazilian;
mod checkpoint;
mod checkpoint_kill;
mod common;
mod compression;
mod config;
mod decomposed_common;
mod decomposed_protocols;
mod decomposed_restart;
mod divergence;
mod flexure;
mod flexure_supports;
mod fracture_energy;
mod fuzz_readers;
mod observers;
mod servo_control;
mod stability;
mod tension;
mod trajectory_reuse;
mod trends;
