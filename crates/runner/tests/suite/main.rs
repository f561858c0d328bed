//! Every integration test of `mesodem-runner` in one test binary: one build and one link, not
//! one per file. Each module is a former test file and names its tests `<module>::<test>`;
//! `cargo test -p mesodem-runner --test suite <module>::` runs one module.

mod common;
mod decomposed_pipelines;
mod fuzz_readers;
mod kill_and_resume;
mod multi_fidelity_pipeline;
mod paper_grid_over_ranks;
mod quick_pipeline;
mod resumed_report;
mod seed_ensemble;
mod servo_figures_from_toml;
mod sweep_over_ranks;
