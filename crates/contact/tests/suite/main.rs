//! Every integration test of `mesodem-contact` in one test binary: one build and one link, not
//! one per file. Each module is a former test file and names its tests `<module>::<test>`;
//! `cargo test -p mesodem-contact --test suite <module>::` runs one module.

mod analytic;
mod broken_joint_persistence;
mod capacity;
mod extreme;
mod interface_strength;
mod linear;
mod parameters;
mod properties;
mod stored_state_format;
