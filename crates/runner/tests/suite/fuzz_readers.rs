//! Fuzz targets for the calibration readers: the TOML scene file of one protocol run and the
//! mixture presets (JSON and TOML). Random bytes and mutated valid files give a value that
//! validates again, or a typed `RunnerError`, never a panic. Cases: `MESODEM_FUZZ_CASES`
//! (default 512).

use std::sync::LazyLock;

use mesodem_calibration::MixturePreset;
use mesodem_core::fuzz;
use mesodem_runner::{RunSpec, parse_mixture};
use proptest::prelude::*;

/// The documented scene, with a rig table that sets run and checkpoint keys too.
const SCENE: &str = "protocol = \"Compression\"\nmixture = \"M20L30\"\nscale = \"Quick\"\nseed = 7\n\n[strengths]\ntensile_strength = 15e6\ncohesion = 180e6\nfriction_angle_deg = 11.35\n\n[compression]\npost_peak_fraction = 0.7\nmax_strain = 0.01\nregion = [1.0, 0.6]\n\n[compression.run]\ndamping = 0.1\nsample_every = 100\nmax_steps = 2000000\n\n[compression.run.checkpoint]\npath = \"compression.ckpt\"\nevery_steps = 100000\nresume = true\n";

static PRESET_JSON: LazyLock<Vec<u8>> =
    LazyLock::new(|| serde_json::to_vec_pretty(&MixturePreset::m20l30()).unwrap());
static PRESET_TOML: LazyLock<Vec<u8>> = LazyLock::new(|| {
    toml::to_string(&MixturePreset::f17_5m7_5l5())
        .unwrap()
        .into_bytes()
});

#[test]
fn the_valid_files_read_back() {
    let s = RunSpec::from_toml_str(SCENE, "scene").unwrap();
    let ck = s.compression.unwrap().run.checkpoint.unwrap();
    assert_eq!((ck.every_steps, ck.resume), (100_000, true));
    let text = |b: &[u8]| String::from_utf8(b.to_vec()).unwrap();
    assert_eq!(
        parse_mixture(&text(&PRESET_JSON), true, "json").unwrap(),
        MixturePreset::m20l30()
    );
    assert_eq!(
        parse_mixture(&text(&PRESET_TOML), false, "toml").unwrap(),
        MixturePreset::f17_5m7_5l5()
    );
}

proptest! {
    #![proptest_config(fuzz::config())]

    /// Scene TOML.
    #[test]
    fn fuzz_scene_toml(bytes in fuzz::input(SCENE.as_bytes().to_vec(), 1024)) {
        match RunSpec::from_toml_str(&String::from_utf8_lossy(&bytes), "fuzz") {
            Ok(s) => {
                if let Some(c) = &s.compression {
                    prop_assert!(mesodem_protocols::ProtocolConfig::validate(c).is_ok());
                }
            }
            // every error is a typed `CalibrationError` (parse, range or consistency)
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }

    /// Mixture preset, JSON.
    #[test]
    fn fuzz_preset_json(bytes in fuzz::input(PRESET_JSON.clone(), 2048)) {
        match parse_mixture(&String::from_utf8_lossy(&bytes), true, "fuzz") {
            Ok(p) => prop_assert!(p.validate().is_ok()),
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }

    /// Mixture preset, TOML.
    #[test]
    fn fuzz_preset_toml(bytes in fuzz::input(PRESET_TOML.clone(), 2048)) {
        match parse_mixture(&String::from_utf8_lossy(&bytes), false, "fuzz") {
            Ok(p) => prop_assert!(p.validate().is_ok()),
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }
}
