//! A scene whose whole state a checkpoint or a trajectory snapshot holds.

use mesodem_scene::{PartState, SceneError, SceneParts, SceneStateOf};
use serde::Serialize;
use serde::de::DeserializeOwned;

/// A scene whose complete state a checkpoint holds: walls and loading with a saved state
/// ([`PartState`]), the scene state serde. Every scene of the three protocols is one.
pub(crate) trait SavedScene: SceneParts {
    /// The saved state ([`mesodem_scene::SceneState`]).
    type State: Serialize + DeserializeOwned;
    /// The scene's state now ([`mesodem_scene::Scene::snapshot`]).
    fn saved_state(&self) -> Self::State;
    /// Puts `state` into the scene ([`mesodem_scene::Scene::restore`]).
    fn restore_saved(&mut self, state: Self::State) -> Result<(), SceneError>;
}

impl<S> SavedScene for S
where
    S: SceneParts,
    S::W: PartState,
    S::D: PartState,
    SceneStateOf<S::L, S::W, S::D>: Serialize + DeserializeOwned,
{
    type State = SceneStateOf<S::L, S::W, S::D>;
    fn saved_state(&self) -> Self::State {
        self.scene().snapshot()
    }
    fn restore_saved(&mut self, state: Self::State) -> Result<(), SceneError> {
        self.scene_mut().restore(state)
    }
}
