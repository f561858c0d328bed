//! mesodem facade.
pub use mesodem_core as core;
