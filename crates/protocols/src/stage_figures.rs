//! The figures of a protocol's stage before loading: flexure's seating under gravity and the
//! biaxial test's confinement to σ₃. A result reports them and a checkpoint of the loading
//! stage carries them. Plain serde structs.

use serde::{Deserialize, Serialize};

/// Seating stage figures.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Seating {
    /// Cycles run.
    pub cycles: u64,
    /// Final balanced ratio.
    pub ratio: f64,
    /// Support reactions after seating (N), which carry the beam's weight.
    pub support_reactions: [f64; 2],
}

/// The confinement stage's figures (also the stage a checkpoint carries).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Confinement {
    /// Steps the stage took (0 at σ₃ = 0).
    pub steps: u64,
    /// Stresses on the `[bottom, top, left, right]` walls at its end (Pa).
    pub wall_stresses: [f64; 4],
    /// Balanced ratio at its end.
    pub balanced_ratio: f64,
    /// Platen separation H₀ at the start of loading (m).
    pub height: f64,
    /// Side-wall separation W₀ at the start of loading (m).
    pub width: f64,
}
