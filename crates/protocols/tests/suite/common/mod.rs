//! Shared test helpers: flat-jointed materials, frictionless wall laws and lattice specimens.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use mesodem_contact::{
    ElasticProps, FlatJoint, FlatJointParams, FlatJointedMaterial, LinearLaw, MaterialContact,
    PhaseTable,
};
use mesodem_core::Phase;
use mesodem_packing::Specimen;
use mesodem_protocols::{CheckpointConfig, CompressionConfig, HexLattice, RunConfig};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Paste-like deformability: E* = 30 GPa, κ* = 2.5.
pub const E_STAR: f64 = 30e9;
pub const KAPPA: f64 = 2.5;

pub fn table(e_star: f64, kappa: f64) -> PhaseTable<ElasticProps> {
    PhaseTable::uniform(ElasticProps::new(e_star, kappa).unwrap())
}

/// Flat-jointed material with the given strengths (Pa) and friction angle (rad), μ = 0.
pub fn material(
    materials: PhaseTable<ElasticProps>,
    sigma_t: f64,
    cohesion: f64,
    phi: f64,
) -> FlatJointedMaterial {
    let joint =
        FlatJoint::new(FlatJointParams::new(materials, sigma_t, cohesion, phi, 0.0).unwrap())
            .unwrap();
    FlatJointedMaterial {
        joint,
        linear: wall_law(materials),
    }
}

/// Strong paste material (elastic tests): σt = 1 GPa, c = 5 GPa.
pub fn strong() -> FlatJointedMaterial {
    material(table(E_STAR, KAPPA), 1e9, 5e9, 0.3)
}

/// Frictionless deformability linear law (walls and new contacts).
pub fn wall_law(materials: PhaseTable<ElasticProps>) -> LinearLaw {
    LinearLaw::deformability(materials, 0.0).unwrap()
}

/// The test lattice: `columns` × `rows` disks of radius `r`, density 2100 kg/m³, unit
/// thickness, mirror-symmetric or not.
pub fn lattice(columns: usize, rows: usize, r: f64, symmetric: bool) -> HexLattice {
    HexLattice {
        columns,
        rows,
        radius: r,
        density: 2100.0,
        thickness: 1.0,
        symmetric,
    }
}

/// A test specimen (flat-jointed material contacts).
pub type TestSpecimen = Specimen<MaterialContact>;

/// Hexagonal prism lattice: `columns` × `rows` disks of radius `r`.
pub fn prism(law: &FlatJointedMaterial, columns: usize, rows: usize, r: f64) -> TestSpecimen {
    paste_lattice(law, lattice(columns, rows, r, false))
}

/// Mirror-symmetric hexagonal beam.
pub fn beam(law: &FlatJointedMaterial, columns: usize, rows: usize, r: f64) -> TestSpecimen {
    paste_lattice(law, lattice(columns, rows, r, true))
}

/// `l` built all paste, on its regular positions.
fn paste_lattice(law: &FlatJointedMaterial, l: HexLattice) -> TestSpecimen {
    l.build(law, |_| Phase::Paste, |_, _, _| {}).unwrap()
}

/// A disordered lattice: radii drawn in [0.8, 1]·r and centres jittered by up to 0.05·r
/// (seeded) except in the first and last rows, bonded on the lattice neighbours (faces created
/// touching, force-free); every seventh particle is aggregate.
pub fn jittered(
    law: &FlatJointedMaterial,
    columns: usize,
    rows: usize,
    r: f64,
    symmetric: bool,
    seed: u64,
) -> Specimen<MaterialContact> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    lattice(columns, rows, r, symmetric)
        .build(
            law,
            |k| {
                if k % 7 == 3 {
                    Phase::Aggregate
                } else {
                    Phase::Paste
                }
            },
            |_, x, rk| {
                let (a, b, c) = (
                    rng.gen_range(0.8..1.0),
                    rng.gen_range(-0.05..0.05),
                    rng.gen_range(-0.05..0.05),
                );
                // the first and last rows stay regular: flat faces for platens, supports, punches
                let row = (x.y / (3f64.sqrt() * r)).round() as usize;
                if row == 0 || row + 1 == rows {
                    return;
                }
                *rk = r * a;
                x.x += r * b;
                x.y += r * c;
            },
        )
        .unwrap()
}

