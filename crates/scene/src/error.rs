//! Errors of the scene crate.

use mesodem_core::{CoreError, InvalidValue, ParticleId, WallId};
use mesodem_integrator::IntegratorError;

/// What can go wrong when building or running a scene.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SceneError {
    /// A parameter lies outside its admissible set (NaN and ±∞ included).
    #[error(transparent)]
    Invalid(#[from] InvalidValue),
    /// The run diverged: a non-finite value, a particle moving more than its guard distance in
    /// one step, or runaway kinetic energy.
    #[error("diverged at step {step}, particle {}: {quantity} = {value}", particle.0)]
    Diverged {
        /// Step at which it was detected.
        step: u64,
        /// The lowest-index particle concerned (for kinetic energy: the one with the most).
        particle: ParticleId,
        /// What ran away.
        quantity: &'static str,
        /// Its value.
        value: f64,
    },
    /// The balanced-state solve reached its cycle cap.
    #[error("not balanced after {cycles} cycles: ratio {ratio} > tolerance {tol}")]
    NotBalanced {
        /// Cycles run.
        cycles: u64,
        /// Last balanced ratio.
        ratio: f64,
        /// Requested tolerance.
        tol: f64,
    },
    /// A particle id does not exist.
    #[error("particle {} does not exist (scene holds {count})", particle.0)]
    UnknownParticle {
        /// The id given.
        particle: ParticleId,
        /// Number of particles.
        count: usize,
    },
    /// A wall id does not exist.
    #[error("wall {} does not exist (scene holds {count})", wall.0)]
    UnknownWall {
        /// The id given.
        wall: WallId,
        /// Number of walls.
        count: usize,
    },
    /// The store would exceed the 32-bit index range.
    #[error("too many {what}: {count} (limit {limit})")]
    TooMany {
        /// What overflowed.
        what: &'static str,
        /// How many were requested.
        count: usize,
        /// The limit.
        limit: usize,
    },
    /// The rayon thread pool could not be built.
    #[error("cannot build a thread pool with {threads} threads: {message}")]
    ThreadPool {
        /// Requested thread count.
        threads: usize,
        /// rayon's message.
        message: String,
    },
    /// An observer failed.
    #[error("observer failed at step {step}: {message}")]
    Observer {
        /// Step at which it failed.
        step: u64,
        /// Its message.
        message: String,
    },
    /// A snapshot was written in another layout version.
    #[error("scene snapshot format {found} is not the supported format {supported}")]
    SnapshotFormat {
        /// Version found in the snapshot.
        found: u32,
        /// Version this build reads.
        supported: u32,
    },
    /// A snapshot does not belong to this scene: a count or a fixed parameter differs.
    #[error(
        "scene snapshot does not match the scene: {what} is {snapshot} in the snapshot, {scene} in the scene"
    )]
    SnapshotMismatch {
        /// What differs (`"particle count"`, `"skin"`, …).
        what: &'static str,
        /// Its value in the snapshot.
        snapshot: f64,
        /// Its value in the scene.
        scene: f64,
    },
    /// A snapshot is internally inconsistent (corrupt or built by hand).
    #[error("invalid scene snapshot: {what} (entry {index})")]
    InvalidSnapshot {
        /// What is wrong.
        what: &'static str,
        /// The offending entry (particle, pair, wall, …).
        index: usize,
    },
    /// A decomposed run was asked for a rank count it cannot use (docs/scale-out.md,
    /// "Decomposition").
    #[error("{ranks} rank(s) refused: {reason} (limit {limit})")]
    RankCount {
        /// The rank count given.
        ranks: usize,
        /// The limit it breaks.
        limit: usize,
        /// Which limit: at least one rank, at most one per particle, the communicator's size.
        reason: &'static str,
    },
    /// A slab of the decomposition would own no particle.
    #[error("slab {rank} of {ranks} holds no particle (each needs at least 1)")]
    EmptySlab {
        /// The slab (its rank).
        rank: usize,
        /// Number of slabs.
        ranks: usize,
    },
    /// An interior slab is narrower than the farthest a contact can reach across it, so a
    /// ghost would have to come from beyond the neighbouring rank.
    #[error(
        "slab {rank} is {width} m wide, narrower than the contact reach {needed} m (2 R_max + range + skin)"
    )]
    SlabTooNarrow {
        /// The slab (its rank).
        rank: usize,
        /// Its width (m).
        width: f64,
        /// The reach it must exceed (m).
        needed: f64,
    },
    /// A cell grid of a shape a decomposition cannot use (docs/scale-out.md,
    /// "Decomposition").
    #[error("a {columns} × {rows} cell grid refused: {reason} (limit {limit})")]
    CellGrid {
        /// Its columns.
        columns: usize,
        /// Its rows.
        rows: usize,
        /// The limit it breaks.
        limit: usize,
        /// Which limit: at least one column and one row, one cell per rank of the
        /// communicator.
        reason: &'static str,
    },
    /// A cell grid written in another form than `PxXPy` (two whole numbers joined by `x`,
    /// e.g. `2x2`: [`crate::decomposition::CellGrid`]'s `FromStr`).
    #[error("cell grid {text:?} refused: write it PxXPy, columns by rows, e.g. 2x2")]
    CellGridSyntax {
        /// The text given.
        text: String,
    },
    /// A cell of the decomposition would own no particle.
    #[error(
        "cell {rank} (column {column}, row {row}) of the {columns} × {rows} grid holds no particle (each needs at least 1)"
    )]
    EmptyCell {
        /// The cell (its rank).
        rank: usize,
        /// Its column.
        column: usize,
        /// Its row.
        row: usize,
        /// Columns of the grid.
        columns: usize,
        /// Rows of the grid.
        rows: usize,
    },
    /// An interior column of cells is narrower, or an interior row lower, than the farthest a
    /// contact can reach across it, so a ghost would have to come from beyond the
    /// neighbouring cells.
    #[error(
        "{line} {index} of the cell grid is {width} m across, narrower than the contact reach {needed} m (2 R_max + range + skin)"
    )]
    CellTooNarrow {
        /// `"column"` (its width along x) or `"row"` (its height along y).
        line: &'static str,
        /// The column or row.
        index: usize,
        /// Its width or height (m).
        width: f64,
        /// The reach it must exceed (m).
        needed: f64,
    },
    /// A particle moved past a whole slab or cell between two neighbour rebuilds.
    #[error(
        "particle {particle} would migrate from rank {from} to rank {to}: only to a neighbour (face or corner)"
    )]
    MigrationTooFar {
        /// Its global id.
        particle: u32,
        /// The rank that owned it.
        from: usize,
        /// The rank its centre now lies in.
        to: usize,
    },
    /// A contact holding a state lost its partner: the partner is neither owned by this rank
    /// nor among its ghosts after a rebuild (the ghost-layer rule was broken).
    #[error(
        "rank {rank}: the contact of particles {particle} and {partner} holds a state but particle {partner} is not on this rank"
    )]
    GhostMissing {
        /// The rank.
        rank: usize,
        /// The particle this rank owns.
        particle: u32,
        /// The missing partner.
        partner: u32,
    },
    /// A rank could not send or receive a message, or received one it cannot read.
    #[error("rank {rank}: communication failed: {message}")]
    Communication {
        /// The rank that noticed.
        rank: usize,
        /// What went wrong.
        message: String,
    },
    /// A part of the scene the decomposed step does not handle yet.
    #[error("the decomposed step does not handle {what} yet")]
    Unsupported {
        /// What (`"DOF constraints"`, …).
        what: &'static str,
    },
    /// An integrator value was rejected.
    #[error(transparent)]
    Integrator {
        /// The integrator error.
        #[from]
        source: IntegratorError,
    },
    /// A core value was rejected.
    #[error(transparent)]
    Core {
        /// The core error.
        #[from]
        source: CoreError,
    },
}

impl SceneError {
    /// `Ok` when a snapshot holds as many of `what` (`snapshot`) as the scene (`scene`), a
    /// [`SceneError::SnapshotMismatch`] naming both counts otherwise.
    pub(crate) fn check_count(
        what: &'static str,
        snapshot: usize,
        scene: usize,
    ) -> Result<(), SceneError> {
        if snapshot == scene {
            Ok(())
        } else {
            Err(SceneError::SnapshotMismatch {
                what,
                snapshot: snapshot as f64,
                scene: scene as f64,
            })
        }
    }
}
