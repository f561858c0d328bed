//! mesodem-scene: empty member; filled by a later issue (see ARCHITECTURE.md).
