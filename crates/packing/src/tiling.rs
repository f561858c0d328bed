//! Tile a generated specimen: a larger assembly made of translated copies of one genesis
//! specimen, its flat joints installed afresh over the whole of it (the structural beam of
//! `docs/scale-out.md`: 10 × 5 copies of the Paper-scale prism turned a quarter, 400 × 100 mm
//! and about 1.27 M disks, where a genesis of its own would take many hours).
//!
//! The copy in column c and row r is the specimen moved by (c·p_x, r·p_y), where
//! p = (p_x, p_y) is the size of its **grain extent** (the bounding box of the disks,
//! x ± R and y ± R), so no disk of one copy overlaps a disk of another: across a seam the
//! copies meet face to face, as the grains lay against the genesis walls. With
//! `quarter_turn` the specimen is first turned by +90°,
//! (x, y) → (−y, x). The assembly is moved so that its grain extent starts at the origin;
//! its outline is (0, 0)–(columns·p_x, rows·p_y).
//!
//! The joints are then installed by the genesis's own rule (`genesis::install_joints`, Yang
//! et al. 2026 §4.3.2; `docs/theory.md §"Genesis"`): a bonded flat joint on every disk pair
//! whose gap is at most the specimen's installation gap g_i·d₅₀
//! (`GenesisOutcome::installation_gap`), force-free at its current geometry. Inside a copy
//! and across the seams alike they come from that rule; no joint is copied. The copy's own
//! joints are therefore not kept: the genesis installed them before its last balances, so
//! the pairs within the gap at the final positions are not exactly the pairs it bonded, and
//! the installed joints carry no force (the balanced joint forces of the copy are dropped).
//! Cost: O(N) for the copies and one neighbour-grid pass of the scene for the joints.

use mesodem_contact::MaterialContact;
use mesodem_core::{Particles, Vec2};
use mesodem_scene::Scene;

use crate::genesis::{GenesisRecord, install_joints, joints_per_particle, measure};
use crate::{GeneratedSpecimen, Geometry, PackingError, Specimen, SpecimenContact};

/// How many copies of a specimen a tiling lays, and whether it turns them first.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Tiling {
    /// Copies along x (at least 1).
    pub columns: usize,
    /// Copies along y (at least 1).
    pub rows: usize,
    /// Turn the specimen by +90° before tiling (a 20 × 40 mm prism becomes 40 × 20 mm).
    pub quarter_turn: bool,
}

/// The `tiling` of `specimen`: the copies laid out by their grain extent and flat joints
/// installed on every pair within the specimen's installation gap (module doc). The copy in
/// column c and row r holds the particles (r·columns + c)·n … + n − 1, in the specimen's order;
/// velocities and spins are zero, masses and phases the specimen's. The provenance keeps the
/// specimen's genesis parameters and law; its outcome is measured on the tiled assembly
/// (particles, phase fractions, solid and area fraction, coordination on the outline, joints),
/// with the specimen's gap, pressure and stages.
///
/// Errors: [`PackingError::EmptyTiling`] (no column or no row),
/// [`PackingError::TilingTooLarge`] (more than `u32::MAX` particles),
/// [`PackingError::InvalidSpecimen`] (an invalid or empty specimen),
/// [`PackingError::Scene`] (stage `"tiling"`: the installation's scene).
pub fn tile(
    specimen: &GeneratedSpecimen,
    tiling: Tiling,
) -> Result<GeneratedSpecimen, PackingError> {
    let Tiling {
        columns,
        rows,
        quarter_turn,
    } = tiling;
    if columns == 0 || rows == 0 {
        return Err(PackingError::EmptyTiling { columns, rows });
    }
    specimen.validate()?;
    let one = &specimen.particles;
    let n = one.len();
    if n == 0 {
        return Err(PackingError::InvalidSpecimen(
            "a tiling needs at least one particle".into(),
        ));
    }
    let total = columns
        .checked_mul(rows)
        .and_then(|t| t.checked_mul(n))
        .filter(|&t| u32::try_from(t).is_ok())
        .ok_or(PackingError::TilingTooLarge {
            columns,
            rows,
            particles: n,
        })?;
    let turn = |x: Vec2| {
        if quarter_turn {
            Vec2::new(-x.y, x.x)
        } else {
            x
        }
    };
    let (lo, hi) = grain_extent(one, turn);
    let pitch = hi - lo;
    let mut particles = Particles::new(one.thickness);
    for r in 0..rows {
        for c in 0..columns {
            let shift = Vec2::new(c as f64 * pitch.x, r as f64 * pitch.y) - lo;
            for k in 0..n {
                particles.push(
                    turn(one.position[k]) + shift,
                    one.radius[k],
                    one.mass[k],
                    one.inertia[k],
                    one.phase[k],
                )?;
            }
        }
    }
    debug_assert_eq!(particles.len(), total);
    let record = &specimen.provenance;
    let gap = record.outcome.installation_gap;
    let mut scene = Scene::builder(particles, record.law)
        .threads(record.params.threads)
        .build()
        .map_err(|source| PackingError::Scene {
            stage: "tiling",
            source,
        })?;
    let joints = install_joints(&mut scene, gap, "tiling")?;
    let particles = scene.particles().clone();
    let mut contacts: Vec<SpecimenContact<MaterialContact>> = scene
        .contacts()
        .to_states()
        .into_iter()
        .map(|(i, j, state)| SpecimenContact { i, j, state })
        .collect();
    contacts.sort_unstable_by_key(|c| (c.i, c.j));
    let size = Vec2::new(columns as f64 * pitch.x, rows as f64 * pitch.y);
    let was = &record.outcome;
    let mut outcome = measure(
        &particles,
        &contacts,
        Geometry::new(size.x, size.y),
        joints,
        was.capped_volume,
        was.cap,
        was.stages.clone(),
        std::time::Instant::now(),
    );
    outcome.installation_gap = gap;
    outcome.joints_per_particle = joints_per_particle(&particles, &contacts);
    outcome.pressure = was.pressure;
    outcome.seconds = was.seconds;
    Ok(Specimen {
        format: specimen.format,
        particles,
        contacts,
        min: Vec2::ZERO,
        max: size,
        provenance: GenesisRecord {
            params: record.params.clone(),
            outcome,
            law: record.law,
        },
    })
}

/// Lower-left and upper-right corners of the bounding box of `p`'s disks, centres mapped by
/// `at` (m).
fn grain_extent(p: &Particles, at: impl Fn(Vec2) -> Vec2) -> (Vec2, Vec2) {
    (0..p.len()).fold(
        (Vec2::splat(f64::INFINITY), Vec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), k| {
            let (x, r) = (at(p.position[k]), Vec2::splat(p.radius[k]));
            (lo.min(x - r), hi.max(x + r))
        },
    )
}
