//! Rigid walls: line segments and circular arcs moving at a prescribed velocity, each recording
//! the reaction force and moment the particles exert on it.
//!
//! Wall contacts use their own law (a linear law whose stiffness the caller gives, Cundall &
//! Strack 1979; frictionless walls as in Itasca fistPkg `ft.fis`), never the
//! flat joint. Geometry is one function per shape pair: [`disk_segment`], [`disk_arc`].

use mesodem_contact::ContactLaw;
use mesodem_core::checks::{finite, in_closed};
use mesodem_core::{Real, Vec2, WallId, cross};
use serde::{Deserialize, Serialize};

use crate::{PartState, SceneError};

/// The optional wall part of a scene. `()` is "no walls" and costs nothing. The provided
/// methods are the absent part's (no wall, nothing moves), so `()` states only that it is
/// absent and its placeholder law.
pub trait Walls: Send + Sync {
    /// `false` only for the absent implementation `()`.
    const PRESENT: bool;
    /// Law of disk–wall contacts.
    type Law: ContactLaw;
    /// The disk–wall law.
    fn law(&self) -> &Self::Law;
    /// Number of walls; their ids are `WallId(0)` to `WallId(count − 1)`.
    fn count(&self) -> usize {
        0
    }
    /// Point of wall `w` closest to `x` (m).
    fn closest_point(&self, w: WallId, x: Vec2) -> Vec2 {
        let _ = w;
        x
    }
    /// Velocity of wall `w` over the coming step (m/s).
    fn velocity(&self, w: WallId) -> Vec2 {
        let _ = w;
        Vec2::ZERO
    }
    /// Reference point of wall `w` for its reaction moment (segment midpoint, arc centre).
    fn reference_point(&self, w: WallId) -> Vec2 {
        let _ = w;
        Vec2::ZERO
    }
    /// Moves every wall by `velocity·dt`.
    fn advance(&mut self, dt: Real) {
        let _ = dt;
    }
    /// Stores the reaction on wall `w` from the last force pass.
    fn set_reaction(&mut self, w: WallId, force: Vec2, moment: Real) {
        let _ = (w, force, moment);
    }
    /// The wall ids, in order.
    fn ids(&self) -> impl Iterator<Item = WallId> {
        (0..self.count()).map(|w| WallId(w as u32))
    }
}

/// Placeholder law of the absent wall set; never called.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NoWallLaw;

impl ContactLaw for NoWallLaw {
    type State = ();
    fn new_state(&self, _: &mesodem_contact::ContactKinematics) {}
    fn respond(
        &self,
        _: &mesodem_contact::ContactKinematics,
        _: &mut (),
    ) -> mesodem_contact::ContactResponse {
        mesodem_contact::ContactResponse::default()
    }
    fn stiffness(
        &self,
        _: &mesodem_contact::ContactKinematics,
        _: &(),
    ) -> mesodem_contact::ContactStiffness {
        mesodem_contact::ContactStiffness::default()
    }
    fn persists(&self, _: &()) -> bool {
        false
    }
}

impl Walls for () {
    const PRESENT: bool = false;
    type Law = NoWallLaw;
    fn law(&self) -> &NoWallLaw {
        &NoWallLaw
    }
}

/// Closest point to the disk centre `x` on the segment [a, b]: a + clamp((x−a)·d/|d|², 0, 1)·d.
#[inline]
#[must_use]
pub fn disk_segment(x: Vec2, a: Vec2, b: Vec2) -> Vec2 {
    let d = b - a;
    let l2 = d.length_squared();
    if l2 > 0.0 {
        a + ((x - a).dot(d) / l2).clamp(0.0, 1.0) * d
    } else {
        a
    }
}

/// Closest point to the disk centre `x` on the arc of `centre`, `radius`, from angle `start`
/// counter-clockwise over `sweep` ∈ (0, 2π] (rad): the radial projection when its angle lies on
/// the arc, else the nearer end point. A disk at the centre itself gets the start point.
#[inline]
#[must_use]
pub fn disk_arc(x: Vec2, centre: Vec2, radius: Real, start: Real, sweep: Real) -> Vec2 {
    let d = x - centre;
    let dist = d.length();
    let tau = std::f64::consts::TAU;
    let at = |a: Real| centre + radius * Vec2::new(a.cos(), a.sin());
    if dist.is_nan() || dist <= 0.0 {
        return at(start);
    }
    let rel = (d.y.atan2(d.x) - start).rem_euclid(tau);
    if rel <= sweep {
        return centre + (radius / dist) * d;
    }
    let (p0, p1) = (at(start), at(start + sweep));
    if (x - p0).length_squared() <= (x - p1).length_squared() {
        p0
    } else {
        p1
    }
}

