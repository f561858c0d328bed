#![doc = include_str!("../README.md")]

pub mod body_force;
pub mod contact_store;
pub mod decomposition;
pub mod error;
pub mod force_pass;
pub mod loading;
pub mod neighbour_grid;
pub mod observer;
pub mod part_state;
pub mod particle_order;
pub mod scene;
pub mod spatial_order;
pub mod walls;

pub use body_force::{BodyForce, Gravity};
pub use contact_store::{ContactSlot, ContactStore, StoreState};
pub use decomposition::{DecomposedScene, RankComm, ThreadComm};
pub use error::SceneError;
pub use loading::{AppliedLoad, AppliedLoads, Grip, Grips, Loading, PointLoads};
pub use neighbour_grid::{NeighbourGrid, brute_force_pairs};
pub use observer::{Every, Observer, ObserverError};
pub use part_state::PartState;
pub use scene::{
    BalanceOutcome, BalanceParams, Crack, SCENE_STATE_FORMAT, Scene, SceneBuilder, SceneParams,
    SceneParts, SceneState, SceneStateOf, StepStats,
};
pub use spatial_order::morton_order;
pub use walls::{NoWallLaw, Wall, WallSet, WallShape, Walls, disk_arc, disk_segment};

/// Four-point flexure: beam between circular supports and punches (walls), gravity for seating.
pub type FlexureScene<L, WL = mesodem_contact::LinearLaw> = Scene<L, WallSet<WL>, Gravity, ()>;
/// Uniaxial compression between platens (walls), no gravity.
pub type CompressionScene<L, WL = mesodem_contact::LinearLaw> = Scene<L, WallSet<WL>, (), ()>;
/// Direct tension through particle grips, nothing else.
pub type TensionScene<L> = Scene<L, (), (), Grips>;
