//! Errors of the packing crate.

/// What can go wrong when building distributions, mixtures or specimens from user input.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PackingError {
    /// A parameter lies outside its admissible set (NaN and ±∞ included).
    #[error(transparent)]
    Invalid(#[from] mesodem_core::InvalidValue),
    /// A sieve curve has no points.
    #[error("the sieve curve is empty (it needs at least two points)")]
    EmptySieveCurve,
    /// Sieve sizes must increase strictly and the passing fraction must not decrease.
    #[error("sieve curve is not monotone at point {index}: size {size} m, passing {passing}")]
    NonMonotoneSieveCurve {
        /// Index of the offending point.
        index: usize,
        /// Its size (m).
        size: f64,
        /// Its passing fraction.
        passing: f64,
    },
    /// The last sieve point must pass everything (1, or 100 %).
    #[error("sieve curve must end at 100 % passing, ends at {passing}")]
    SieveCurveNotClosed {
        /// The last passing fraction.
        passing: f64,
    },
    /// Phase volume fractions must add up to one.
    #[error("phase volume fractions add up to {sum}, not 1")]
    FractionsDoNotSumToOne {
        /// Their sum.
        sum: f64,
    },
    /// The largest particle does not fit in the specimen.
    #[error("largest particle diameter {diameter} m does not fit the specimen (limit {limit} m)")]
    ParticleTooLarge {
        /// Largest diameter of the distribution (m).
        diameter: f64,
        /// Largest admissible diameter (m).
        limit: f64,
    },
    /// The requested solid fraction cannot be reached by the generator.
    #[error("solid fraction {requested} is not reachable; the largest reachable value is {max}")]
    UnreachableSolidFraction {
        /// Requested solid (area) fraction.
        requested: f64,
        /// Largest reachable value.
        max: f64,
    },
    /// A CSV file could not be parsed.
    #[error("line {line}: {message}")]
    Csv {
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A disk carved out of a specimen ([`crate::carve::carve_disk`]) keeps too little to test.
    #[error(
        "the disk of diameter {diameter} m keeps {particles} particles and {bonds} bonds; a disk specimen needs at least 3 particles and 1 bond"
    )]
    Carve {
        /// The disk's diameter (m).
        diameter: f64,
        /// Particles whose centres lie within it.
        particles: usize,
        /// Bonds among them.
        bonds: usize,
    },
    /// A tiling ([`crate::tiling::tile`]) needs at least one column and one row.
    #[error("a tiling needs at least one column and one row, got {columns} × {rows}")]
    EmptyTiling {
        /// Copies along x.
        columns: usize,
        /// Copies along y.
        rows: usize,
    },
    /// A tiled assembly would hold more particles than the 32-bit particle ids count.
    #[error(
        "{columns} × {rows} copies of {particles} particles exceed the {} particle ids",
        u32::MAX
    )]
    TilingTooLarge {
        /// Copies along x.
        columns: usize,
        /// Copies along y.
        rows: usize,
        /// Particles of one copy.
        particles: usize,
    },
    /// A specimen file is malformed or inconsistent.
    #[error("invalid specimen: {0}")]
    InvalidSpecimen(String),
    /// A signed binary specimen file of another container version.
    #[error(
        "{origin}: binary specimen format {found} is not the supported format {supported} (write it again as JSON with the version that made it)"
    )]
    SpecimenFormat {
        /// The file (or "binary specimen" for bytes).
        origin: String,
        /// The container version in the file.
        found: u32,
        /// The version this build reads ([`crate::specimen::SPECIMEN_BINARY_FORMAT`]).
        supported: u32,
    },
    /// Reading or writing a file failed.
    #[error("I/O error on {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// A contact-law parameter is invalid.
    #[error(transparent)]
    Contact(#[from] mesodem_contact::ContactError),
    /// The scene failed (divergence, no balance within the cycle cap, …).
    #[error("genesis stage '{stage}': {source}")]
    Scene {
        /// Genesis stage.
        stage: &'static str,
        /// The cause.
        source: mesodem_scene::SceneError,
    },
    /// An integrator parameter is invalid.
    #[error(transparent)]
    Integrator(#[from] mesodem_integrator::IntegratorError),
    /// A core value is invalid.
    #[error(transparent)]
    Core(#[from] mesodem_core::CoreError),
}
