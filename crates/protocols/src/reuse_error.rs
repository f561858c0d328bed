//! Invalid use of a trajectory store: the typed error of exact trajectory reuse (module
//! [`crate::trajectory_store`]).

/// Invalid use of a [`TrajectoryStore`](crate::TrajectoryStore).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ReuseError {
    /// The run is not of the family the store serves.
    #[error(
        "the trajectory store serves another run family (fingerprint {expected:#018x}, this run {found:#018x}): only the strengths may differ"
    )]
    OtherFamily {
        /// The store's family.
        expected: u64,
        /// This run's.
        found: u64,
    },
    /// A snapshot cadence of zero steps, or a store of no trajectories.
    #[error("trajectory store: {what} must be at least 1")]
    Empty {
        /// `"every_steps"` or `"trajectories"`.
        what: &'static str,
    },
    /// The run's family could not be serialised for its fingerprint.
    #[error("cannot fingerprint the run family: {message}")]
    Fingerprint {
        /// The serialiser's message.
        message: String,
    },
    /// The store changed between the check for a restart and the restart.
    #[error("the trajectory store lost the restart it offered")]
    LostRestart,
    /// The scene was not witnessing its decisions when the run asked for them.
    #[error("the scene does not witness its strength-dependent decisions")]
    NotWitnessed,
}
