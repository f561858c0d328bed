#![doc = include_str!("../README.md")]

pub mod kinematics;
pub mod law;
pub mod response;

pub use kinematics::{ContactKinematics, DiskState, FALLBACK_NORMAL, SecondBody};
pub use law::ContactLaw;
pub use response::{BreakEvents, BreakMode, ContactResponse, ContactStiffness};
