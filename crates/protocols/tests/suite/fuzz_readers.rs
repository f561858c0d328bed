//! Fuzz targets for the protocol readers: the TOML configurations of the three tests and the
//! checkpoint file. Random bytes and mutated valid files (flips, cuts, insertions, deletions,
//! duplications) give a validated value or a typed error, never a panic. The checkpoint has
//! two targets: the file as it is (the checksum catches almost every mutation), and mutated
//! payloads re-framed with a valid checksum and resumed, which exercises the decoder, the
//! scene-state checks and the run that continues from an accepted state. Cases:
//! `MESODEM_FUZZ_CASES` (default 512).

use std::path::PathBuf;
use std::sync::LazyLock;

use crate::common::*;
use mesodem_contact::{FlatJointedMaterial, LinearLaw, MaterialContact};
use mesodem_core::fuzz;
use mesodem_packing::Specimen;
use mesodem_protocols::checkpoint::fnv1a64;
use mesodem_protocols::*;
use proptest::prelude::*;

fn with_checkpoint(run: RunConfig) -> RunConfig {
    RunConfig {
        checkpoint: Some(CheckpointConfig {
            path: "runs/a.ckpt".into(),
            every_steps: 1000,
            resume: true,
            every_seconds: None,
        }),
        time_step: Some(1e-8),
        ..run
    }
}

static FLEXURE: LazyLock<Vec<u8>> = LazyLock::new(|| {
    let mut c = FlexureConfig::default().scaled(0.2);
    c.seat_damping = Some(0.7);
    c.run = with_checkpoint(c.run);
    c.to_toml_string().unwrap().into_bytes()
});
static COMPRESSION: LazyLock<Vec<u8>> = LazyLock::new(|| {
    let mut c = elastic_compression(1e-3);
    c.run = with_checkpoint(c.run);
    c.to_toml_string().unwrap().into_bytes()
});
static TENSION: LazyLock<Vec<u8>> = LazyLock::new(|| {
    let mut c = TensionConfig::default();
    c.run = with_checkpoint(c.run);
    c.to_toml_string().unwrap().into_bytes()
});

/// A loaded configuration is valid and survives a TOML round trip.
fn check_config<C: ProtocolConfig + PartialEq + std::fmt::Debug>(
    bytes: &[u8],
) -> Result<(), TestCaseError> {
    match C::from_toml_str(&String::from_utf8_lossy(bytes)) {
        Ok(c) => {
            prop_assert!(c.validate().is_ok());
            let back = C::from_toml_str(&c.to_toml_string().unwrap());
            prop_assert_eq!(back.as_ref().ok(), Some(&c));
        }
        Err(e) => prop_assert!(
            matches!(
                e,
                ProtocolError::Toml { .. }
                    | ProtocolError::Invalid(_)
                    | ProtocolError::EmptyPath { .. }
            ),
            "{e:?}"
        ),
    }
    Ok(())
}

/// What a resumed run needs: the specimen, the configuration, the scratch checkpoint path.
struct Resume {
    specimen: Specimen<MaterialContact>,
    config: CompressionConfig,
    valid: Vec<u8>,
}

const HEADER: usize = 28;

/// A checkpoint of a short compression run of a small prism (at step 150 of 400).
static RESUME: LazyLock<Resume> = LazyLock::new(|| {
    let law = strong();
    let specimen = prism(&law, 6, 10, 1e-4);
    let dir: PathBuf =
        std::env::temp_dir().join(format!("mesodem-fuzz-ckpt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("valid.ckpt");
    let mut config = capped_compression(400);
    config.run.checkpoint = Some(CheckpointConfig {
        path: path.clone(),
        every_steps: 150,
        resume: false,
        every_seconds: None,
    });
    run_compression(&specimen, law, law.linear, &config).unwrap();
    let valid = std::fs::read(&path).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    Resume {
        specimen,
        config,
        valid,
    }
});

type Ck = CompressionCheckpoint<FlatJointedMaterial, LinearLaw>;

/// `payload` framed as a checkpoint file with a valid length and checksum.
fn framed(payload: &[u8]) -> Vec<u8> {
    let mut out = RESUME.valid[..12].to_vec();
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&fnv1a64(payload).to_le_bytes());
    out.extend_from_slice(payload);
    out
}

#[test]
fn the_valid_files_read_back() {
    for (bytes, name) in [
        (&*FLEXURE, "flexure"),
        (&*COMPRESSION, "compression"),
        (&*TENSION, "tension"),
    ] {
        let text = std::str::from_utf8(bytes).unwrap();
        assert!(text.contains("[run.checkpoint]"), "{name}: {text}");
    }
    FlexureConfig::from_toml_str(std::str::from_utf8(&FLEXURE).unwrap()).unwrap();
    CompressionConfig::from_toml_str(std::str::from_utf8(&COMPRESSION).unwrap()).unwrap();
    TensionConfig::from_toml_str(std::str::from_utf8(&TENSION).unwrap()).unwrap();
    let ck = Ck::from_bytes(&RESUME.valid).unwrap();
    assert_eq!(ck.progress.unwrap().steps, 300);
    assert_eq!(framed(&RESUME.valid[HEADER..]), RESUME.valid);
}

proptest! {
    #![proptest_config(fuzz::config())]

    /// Flexure configuration TOML.
    #[test]
    fn fuzz_flexure_toml(bytes in fuzz::input(FLEXURE.clone(), 1024)) {
        check_config::<FlexureConfig>(&bytes)?;
    }

    /// Compression configuration TOML.
    #[test]
    fn fuzz_compression_toml(bytes in fuzz::input(COMPRESSION.clone(), 1024)) {
        check_config::<CompressionConfig>(&bytes)?;
    }

    /// Tension configuration TOML.
    #[test]
    fn fuzz_tension_toml(bytes in fuzz::input(TENSION.clone(), 1024)) {
        check_config::<TensionConfig>(&bytes)?;
    }

    /// Checkpoint file bytes: the header checks and the decoder.
    #[test]
    fn fuzz_checkpoint_file(bytes in fuzz::input(RESUME.valid.clone(), 4096)) {
        if let Ok(ck) = Ck::from_bytes(&bytes) {
            // only an unchanged payload passes the checksum in practice
            prop_assert_eq!(ck.to_bytes().unwrap(), bytes);
        }
    }

    /// Checkpoint payloads mutated behind a valid checksum, then resumed: a typed error or
    /// a finished run with a finite curve.
    #[test]
    fn fuzz_checkpoint_resume(payload in fuzz::mutated(RESUME.valid[HEADER..].to_vec())) {
        let r = &*RESUME;
        let dir = std::env::temp_dir().join(format!("mesodem-fuzz-resume-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("case.ckpt");
        std::fs::write(&path, framed(&payload)).unwrap();
        let mut config = r.config.clone();
        config.run.checkpoint = Some(CheckpointConfig {
            path: path.clone(),
            every_steps: 150,
            resume: true,
            every_seconds: None,
        });
        let law = strong();
        if let Ok(res) = run_compression(&r.specimen, law, law.linear, &config) {
            prop_assert!(res.curve.iter().all(|p| p.stress.is_finite() && p.strain.is_finite()));
        }
    }
}