/// Shape of one wall.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum WallShape {
    /// Line segment from `a` to `b` (m).
    Segment {
        /// First end.
        a: Vec2,
        /// Second end.
        b: Vec2,
    },
    /// Circular arc (a full circle when `sweep` = 2π): loading cylinders, supports.
    Arc {
        /// Centre (m).
        centre: Vec2,
        /// Radius (m).
        radius: Real,
        /// Start angle (rad).
        start: Real,
        /// Counter-clockwise sweep (rad), in (0, 2π].
        sweep: Real,
    },
}

impl WallShape {
    /// Point closest to `x`.
    #[must_use]
    pub fn closest_point(&self, x: Vec2) -> Vec2 {
        match *self {
            WallShape::Segment { a, b } => disk_segment(x, a, b),
            WallShape::Arc {
                centre,
                radius,
                start,
                sweep,
            } => disk_arc(x, centre, radius, start, sweep),
        }
    }

    /// Segment midpoint or arc centre.
    #[must_use]
    pub fn reference_point(&self) -> Vec2 {
        match *self {
            WallShape::Segment { a, b } => 0.5 * (a + b),
            WallShape::Arc { centre, .. } => centre,
        }
    }

    fn translate(&mut self, d: Vec2) {
        match self {
            WallShape::Segment { a, b } => {
                *a += d;
                *b += d;
            }
            WallShape::Arc { centre, .. } => *centre += d,
        }
    }
}

/// One wall with its prescribed velocity and last reaction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Wall {
    /// Current shape and position.
    pub shape: WallShape,
    /// Prescribed velocity (m/s).
    pub velocity: Vec2,
    /// Total displacement since creation (m).
    pub displacement: Vec2,
    /// Force the particles exert on the wall (N), from the last force pass.
    pub reaction_force: Vec2,
    /// Moment of that force about the reference point plus the contact couples (N·m).
    pub reaction_moment: Real,
}

/// A set of segment and arc walls sharing one disk–wall law `WL`.
#[derive(Debug, Clone, PartialEq)]
pub struct WallSet<WL> {
    law: WL,
    walls: Vec<Wall>,
}

impl<WL: ContactLaw> WallSet<WL> {
    /// An empty set whose contacts follow `law` (e.g. a `LinearLaw` of the caller's stiffness).
    #[must_use]
    pub fn new(law: WL) -> Self {
        Self {
            law,
            walls: Vec::new(),
        }
    }

    fn push(&mut self, shape: WallShape) -> Result<WallId, SceneError> {
        let id = u32::try_from(self.walls.len()).map_err(|_| SceneError::TooMany {
            what: "walls",
            count: self.walls.len(),
            limit: u32::MAX as usize,
        })?;
        self.walls.push(Wall {
            shape,
            velocity: Vec2::ZERO,
            displacement: Vec2::ZERO,
            reaction_force: Vec2::ZERO,
            reaction_moment: 0.0,
        });
        Ok(WallId(id))
    }

    /// Adds the segment [a, b] (distinct, finite ends).
    pub fn add_segment(&mut self, a: Vec2, b: Vec2) -> Result<WallId, SceneError> {
        for v in [a.x, a.y, b.x, b.y] {
            finite("segment end", v)?;
        }
        in_closed(
            "segment length",
            (b - a).length(),
            f64::MIN_POSITIVE,
            f64::MAX,
        )?;
        self.push(WallShape::Segment { a, b })
    }

    /// Adds an arc of `radius` > 0 about `centre`, from `start` over `sweep` ∈ (0, 2π] (rad).
    pub fn add_arc(
        &mut self,
        centre: Vec2,
        radius: Real,
        start: Real,
        sweep: Real,
    ) -> Result<WallId, SceneError> {
        finite("arc centre.x", centre.x)?;
        finite("arc centre.y", centre.y)?;
        in_closed("arc radius", radius, f64::MIN_POSITIVE, f64::MAX)?;
        finite("arc start", start)?;
        in_closed("arc sweep", sweep, f64::MIN_POSITIVE, std::f64::consts::TAU)?;
        self.push(WallShape::Arc {
            centre,
            radius,
            start,
            sweep,
        })
    }

