//! Typed ids for particles, walls and contacts at API edges.

use serde::{Deserialize, Serialize};

macro_rules! typed_id {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
        #[serde(transparent)]
        pub struct $name(pub u32);

        impl $name {
            /// The index into the owning store.
            #[inline]
            #[must_use]
            pub fn index(self) -> usize {
                self.0 as usize
            }
        }
    };
}

typed_id!(
    /// Index of a particle in [`crate::Particles`].
    ParticleId
);
typed_id!(
    /// Index of a wall in a scene's wall set.
    WallId
);
typed_id!(
    /// Index of a contact in a scene's contact store.
    ContactId
);