/// The genesis parameters of the paper's mixture (M20L30, paste median doubled as the
/// calibration's quick scale) on `geometry`, seed `seed`.
fn paper_genesis(geometry: mesodem_packing::Geometry, seed: u64) -> mesodem_packing::GenesisParams {
    use mesodem_packing::{GenesisParams, Paste, paper_mixture, presets};
    let mix = paper_mixture(Paste::M20L30, 2.0 * presets::PASTE_MEDIAN).unwrap();
    GenesisParams::paper(geometry, mix, seed).unwrap()
}

/// A genesis specimen of the paper's mixture ([`paper_genesis`]): the packing crate's
/// procedure end to end.
pub fn genesis(
    geometry: mesodem_packing::Geometry,
    seed: u64,
) -> mesodem_packing::GeneratedSpecimen {
    mesodem_packing::generate(&paper_genesis(geometry, seed)).unwrap()
}

/// As [`genesis`] with the installation gap `ratio` × the paste's number-median diameter.
pub fn genesis_with_gap(
    geometry: mesodem_packing::Geometry,
    seed: u64,
    ratio: f64,
) -> mesodem_packing::GeneratedSpecimen {
    let p = paper_genesis(geometry, seed)
        .with_installation_gap(mesodem_packing::InstallationGap::of_paste_median(ratio))
        .unwrap();
    mesodem_packing::generate(&p).unwrap()
}

/// The genesis specimen's material with strengths σt, c (Pa) and friction angle φ (rad).
pub fn genesis_material(
    s: &mesodem_packing::GeneratedSpecimen,
    sigma_t: f64,
    cohesion: f64,
    phi: f64,
) -> FlatJointedMaterial {
    let base = s.provenance.law;
    let joint = FlatJoint::new(FlatJointParams {
        tensile_strength: sigma_t,
        cohesion,
        friction_angle: phi,
        ..*base.joint.params()
    })
    .unwrap();
    FlatJointedMaterial { joint, ..base }
}

/// Frictional linear law of the genesis material (flexure supports and punches: μ = 0.5, as
/// the calibration's rig).
pub fn genesis_support_law(s: &mesodem_packing::GeneratedSpecimen) -> LinearLaw {
    let m = s.provenance.law.joint.params().materials;
    LinearLaw::deformability(m, 0.5).unwrap()
}

/// An empty temporary folder `mesodem-<test>-<name>-<pid>`.
pub fn scratch_dir(test: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mesodem-{test}-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The default compression stopped at the strain `max_strain` (its elastic part when small).
pub fn elastic_compression(max_strain: f64) -> CompressionConfig {
    CompressionConfig {
        max_strain: Some(max_strain),
        ..CompressionConfig::default()
    }
}

/// The default compression capped at `max_steps` loading steps.
pub fn capped_compression(max_steps: u64) -> CompressionConfig {
    CompressionConfig {
        run: RunConfig {
            max_steps,
            ..RunConfig::default()
        },
        ..CompressionConfig::default()
    }
}

/// Ten times the paper's platen speed, sampled every 50 steps, capped at `max_steps`: a small
/// brittle prism fails within a few 10⁴ steps.
pub fn fast_compression(max_steps: u64) -> CompressionConfig {
    let mut c = capped_compression(max_steps);
    c.platen_velocity = 0.1;
    c.run.sample_every = 50;
    c
}

/// Checkpoints at `path` every `every_steps` steps, continued from when `resume`.
pub fn checkpointing(path: &Path, every_steps: u64, resume: bool) -> Option<CheckpointConfig> {
    Some(CheckpointConfig {
        path: path.to_path_buf(),
        every_steps,
        resume,
        every_seconds: None,
    })
}

/// `true` when `e` is a checkpoint refused as another run's (its fingerprint differs).
pub fn is_other_run(e: &mesodem_protocols::ProtocolError) -> bool {
    matches!(
        e,
        mesodem_protocols::ProtocolError::Checkpoint {
            source: mesodem_protocols::CheckpointError::OtherRun {
                what: "fingerprint",
                ..
            },
            ..
        }
    )
}

/// The name of the field a TOML configuration text is refused for by `parse`
/// (a [`mesodem_protocols::ProtocolError::Invalid`]); panics on anything else.
pub fn invalid_field<C: std::fmt::Debug>(
    parse: impl Fn(&str) -> Result<C, mesodem_protocols::ProtocolError>,
    text: &str,
) -> &'static str {
    match parse(text) {
        Err(mesodem_protocols::ProtocolError::Invalid(mesodem_core::InvalidValue {
            name, ..
        })) => name,
        other => panic!("{text}: {other:?}"),
    }
}