    /// Adds a full circle (a cylindrical support or punch).
    pub fn add_circle(&mut self, centre: Vec2, radius: Real) -> Result<WallId, SceneError> {
        self.add_arc(centre, radius, 0.0, std::f64::consts::TAU)
    }

    /// Sets the prescribed velocity of wall `id` (m/s).
    pub fn set_velocity(&mut self, id: WallId, v: Vec2) -> Result<(), SceneError> {
        finite("wall velocity.x", v.x)?;
        finite("wall velocity.y", v.y)?;
        let count = self.walls.len();
        self.walls
            .get_mut(id.index())
            .ok_or(SceneError::UnknownWall { wall: id, count })?
            .velocity = v;
        Ok(())
    }

    /// Wall `id`.
    #[must_use]
    pub fn wall(&self, id: WallId) -> Option<&Wall> {
        self.walls.get(id.index())
    }

    /// All walls, by id.
    #[must_use]
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }

    /// Reaction (force, moment) on wall `id` from the last force pass.
    #[must_use]
    pub fn reaction(&self, id: WallId) -> Option<(Vec2, Real)> {
        self.walls
            .get(id.index())
            .map(|w| (w.reaction_force, w.reaction_moment))
    }
}

impl<WL: ContactLaw> Walls for WallSet<WL> {
    const PRESENT: bool = true;
    type Law = WL;
    fn law(&self) -> &WL {
        &self.law
    }
    fn count(&self) -> usize {
        self.walls.len()
    }
    fn closest_point(&self, w: WallId, x: Vec2) -> Vec2 {
        self.walls[w.index()].shape.closest_point(x)
    }
    fn velocity(&self, w: WallId) -> Vec2 {
        self.walls[w.index()].velocity
    }
    fn reference_point(&self, w: WallId) -> Vec2 {
        self.walls[w.index()].shape.reference_point()
    }
    fn advance(&mut self, dt: Real) {
        for w in &mut self.walls {
            let d = dt * w.velocity;
            w.shape.translate(d);
            w.displacement += d;
        }
    }
    fn set_reaction(&mut self, w: WallId, force: Vec2, moment: Real) {
        let wall = &mut self.walls[w.index()];
        wall.reaction_force = force;
        wall.reaction_moment = moment;
    }
}

/// The walls' state is their current shape, velocity, displacement and last reaction; the
/// restored walls must have the same count, kinds and arc geometry.
impl<WL: ContactLaw> PartState for WallSet<WL> {
    type State = Vec<Wall>;
    fn state(&self) -> Vec<Wall> {
        self.walls.clone()
    }
    fn restore_state(&mut self, state: Vec<Wall>) -> Result<(), SceneError> {
        SceneError::check_count("wall count", state.len(), self.walls.len())?;
        for (k, (new, old)) in state.iter().zip(&self.walls).enumerate() {
            let same_kind = match (new.shape, old.shape) {
                (WallShape::Segment { .. }, WallShape::Segment { .. }) => true,
                (
                    WallShape::Arc {
                        radius,
                        start,
                        sweep,
                        ..
                    },
                    WallShape::Arc {
                        radius: r,
                        start: s,
                        sweep: w,
                        ..
                    },
                ) => {
                    radius.to_bits() == r.to_bits()
                        && start.to_bits() == s.to_bits()
                        && sweep.to_bits() == w.to_bits()
                }
                _ => false,
            };
            if !same_kind {
                return Err(SceneError::InvalidSnapshot {
                    what: "wall kind or arc geometry differs from the scene's",
                    index: k,
                });
            }
            let points = match new.shape {
                WallShape::Segment { a, b } => [a, b],
                WallShape::Arc { centre, .. } => [centre, centre],
            };
            let finite = points
                .iter()
                .chain([&new.velocity, &new.displacement, &new.reaction_force])
                .all(|v| v.is_finite())
                && new.reaction_moment.is_finite();
            if !finite {
                return Err(SceneError::InvalidSnapshot {
                    what: "non-finite wall position, velocity, displacement or reaction",
                    index: k,
                });
            }
        }
        self.walls = state;
        Ok(())
    }
}

/// Moment about `reference` of a force `f` applied at `point` plus a couple `m`.
#[inline]
pub(crate) fn moment_about(reference: Vec2, point: Vec2, f: Vec2, m: Real) -> Real {
    cross(point - reference, f) + m
}
