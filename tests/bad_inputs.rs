//! The bad-input catalogue: each entry is an invalid input to the public API or a file format
//! and the exact error variant it must produce. Nothing here may panic.

use std::io::Write as _;
use std::path::PathBuf;

use mesodem::contact::{
    ContactError, ElasticProps, FlatJoint, FlatJointParams, LinearParams, LinearStiffness,
    PhaseTable, estimate_deformability,
};
use mesodem::core::{CoreError, InvalidValue, Particles, Phase, Vec2};
use mesodem::indentation::{self as ind, ReaderParams};
use mesodem::integrator::{IntegratorError, IntegratorParams, TimeStepParams};
use mesodem_packing::{
    DEFAULT_INSTALLATION_GAP, GeneratedSpecimen, GenesisParams, Geometry, Mixture, PackingError,
    Paste, SieveCurve, SizeDistribution, generate, paper_mixture,
};
use mesodem_scene::{BalanceParams, SceneError};

fn joint() -> FlatJointParams {
    let p = PhaseTable::uniform(ElasticProps {
        modulus: 40e9,
        stiffness_ratio: 3.0,
    });
    FlatJointParams::new(p, 15e6, 180e6, 0.2, 0.0).unwrap()
}

fn fj(p: FlatJointParams) -> ContactError {
    FlatJoint::new(p).unwrap_err()
}

fn named(err: &ContactError) -> &'static str {
    match err {
        ContactError::Invalid(InvalidValue { name, .. }) => name,
        ContactError::ElementCount { .. } => "elements",
        _ => "?",
    }
}

