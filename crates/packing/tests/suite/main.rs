//! Every integration test of `mesodem-packing` in one test binary: one build and one link, not
//! one per file. Each module is a former test file and names its tests `<module>::<test>`;
//! `cargo test -p mesodem-packing --test suite <module>::` runs one module.

mod binary_specimen_format;
mod corrupt_joint_states;
mod fuzz_readers;
mod genesis;
mod tiling;
