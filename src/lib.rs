#![doc = include_str!("../README.md")]
//!
//! The facade re-exports each crate behind a feature of the same name (all on by default but
//! `mpi`; `default-features = false` and a list such as `features = ["contact"]` keep only
//! what a program uses).

pub use mesodem_core as core;

#[cfg(feature = "contact")]
pub use mesodem_contact as contact;

#[cfg(feature = "integrator")]
pub use mesodem_integrator as integrator;

#[cfg(feature = "indentation")]
pub use mesodem_indentation as indentation;

#[cfg(feature = "scene")]
pub use mesodem_scene as scene;

#[cfg(feature = "packing")]
pub use mesodem_packing as packing;

#[cfg(feature = "protocols")]
pub use mesodem_protocols as protocols;

#[cfg(feature = "study")]
pub use mesodem_study as study;

#[cfg(feature = "calibration")]
pub use mesodem_calibration as calibration;

#[cfg(feature = "outputs")]
pub use mesodem_outputs as outputs;

#[cfg(feature = "runner")]
pub use mesodem_runner as runner;

#[cfg(feature = "yield-design")]
pub use mesodem_yield_design as yield_design;
