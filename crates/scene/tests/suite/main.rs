//! Every integration test of `mesodem-scene` in one test binary: one build and one link, not
//! one per file. Each module is a former test file and names its tests `<module>::<test>`;
//! `cargo test -p mesodem-scene --test suite <module>::` runs one module.

mod chain_wave;
mod common;
mod decomposed_cells;
mod decomposed_loading;
mod decomposition;
mod determinism;
mod neighbour_grid;
mod oscillator;
mod part_defaults;
mod parts;
mod snapshot;
mod spatial_order;
