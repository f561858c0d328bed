//! Turning a [`Specimen`] into the parts of a scene, with the checks a test needs.

use mesodem_contact::ContactLaw;
use mesodem_core::{Particles, Vec2};
use mesodem_packing::Specimen;
use mesodem_scene::{BodyForce, Loading, Scene, SceneBuilder, Walls};

use crate::{ProtocolError, RunConfig};

/// Particles, seeded contacts and outline of a specimen about to be tested.
pub(crate) struct SpecimenInput<S> {
    pub particles: Particles,
    pub contacts: Vec<(u32, u32, S)>,
    pub min: Vec2,
    pub max: Vec2,
    pub mean_radius: f64,
    /// Lowest and highest particle extents (y − R, y + R) and leftmost/rightmost (x ∓ R).
    pub bottom: f64,
    pub top: f64,
    pub left: f64,
    pub right: f64,
}

impl<S> SpecimenInput<S> {
    /// Width and height of the outline (m).
    pub fn size(&self) -> Vec2 {
        self.max - self.min
    }

    /// Centre of the outline (m).
    pub fn centre(&self) -> Vec2 {
        0.5 * (self.min + self.max)
    }

    /// The scene of the specimen's particles and contacts under `law`, with the parts that
    /// `parts` adds (walls, loading), set up by `run` at its own damping.
    pub fn into_scene<L, W, G, D>(
        self,
        law: L,
        run: &RunConfig,
        parts: impl FnOnce(SceneBuilder<L>) -> SceneBuilder<L, W, G, D>,
    ) -> Result<Scene<L, W, G, D>, ProtocolError>
    where
        L: ContactLaw<State = S>,
        W: Walls,
        G: BodyForce,
        D: Loading,
    {
        let builder = parts(Scene::builder(self.particles, law)).contacts(self.contacts);
        Ok(run
            .configure(builder, self.mean_radius, run.damping)?
            .build()?)
    }
}

pub(crate) fn prepare<S: Clone, P>(
    specimen: &Specimen<S, P>,
) -> Result<SpecimenInput<S>, ProtocolError> {
    specimen.validate()?;
    let p = &specimen.particles;
    if p.len() < 3 {
        return Err(ProtocolError::InvalidSpecimen {
            message: format!("{} particles; a test needs at least 3", p.len()),
        });
    }
    let (mut bottom, mut top, mut left, mut right) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    let mut sum_r = 0.0;
    for (&x, &r) in p.position.iter().zip(&p.radius) {
        bottom = bottom.min(x.y - r);
        top = top.max(x.y + r);
        left = left.min(x.x - r);
        right = right.max(x.x + r);
        sum_r += r;
    }
    Ok(SpecimenInput {
        particles: p.clone(),
        contacts: specimen
            .contacts
            .iter()
            .map(|c| (c.i, c.j, c.state.clone()))
            .collect(),
        min: specimen.min,
        max: specimen.max,
        mean_radius: sum_r / p.len() as f64,
        bottom,
        top,
        left,
        right,
    })
}
