//! mesodem-integrator: empty member; filled by a later issue (see ARCHITECTURE.md).
