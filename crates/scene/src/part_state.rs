//! The run-time state of a scene part (walls, loading): what a checkpoint saves of it and
//! restores into it ([`crate::SceneState`]).

use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::SceneError;

/// A scene part (walls, loading) whose run-time state can be saved and restored. Construction
/// parameters (shapes' sizes, grip members, the wall law) are not part of the state: they come
/// from the scene the state is restored into.
pub trait PartState {
    /// The saved state (`()` for a part with none).
    type State: Clone + std::fmt::Debug + PartialEq + Serialize + DeserializeOwned + Send + Sync;
    /// The current state.
    fn state(&self) -> Self::State;
    /// Replaces the current state by `state` after checking that it fits this part (counts,
    /// shapes, finite values); on error the part is unchanged.
    fn restore_state(&mut self, state: Self::State) -> Result<(), SceneError>;
}

impl PartState for () {
    type State = ();
    fn state(&self) {}
    fn restore_state(&mut self, (): ()) -> Result<(), SceneError> {
        Ok(())
    }
}

impl<A: PartState, B: PartState> PartState for (A, B) {
    type State = (A::State, B::State);
    fn state(&self) -> Self::State {
        (self.0.state(), self.1.state())
    }
    fn restore_state(&mut self, (a, b): Self::State) -> Result<(), SceneError> {
        let old = self.0.state();
        self.0.restore_state(a)?;
        if let Err(e) = self.1.restore_state(b) {
            // `old` was taken from this part, so it fits
            let _ = self.0.restore_state(old);
            return Err(e);
        }
        Ok(())
    }
}
