#![doc = include_str!("../README.md")]

pub mod deformability;
pub mod error;
pub mod flat_joint;
pub mod kinematics;
pub mod law;
pub mod linear;
pub mod material;
pub mod response;
pub mod rig;
#[cfg(feature = "proptest-support")]
pub mod strategies;
pub mod strength_witness;

pub use deformability::{
    DeformabilityEstimate, ElasticProps, PhaseTable, estimate_deformability, stiffness_per_area,
};
pub use error::ContactError;
pub use flat_joint::{
    Bonding, ElementForce, FlatJoint, FlatJointParams, FlatJointState, Installation, MAX_ELEMENTS,
    ShearAfterBreak, faces_engaged,
};
pub use kinematics::{ContactKinematics, DiskArrays, DiskState, FALLBACK_NORMAL, SecondBody};
pub use law::{ContactLaw, InstallBond};
pub use linear::{LinearLaw, LinearParams, LinearState, LinearStiffness};
pub use material::{FlatJointedMaterial, MaterialContact};
pub use response::{BreakEvents, BreakMode, ContactResponse, ContactStiffness};
pub use rig::{MotionStep, PairRig};
pub use strength_witness::{
    DecisionRange, Decisions, JointStrengths, StrengthWitness, WITNESS_MARGIN,
};
