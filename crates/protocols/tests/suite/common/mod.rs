//! Shared test helpers: flat-jointed materials, frictionless wall laws and lattice specimens,
//! and the quick genesis prism with its uniaxial compression, each made once per test binary.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use mesodem_contact::{
    ElasticProps, FlatJoint, FlatJointParams, FlatJointedMaterial, LinearLaw, MaterialContact,
    PhaseTable,
};
use mesodem_core::Phase;
use mesodem_packing::{GeneratedSpecimen, Geometry, Specimen};
use mesodem_protocols::{
    CheckpointConfig, CompressionConfig, CompressionResult, FlexureConfig, HexLattice, RunConfig,
    run_compression,
};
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
/// calibration's quick scale) on `geometry`, seed `seed`, installation gap `gap`.
fn paper_genesis(
    geometry: mesodem_packing::Geometry,
    seed: u64,
    gap: mesodem_packing::InstallationGap,
) -> mesodem_packing::GenesisParams {
    use mesodem_packing::{GenesisParams, Paste, paper_mixture, presets};
    let mix = paper_mixture(Paste::M20L30, 2.0 * presets::PASTE_MEDIAN).unwrap();
    GenesisParams::paper(geometry, mix, seed, gap).unwrap()
}

/// A genesis specimen of the paper's mixture ([`paper_genesis`]): the packing crate's
/// procedure end to end.
pub fn genesis(
    geometry: mesodem_packing::Geometry,
    seed: u64,
) -> mesodem_packing::GeneratedSpecimen {
    mesodem_packing::generate(&paper_genesis(
        geometry,
        seed,
        mesodem_packing::DEFAULT_INSTALLATION_GAP,
    ))
    .unwrap()
}

/// As [`genesis`] with the installation gap `ratio` × the paste's number-median diameter.
pub fn genesis_with_gap(
    geometry: mesodem_packing::Geometry,
    seed: u64,
    ratio: f64,
) -> mesodem_packing::GeneratedSpecimen {
    let p = paper_genesis(
        geometry,
        seed,
        mesodem_packing::InstallationGap::of_paste_median(ratio),
    );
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

/// The quick genesis prism of the paper's mixture (M20L30, 4 × 8 mm, 366 particles, seed 5)
/// and its material of the servo, biaxial, trend and fracture-energy tests: σt = 15 MPa,
/// c = 100 MPa, φ = 0.35 rad. The genesis runs once per test binary; it is deterministic, so
/// every test gets the specimen it would have made itself.
pub fn quick_prism() -> (&'static GeneratedSpecimen, FlatJointedMaterial) {
    static PRISM: OnceLock<GeneratedSpecimen> = OnceLock::new();
    let prism = PRISM.get_or_init(|| genesis(Geometry::QUICK_PRISM, 5));
    (prism, genesis_material(prism, 15e6, 100e6, 0.35))
}

/// The uniaxial compression of the [`quick_prism`] in its material at the default
/// configuration, run once per test binary for the tests that read it (the biaxial test's
/// unconfined peak, the trend in c).
pub fn quick_uniaxial() -> &'static CompressionResult {
    static RUN: OnceLock<CompressionResult> = OnceLock::new();
    RUN.get_or_init(|| {
        let (prism, law) = quick_prism();
        let t0 = std::time::Instant::now();
        let r = run_compression(prism, law, law.linear, &CompressionConfig::default()).unwrap();
        eprintln!(
            "quick prism, uniaxial compression (shared): {} steps, {:.1} s",
            r.measurements.steps,
            t0.elapsed().as_secs_f64()
        );
        r
    })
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

/// A short flexure on a fifth of the default rig: seated with damping 0.7, a short smooth
/// start (ramp of 1e-5 s), sampled every 50 steps, capped at 10⁵ steps, stopped at a
/// deflection of `max_deflection_over_span` × the span.
pub fn short_flexure(max_deflection_over_span: f64) -> FlexureConfig {
    FlexureConfig {
        seat_damping: Some(0.7),
        max_deflection_over_span,
        ramp_time: 1e-5,
        run: RunConfig {
            sample_every: 50,
            max_steps: 100_000,
            ..RunConfig::default()
        },
        ..FlexureConfig::default().scaled(0.2)
    }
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

/// How a protocol test reruns its protocol for the thread and checkpoint checks: where its
/// configuration keeps the [`RunConfig`], the run itself, and the bits of a result that must
/// not change (the settings that do not change it cleared).
pub struct Rerun<C, R, F: Fn(&C) -> R> {
    run_config: fn(&mut C) -> &mut RunConfig,
    run: F,
    bits: fn(&R) -> Vec<u8>,
}

/// A checkpointing configuration [`Rerun::checkpoint_at_mid_run`] made, with its folder.
pub struct MidRun<C> {
    /// The scratch folder (removed by the test at its end).
    pub dir: PathBuf,
    /// The checkpoint file in it.
    pub path: PathBuf,
    /// The checkpoint period: one checkpoint, past the middle of the run.
    pub every: u64,
    /// The configuration that wrote it.
    pub with: C,
}

impl<C: Clone, R, F: Fn(&C) -> R> Rerun<C, R, F> {
    pub fn new(run_config: fn(&mut C) -> &mut RunConfig, run: F, bits: fn(&R) -> Vec<u8>) -> Self {
        Self {
            run_config,
            run,
            bits,
        }
    }

    /// Against its plain result `plain` (configuration `cfg`, `steps` loading steps): run on
    /// two threads, and run writing one checkpoint past mid-run to a fresh folder of the test
    /// `name`, the protocol gives `plain` bitwise.
    pub fn checkpoint_at_mid_run(&self, name: &str, cfg: &C, plain: &R, steps: u64) -> MidRun<C> {
        let mut two = cfg.clone();
        (self.run_config)(&mut two).threads = 2;
        let same = |r: &R| (self.bits)(r) == (self.bits)(plain);
        assert!(same(&(self.run)(&two)), "2 threads changed the result");
        let dir = scratch_dir(name, "checkpoint");
        let path = dir.join("run.ckpt");
        let every = steps / 2 + 7;
        let mut with = cfg.clone();
        (self.run_config)(&mut with).checkpoint = checkpointing(&path, every, false);
        assert!(same(&(self.run)(&with)), "writing checkpoints changed it");
        MidRun {
            dir,
            path,
            every,
            with,
        }
    }

    /// The run resumed from `mid`'s checkpoint on two threads, asserted bitwise `plain`;
    /// `mid` keeps the resuming configuration.
    pub fn resumed_on_two_threads(&self, mid: &mut MidRun<C>, plain: &R) -> R {
        let run = (self.run_config)(&mut mid.with);
        run.checkpoint = checkpointing(&mid.path, mid.every, true);
        run.threads = 2;
        let resumed = (self.run)(&mid.with);
        assert!(
            (self.bits)(&resumed) == (self.bits)(plain),
            "resumed on 2 threads"
        );
        resumed
    }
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
