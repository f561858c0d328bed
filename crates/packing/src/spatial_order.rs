//! Particle numbering along a space-filling curve: the scene's Morton order
//! ([`mesodem_scene::spatial_order`]), re-exported so genesis numbers its specimens the way a
//! scene orders its particles.

pub use mesodem_scene::spatial_order::morton_order;
