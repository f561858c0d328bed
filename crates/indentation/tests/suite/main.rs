//! Every integration test of `mesodem-indentation` in one test binary: one build and one link, not
//! one per file. Each module is a former test file and names its tests `<module>::<test>`;
//! `cargo test -p mesodem-indentation --test suite <module>::` runs one module.

mod arbitrary_input;
mod fuzz_readers;
mod gaussian_mixture;
mod grid_analysis;
mod homogenisation;
mod inversion;
mod oliver_pharr;
mod quality;
mod readers;
mod repeated_segment_labels;
mod vendor_layouts;
