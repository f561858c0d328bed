//! Configurations: paper defaults, TOML round trip, validation naming the field.

use mesodem_core::InvalidValue;
use mesodem_protocols::*;

#[test]
fn defaults_are_the_papers_values() {
    let f = FlexureConfig::default();
    assert!((f.punch_velocity - 5e-3).abs() < 1e-15);
    assert!((f.support_inset - 2.5e-3).abs() < 1e-15);
    assert!((f.load_span_fraction - 1.0 / 3.0).abs() < 1e-15);
    let c = CompressionConfig::default();
    assert!((c.platen_velocity - 10e-3).abs() < 1e-15);
    assert!((c.post_peak_fraction - 0.7).abs() < 1e-15);
    assert!((c.modulus_window[0] - 0.1).abs() < 1e-15 && (c.modulus_window[1] - 0.4).abs() < 1e-15);
    let t = TensionConfig::default();
    assert!((t.grip_velocity - 10e-3).abs() < 1e-15);
    assert!((t.grip_fraction - 0.05).abs() < 1e-15);
    assert!((c.run.damping - 0.1).abs() < 1e-15);
    assert!((f.seat_tolerance - 1e-5).abs() < 1e-20);
}

#[test]
fn toml_round_trip_and_partial_files() {
    let f = FlexureConfig::default().scaled(0.2);
    let text = f.to_toml_string().unwrap();
    assert_eq!(FlexureConfig::from_toml_str(&text).unwrap(), f);
    let c =
        CompressionConfig::from_toml_str("platen_velocity = 0.02\n[run]\nthreads = 2\n").unwrap();
    assert!((c.platen_velocity - 0.02).abs() < 1e-15);
    assert_eq!(c.run.threads, 2);
    assert!((c.post_peak_fraction - 0.7).abs() < 1e-15);
    let t = TensionConfig::from_toml_str("max_strain = 1e-3\n").unwrap();
    assert_eq!(t.max_strain, Some(1e-3));
    let dir = std::env::temp_dir().join("mesodem-protocols-config-test.toml");
    std::fs::write(&dir, "deflection_reference = \"Supports\"\n").unwrap();
    let f2 = FlexureConfig::from_toml_file(&dir).unwrap();
    assert_eq!(f2.deflection_reference, DeflectionReference::Supports);
    let _ = std::fs::remove_file(&dir);
}

#[test]
fn invalid_values_name_the_field_and_range() {
    let e = CompressionConfig::from_toml_str("post_peak_fraction = 1.5\n").unwrap_err();
    assert!(matches!(
        e,
        ProtocolError::Invalid(InvalidValue {
            name: "post_peak_fraction",
            ..
        })
    ));
    let e = TensionConfig::from_toml_str("[run]\ndamping = -0.1\n").unwrap_err();
    assert!(matches!(
        e,
        ProtocolError::Invalid(InvalidValue {
            name: "run.damping",
            ..
        })
    ));
    let e = FlexureConfig::from_toml_str("modulus_window = [0.4, 0.1]\n").unwrap_err();
    assert!(matches!(
        e,
        ProtocolError::Invalid(InvalidValue {
            name: "modulus_window",
            ..
        })
    ));
    assert!(matches!(
        CompressionConfig::from_toml_str("no_such_key = 1\n"),
        Err(ProtocolError::Toml { .. })
    ));
    assert!(matches!(
        CompressionConfig::from_toml_file(std::path::Path::new("/nonexistent/x.toml")),
        Err(ProtocolError::Io { .. })
    ));
    let e =
        TensionConfig::from_toml_str("section_fraction = 0.8\ngrip_fraction = 0.2\n").unwrap_err();
    assert!(matches!(
        e,
        ProtocolError::Invalid(InvalidValue {
            name: "section_fraction",
            ..
        })
    ));
}