fn read(text: &str) -> Result<ind::IndentationCurve, ind::IndentationError> {
    ind::read_curve_str(text, &ReaderParams::default())
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mesodem-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn contact_parameters() {
    // 1–9: flat-joint fields
    assert_eq!(
        named(&fj(FlatJointParams {
            tensile_strength: -1.0,
            ..joint()
        })),
        "tensile_strength"
    );
    assert_eq!(
        named(&fj(FlatJointParams {
            cohesion: -1.0,
            ..joint()
        })),
        "cohesion"
    );
    assert_eq!(
        named(&fj(FlatJointParams {
            friction_angle: 1.6,
            ..joint()
        })),
        "friction_angle"
    );
    assert_eq!(
        named(&fj(FlatJointParams {
            friction: -0.1,
            ..joint()
        })),
        "friction"
    );
    assert!(matches!(
        fj(FlatJointParams {
            elements: 0,
            ..joint()
        }),
        ContactError::ElementCount { value: 0, .. }
    ));
    assert_eq!(
        named(&fj(FlatJointParams {
            radius_multiplier: 0.0,
            ..joint()
        })),
        "radius_multiplier"
    );
    assert!(matches!(
        fj(FlatJointParams {
            tensile_strength: f64::NAN,
            ..joint()
        }),
        ContactError::Invalid(InvalidValue { value, .. }) if value.is_nan()
    ));
    let zero_modulus = PhaseTable::uniform(ElasticProps {
        modulus: 0.0,
        stiffness_ratio: 3.0,
    });
    assert_eq!(
        named(&fj(FlatJointParams {
            materials: zero_modulus,
            ..joint()
        })),
        "modulus"
    );
    let inf_ratio = PhaseTable::uniform(ElasticProps {
        modulus: 1e9,
        stiffness_ratio: f64::INFINITY,
    });
    assert!(matches!(
        fj(FlatJointParams {
            materials: inf_ratio,
            ..joint()
        }),
        ContactError::Invalid(InvalidValue {
            name: "stiffness_ratio",
            value,
            ..
        }) if value.is_infinite()
    ));
    // 10–12: linear law
    let k = LinearStiffness::Constant {
        normal: -1.0,
        shear: 1.0,
    };
    assert_eq!(
        named(&LinearParams::new(k, 0.5, 0.0).unwrap_err()),
        "normal_stiffness"
    );
    let k = LinearStiffness::Constant {
        normal: 1.0,
        shear: 1.0,
    };
    assert_eq!(
        named(&LinearParams::new(k, 0.5, 2.0).unwrap_err()),
        "normal_damping"
    );
    assert_eq!(
        named(&LinearParams::new(k, f64::NAN, 0.0).unwrap_err()),
        "friction"
    );
    // 13–14: deformability estimate beyond the 2-D affine limit ν < 1/3, porosity ≥ 1
    assert_eq!(
        named(&estimate_deformability(35e9, 0.4, 4.0, 0.16, 1.0).unwrap_err()),
        "poisson"
    );
    assert_eq!(
        named(&estimate_deformability(35e9, 0.2, 4.0, 1.0, 1.0).unwrap_err()),
        "porosity"
    );
}

#[test]
fn particles_integrator_and_scene() {
    let mut p = Particles::new(1.0);
    // 15–17: particles
    assert!(matches!(
        p.push_disk(Vec2::ZERO, -1e-3, 2100.0, Phase::Paste),
        Err(CoreError::Invalid(InvalidValue { name: "radius", .. }))
    ));
    assert!(matches!(
        p.push_disk(Vec2::ZERO, 1e-3, 0.0, Phase::Paste),
        Err(CoreError::Invalid(InvalidValue {
            name: "density",
            ..
        }))
    ));
    assert!(matches!(
        p.push_disk(Vec2::new(f64::NAN, 0.0), 1e-3, 2100.0, Phase::Paste),
        Err(CoreError::Invalid(InvalidValue {
            name: "position.x",
            ..
        }))
    ));
    // 18–19: integrator
    assert!(matches!(
        IntegratorParams::new().with_damping(1.5),
        Err(IntegratorError::Invalid(_))
    ));
    assert!(matches!(
        TimeStepParams::new(0.0),
        Err(IntegratorError::Invalid(_))
    ));
    // 20–21: balanced solve
    assert!(matches!(
        BalanceParams::new(0.0, 100),
        Err(SceneError::Invalid(_))
    ));
    assert!(matches!(
        BalanceParams::new(1e-5, 0),
        Err(SceneError::Invalid(_))
    ));
}

#[test]
fn distributions_mixtures_and_genesis() {
    // 22–26: sieve curves and distributions
    assert!(matches!(
        SieveCurve::from_csv(""),
        Err(PackingError::EmptySieveCurve)
    ));
    assert!(matches!(
        SieveCurve::from_csv("diameter,passing\n1,100\n"),
        Err(PackingError::Csv { line: 1, .. })
    ));
    assert!(matches!(
        SieveCurve::from_csv("diameter [mm],passing [%]\n1,0\nx,100\n"),
        Err(PackingError::Csv { line: 3, .. })
    ));
    assert!(matches!(
        SieveCurve::from_csv("diameter [mm],passing [%]\n2,0\n1,100\n"),
        Err(PackingError::NonMonotoneSieveCurve { index: 1, .. })
    ));
    assert!(matches!(
        SieveCurve::from_csv("diameter [mm],passing [%]\n1,0\n2,90\n"),
        Err(PackingError::SieveCurveNotClosed { .. })
    ));
    assert!(matches!(
        SizeDistribution::Uniform {
            min: 2e-3,
            max: 1e-3
        }
        .validate(),
        Err(PackingError::Invalid(InvalidValue {
            name: "max diameter",
            ..
        }))
    ));
    // 28: fractions that do not add up
    let mut phases = paper_mixture(Paste::M20L30, 0.162e-3)
        .unwrap()
        .phases()
        .to_vec();
    phases[1].volume_fraction = 0.5;
    assert!(matches!(
        Mixture::new(phases),
        Err(PackingError::FractionsDoNotSumToOne { .. })
    ));
    // 29–30: genesis
    let mix = paper_mixture(Paste::M20L30, 0.162e-3).unwrap();
    let dense = GenesisParams {
        solid_fraction: 0.97,
        ..GenesisParams::paper(
            Geometry::QUICK_PRISM,
            mix.clone(),
            1,
            DEFAULT_INSTALLATION_GAP,
        )
        .unwrap()
    };
    assert!(
        matches!(generate(&dense), Err(PackingError::UnreachableSolidFraction { max, .. }) if max > 0.85 && max < 0.95)
    );
    let tiny = GenesisParams::paper(
        Geometry {
            width: 0.2e-3,
            height: 0.2e-3,
        },
        mix,
        1,
        DEFAULT_INSTALLATION_GAP,
    )
    .unwrap();
    assert!(matches!(
        generate(&tiny),
        Err(PackingError::ParticleTooLarge { .. })
    ));
}

#[test]
fn specimen_files() {
    // 31: a file that does not exist
    assert!(matches!(
        GeneratedSpecimen::load_json(&temp("none.json")),
        Err(PackingError::Io { .. })
    ));
    // 32: not JSON at all
    let f = temp("garbage.json");
    std::fs::write(&f, b"\x00\x01not json").unwrap();
    assert!(matches!(
        GeneratedSpecimen::load_json(&f),
        Err(PackingError::InvalidSpecimen(_))
    ));
    // 33: an empty binary file
    let f = temp("empty.bin");
    std::fs::write(&f, b"").unwrap();
    assert!(matches!(
        GeneratedSpecimen::load_binary(&f),
        Err(PackingError::InvalidSpecimen(_))
    ));
    // 34: a binary file whose length prefix claims 2^60 contacts
    let f = temp("huge.bin");
    let mut bytes = vec![1, 0, 0, 0]; // format
    bytes.extend_from_slice(&1.0f64.to_le_bytes());
    bytes.extend_from_slice(&(1u64 << 60).to_le_bytes());
    std::fs::write(&f, &bytes).unwrap();
    assert!(matches!(
        GeneratedSpecimen::load_binary(&f),
        Err(PackingError::InvalidSpecimen(_))
    ));
}

#[test]
fn indentation_files() {
    // 35: empty file
    assert!(matches!(read(""), Err(ind::IndentationError::Empty)));
    // 36: no depth column
    let no_depth = "Fn [mN],Time [s]\n".to_string() + &"1,0.1\n".repeat(20);
    assert!(matches!(
        read(&no_depth),
        Err(ind::IndentationError::MissingColumn { .. })
    ));
    // 37: a unit that is not a length on the depth column
    let wrong = "Pd [mN],Fn [mN]\n".to_string() + &"1,1\n".repeat(20);
    assert!(matches!(
        read(&wrong),
        Err(ind::IndentationError::WrongUnit { .. })
    ));
    // 38: NaN in the data
    let nan =
        "Pd [nm],Fn [mN]\n".to_string() + &"1,1\n".repeat(10) + "NaN,2\n" + &"1,1\n".repeat(10);
    assert!(matches!(
        read(&nan),
        Err(ind::IndentationError::NonFinite { .. })
    ));
    // 39: fewer than the points a fit needs
    assert!(matches!(
        read("Pd [nm],Fn [mN]\n1,1\n2,2\n"),
        Err(ind::IndentationError::TooFewPoints { .. })
    ));
}

#[test]
fn protocol_configuration_files() {
    use mesodem_protocols::{
        CompressionConfig, FlexureConfig, ProtocolConfig, ProtocolError, TensionConfig,
    };
    // 40: not TOML
    assert!(matches!(
        CompressionConfig::from_toml_str("platen_velocity = = 3"),
        Err(ProtocolError::Toml { .. })
    ));
    // 41: a misspelt key (unknown keys are errors, not silently ignored)
    assert!(matches!(
        TensionConfig::from_toml_str("grip_velocty = 0.01\n"),
        Err(ProtocolError::Toml { .. })
    ));
    // 42: a negative loading velocity
    assert!(matches!(
        CompressionConfig::from_toml_str("platen_velocity = -0.01\n"),
        Err(ProtocolError::Invalid(InvalidValue { name: "platen_velocity", value, .. })) if (value + 0.01).abs() < 1e-15
    ));
    // 43: a stop fraction outside (0, 1)
    assert!(matches!(
        TensionConfig::from_toml_str("post_peak_fraction = 1.5\n"),
        Err(ProtocolError::Invalid(InvalidValue {
            name: "post_peak_fraction",
            ..
        }))
    ));
    // 44: local damping of 1 or more in the run table
    assert!(matches!(
        FlexureConfig::from_toml_str("[run]\ndamping = 1.0\n"),
        Err(ProtocolError::Invalid(InvalidValue {
            name: "run.damping",
            ..
        }))
    ));
    // 45: a file that does not exist
    assert!(matches!(
        FlexureConfig::from_toml_file(&temp("no_such_config.toml")),
        Err(ProtocolError::Io { .. })
    ));
}

/// Runs `f`, which must fail, and checks that it failed in under a second (these checks run
/// before any DEM work, so a user learns of the mistake at once).
fn fast<T: std::fmt::Debug, E>(what: &str, f: impl FnOnce() -> Result<T, E>) -> E {
    let t = std::time::Instant::now();
    let r = f();
    let s = t.elapsed().as_secs_f64();
    assert!(s < 1.0, "{what}: {s} s");
    match r {
        Ok(v) => panic!("{what}: accepted ({v:?})"),
        Err(e) => e,
    }
}

#[test]
fn pipeline_inputs_before_any_dem_run() {
    use mesodem_calibration::{
        CalibrationError, IndentationSource, MixturePreset, PipelineConfig, SpecimenScale,
    };
    use mesodem_outputs::OutputError;
    use mesodem_runner::{
        RunnerError, check_indentation_folder, check_output_folder, preflight, read_mixture,
        thread_count,
    };
    let presets = [MixturePreset::m20l30()];
    let config = PipelineConfig::paper(SpecimenScale::Quick, 1);
    // 46: an output path that is a file
    let file = temp("a_file");
    std::fs::write(&file, b"x").unwrap();
    let e = fast("output is a file", || preflight(&presets, &config, &file));
    assert!(
        matches!(&e, RunnerError::Output(OutputError::Write { message, .. }) if message.contains("is a file")),
        "{e}"
    );
    // 47: an output folder that cannot be created (its parent is a file)
    let e = fast("uncreatable output", || {
        check_output_folder(&file.join("sub"))
    });
    assert!(
        matches!(&e, RunnerError::Output(OutputError::Write { message, .. }) if message.contains("cannot create")),
        "{e}"
    );
    // 48: --threads 0
    assert!(matches!(
        thread_count(Some(0)),
        Err(RunnerError::Threads { value: 0 })
    ));
    assert_eq!(thread_count(Some(3)).unwrap(), 3);
    // 49: an indentation folder with an unreadable curve: file, line and column named
    let dir = temp("curves");
    std::fs::create_dir_all(&dir).unwrap();
    let good = "Pd [nm],Fn [mN]\n".to_string()
        + &(1..=40)
            .map(|k| format!("{},{}\n", 10 * k, 0.01 * f64::from(k)))
            .collect::<String>();
    std::fs::write(dir.join("a.csv"), &good).unwrap();
    std::fs::write(dir.join("b.csv"), good.replacen("30,0.03", "30,0.0x3", 1)).unwrap();
    let e = fast("unreadable curve", || check_indentation_folder(&dir));
    let text = e.to_string();
    assert!(
        text.contains("b.csv") && text.contains("line 4, column 2"),
        "{text}"
    );
    let mut with_folder = config.clone();
    with_folder.indentation = Some(IndentationSource::Folder(dir.clone()));
    let out = temp("out_ok");
    let e = fast("unreadable curve, whole preflight", || {
        preflight(&presets, &with_folder, &out)
    });
    assert!(e.to_string().contains("b.csv"), "{e}");
    // 50: a mixture TOML with a misspelt key names the line and column
    let toml = temp("mixture.toml");
    std::fs::write(&toml, "name = \"x\"\nnot_a_field = 1\n").unwrap();
    let e = fast("mixture TOML", || read_mixture(&toml));
    assert!(e.to_string().contains("line"), "{e}");
    // 51: an unusable flexure setting is refused before genesis
    let mut bad = config.clone();
    bad.flexure.bracket = [5e6, 1e6];
    let e = fast("flexure bracket", || preflight(&presets, &bad, &out));
    assert!(
        matches!(e, RunnerError::Calibration(CalibrationError::Invalid(_))),
        "{e}"
    );
}

#[test]
fn ledger_folders() {
    use mesodem_calibration::{MixturePreset, PipelineConfig, SpecimenScale};
    use mesodem_runner::{
        LEDGER_FORMAT, LedgerError, LedgerFolder, MANIFEST, RESUME_DIR, ResumeMode, RunnerError,
    };
    let presets = [MixturePreset::m20l30()];
    let config = PipelineConfig::paper(SpecimenScale::Quick, 1);
    let dir = temp("resume");
    let _ = std::fs::remove_dir_all(&dir);
    // 52: nothing to resume
    let e = fast("no ledger", || {
        LedgerFolder::open(&dir, &presets, &config, ResumeMode::Continue)
    });
    assert!(
        matches!(e, RunnerError::Ledger(LedgerError::NoLedger { .. })),
        "{e}"
    );
    LedgerFolder::open(&dir, &presets, &config, ResumeMode::Fresh).unwrap();
    LedgerFolder::open(&dir, &presets, &config, ResumeMode::Continue).unwrap();
    // 53: changed inputs, each named: seed, scale, a contact-law input, a pipeline setting
    let mut seed = config.clone();
    seed.seed = 2;
    let mut scale = config.clone();
    scale.scale = SpecimenScale::Standard;
    let mut law = presets.clone();
    law[0].dem.paste_modulus *= 2.0;
    let mut setting = config.clone();
    setting.compression.max_iterations += 1;
    for (what, p, c) in [
        ("seeds", &presets, &seed),
        ("scale", &presets, &scale),
        ("contact laws", &law, &config),
        ("pipeline settings", &presets, &setting),
    ] {
        let e = fast(what, || {
            LedgerFolder::open(&dir, p.as_slice(), c, ResumeMode::Continue)
        });
        match &e {
            RunnerError::Ledger(LedgerError::Changed { what: w, .. }) => {
                assert_eq!(w, what, "{e}");
            }
            other => panic!("{what}: {other}"),
        }
    }
    // 54: a ledger folder of another format version
    let manifest = dir.join(RESUME_DIR).join(MANIFEST);
    let text = std::fs::read_to_string(&manifest).unwrap();
    let other = text.replacen(&format!("\"format\": {LEDGER_FORMAT}"), "\"format\": 99", 1);
    assert_ne!(text, other);
    std::fs::write(&manifest, other).unwrap();
    let e = fast("other version", || {
        LedgerFolder::open(&dir, &presets, &config, ResumeMode::Continue)
    });
    assert!(
        matches!(
            e,
            RunnerError::Ledger(LedgerError::Format { found: 99, .. })
        ),
        "{e}"
    );
    // 55: a manifest that is not JSON names line and column
    std::fs::write(&manifest, "{\n  \"format\": 1,\n  oops\n}").unwrap();
    let e = fast("bad manifest", || {
        LedgerFolder::open(&dir, &presets, &config, ResumeMode::Continue)
    });
    assert!(e.to_string().contains("line 3"), "{e}");
}

/// A full disk: a tiny tmpfs when this process may mount one (root on Linux), otherwise a
/// write error (ENOSPC) injected through the writer of `write_atomic_with`. Either way the
/// error is typed, the old file stays and no temporary is left.
#[test]
fn full_disk() {
    use mesodem_calibration::{MixturePreset, PipelineConfig, SpecimenScale};
    use mesodem_outputs::OutputError;
    use mesodem_runner::{RunnerError, preflight};
    // 56: injected
    let f = temp("full_disk_injected.txt");
    std::fs::write(&f, b"old").unwrap();
    let e = mesodem::core::atomic_write::write_atomic_with(&f, |w| {
        w.write_all(b"some")?;
        Err(std::io::Error::from_raw_os_error(28))
    })
    .unwrap_err();
    assert_eq!(e.raw_os_error(), Some(28));
    assert_eq!(std::fs::read(&f).unwrap(), b"old");
    // 57: a real full file system
    let mnt = temp("tmpfs");
    std::fs::create_dir_all(&mnt).unwrap();
    let mounted = std::process::Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=64k", "tmpfs"])
        .arg(&mnt)
        .stderr(std::process::Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !mounted {
        eprintln!("full_disk: no tmpfs (not root?); the injected write error above stands in");
        return;
    }
    let filler = vec![7u8; 4096];
    let mut fill = std::fs::File::create(mnt.join("filler")).unwrap();
    while fill.write_all(&filler).is_ok() {}
    drop(fill);
    let presets = [MixturePreset::m20l30()];
    let config = PipelineConfig::paper(SpecimenScale::Quick, 1);
    let out = mnt.join("out");
    let e = fast("full disk", || preflight(&presets, &config, &out));
    let umount = std::process::Command::new("umount").arg(&mnt).status();
    assert!(
        matches!(&e, RunnerError::Output(OutputError::Write { message, .. }) if message.contains("not writable") || message.contains("cannot create")),
        "{e}"
    );
    assert!(umount.is_ok_and(|s| s.success()));
}
