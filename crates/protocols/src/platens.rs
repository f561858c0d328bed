//! The platens of the platen rig (compression, biaxial, Brazilian): the bottom one moving up
//! and the top one down, at the same speed.

use mesodem_contact::ContactLaw;
use mesodem_core::{Vec2, WallId};
use mesodem_scene::CompressionScene;

use crate::ProtocolError;

/// Sets the platens `[bottom, top]` of `scene` closing on the specimen at `speed` each (m/s;
/// negative: opening).
pub(crate) fn close_platens<L: ContactLaw, WL: ContactLaw>(
    scene: &mut CompressionScene<L, WL>,
    [bottom, top]: [WallId; 2],
    speed: f64,
) -> Result<(), ProtocolError> {
    scene.set_wall_velocity(bottom, Vec2::new(0.0, speed))?;
    scene.set_wall_velocity(top, Vec2::new(0.0, -speed))?;
    Ok(())
}
