#![doc = include_str!("../README.md")]

pub mod carve;
pub mod error;
pub mod genesis;
pub mod sampling;
pub mod size_distribution;

pub use carve::{carve_disk, is_bonded_joint};
pub use error::PackingError;
pub use sampling::{
    NumberTable, SamplingBasis, ks_distance_by_number, ks_distance_by_volume, sample_diameters,
};
pub use size_distribution::{SieveCurve, SizeDistribution};
pub mod mixture;
pub mod presets;
pub mod spatial_order;
pub mod specimen;
pub mod tiling;

pub use genesis::{
    DEFAULT_INSTALLATION_GAP, GapReference, GeneratedSpecimen, GenesisOutcome, GenesisParams,
    GenesisRecord, InstallationGap, generate, joints_per_particle, paste_median_diameter,
};
pub use mixture::{Mixture, PhaseSpec};
pub use presets::{Geometry, Paste, SpecimenScale, SpecimenShape, paper_mixture};
pub use specimen::{
    Provenance, SPECIMEN_BINARY_FORMAT, SPECIMEN_FORMAT, SPECIMEN_MAGIC, Specimen, SpecimenContact,
    largest_joint_cluster,
};
pub use tiling::{Tiling, tile};
