//! Material phases of the meso-structure.

use serde::{Deserialize, Serialize};

/// The phase a particle represents. The paper's specimens are two-phase: cement paste and
/// aggregate (65 % / 35 % by volume).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub enum Phase {
    /// Cement paste (the enlarged numerical paste particles).
    #[default]
    Paste,
    /// Fine or coarse aggregate.
    Aggregate,
}

impl Phase {
    /// Both phases, in a fixed order (paste first).
    pub const ALL: [Phase; 2] = [Phase::Paste, Phase::Aggregate];

    /// Small integer code for file formats (paste 0, aggregate 1).
    #[must_use]
    pub fn code(self) -> u8 {
        match self {
            Phase::Paste => 0,
            Phase::Aggregate => 1,
        }
    }
}
