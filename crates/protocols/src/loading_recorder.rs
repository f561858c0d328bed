//! What the loading loop reports to a run that records its trajectory
//! ([`crate::trajectory_store`]): every loading step that does not end the test, and the end.

use crate::ProtocolError;
use crate::checkpoint::LoadingProgress;

/// What the loading loop tells a recording run: after every loading step `k` that does not
/// end it, and once at the end with the steps run.
pub(crate) trait Recorder<S, X> {
    /// After loading step `k` (the progress sampled).
    fn after_step(
        &mut self,
        k: u64,
        scene: &mut S,
        progress: &LoadingProgress<X>,
    ) -> Result<(), ProtocolError>;
    /// At the end of loading, after `steps` loading steps.
    fn finish(&mut self, steps: u64);
}
