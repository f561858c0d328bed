//! The servo's figures by the TOML route (`RunSpec::run`, what `protocol_from_toml` writes as
//! `compression_servo.json`): a small servo compression described by a run file gives the
//! set-point tracking, the energy after the peak and K/U of the same run through the
//! protocols' Rust API, bit for bit, and their JSON reads back bit for bit; a compression run
//! under axial control has none.

use mesodem_calibration::{ServoReading, material, wall_law};
use mesodem_protocols::{
    CompressionConfig, CurvePoint, LateralControl, PlatenControl, RateError, RateWindow, RunConfig,
    run_compression,
};
use mesodem_runner::RunSpec;

/// The shipped servo scene.
const SERVO_SCENE: &str = include_str!("../../scenes/compression_servo_quick.toml");

fn bits<T: serde::Serialize + ?Sized>(x: &T) -> Vec<u8> {
    postcard::to_stdvec(x).unwrap()
}

/// The shipped servo scene on weaker bonds (σt 5 MPa, c 40 MPa) switched at 10 MPa, the
/// platens at 40 mm/s: through its peak (35 MPa) to 30 % of it in 45,000 steps (3.4 s of one
/// core in release).
fn small_servo_scene() -> String {
    SERVO_SCENE
        .replace("platen_velocity = 10e-3", "platen_velocity = 40e-3")
        .replace("tensile_strength = 15e6", "tensile_strength = 5e6")
        .replace("cohesion = 180e6", "cohesion = 40e6")
        .replace("switch_stress = 30e6", "switch_stress = 10e6")
}

#[test]
fn servo_figures_by_toml_are_the_rust_apis_and_their_json_reads_back() {
    let t0 = std::time::Instant::now();
    let text = small_servo_scene();
    let spec = RunSpec::from_toml_str(&text, "small servo scene").unwrap();
    let out = spec.run().unwrap();
    let servo = out.servo.as_ref().expect("a servo run has its reading");

    // the same run through the Rust API: the rig written out, the specimen's own law with the
    // run's strengths, the platens' wall law
    let cfg = CompressionConfig {
        platen_velocity: 40e-3,
        run: RunConfig {
            damping: 0.1,
            ..RunConfig::default()
        },
        control: PlatenControl::LateralStrainRate(LateralControl {
            switch_stress: 10e6,
            post_peak_fraction: 0.3,
            crack_arrest: true,
            ..LateralControl::default()
        }),
        ..CompressionConfig::default()
    };
    assert_eq!(out.settings.compression, cfg);
    let prism = &out.specimen.specimen;
    let base = &prism.provenance.law;
    let law = material(
        base,
        &spec.strengths.strengths(),
        out.settings.joint_friction,
        out.settings.interface_strength_factor,
    )
    .unwrap();
    let walls = wall_law(base, out.settings.platen_friction).unwrap();
    let r = run_compression(prism, law, walls, &cfg).unwrap();
    let peak = r.measurements.peak.unwrap();
    eprintln!(
        "small servo scene: {} particles, stop {:?} after {} steps, peak {:.2} MPa at sample {} \
         of {}; {:.1} s for both runs",
        prism.particles.len(),
        r.measurements.stop,
        r.measurements.steps,
        peak.stress / 1e6,
        peak.index,
        r.curve.len(),
        t0.elapsed().as_secs_f64()
    );

    // the run passes its switch and its peak: tracking windows and a post-peak
    let tracking = r.servo.as_ref().expect("the switch stress is reached");
    assert!(tracking.all.windows > 0, "{:?}", tracking.all);
    assert!(tracking.gains.switch_index < peak.index && peak.index + 1 < r.curve.len());
    assert!(r.post_peak_energy.is_some());

    // the TOML route's figures are the result's, bit for bit
    assert_eq!(bits(&servo.tracking), bits(&r.servo));
    assert_eq!(bits(&servo.post_peak_energy), bits(&r.post_peak_energy));
    // the windows on either side of the peak (ending at or before it, starting at or after
    // it): their count and largest relative error, recomputed from the windows
    let split = servo
        .tracking_around_peak
        .expect("the switch stress is reached");
    let errors = |keep: &dyn Fn(&RateWindow) -> bool| {
        let e: Vec<f64> = tracking
            .windows
            .iter()
            .filter(|w| keep(w))
            .map(|w| (w.rate / tracking.gains.set_point - 1.0).abs())
            .collect();
        (e.len(), e.iter().copied().fold(0.0, f64::max).to_bits())
    };
    let before = errors(&|w| w.quiet && w.end <= peak.index);
    let after = errors(&|w| w.quiet && w.start >= peak.index);
    let all_after = errors(&|w| w.start >= peak.index);
    let read = |e: RateError| (e.windows, e.max.to_bits());
    assert_eq!(read(split.quiet_before), before);
    assert_eq!(read(split.quiet_after), after);
    assert_eq!(read(split.all_after), all_after);
    eprintln!("windows around the peak: {split:?}");
    let k = &servo.kinetic_ratio;
    assert_eq!(k.at_peak.to_bits(), peak.kinetic_to_stored.to_bits());
    let (mut max, mut at) = (f64::NEG_INFINITY, 0);
    for (i, c) in r.curve.iter().enumerate().skip(peak.index + 1) {
        if c.kinetic_to_stored() > max {
            (max, at) = (c.kinetic_to_stored(), i);
        }
    }
    let m = k.max_after_peak.expect("samples after the peak");
    assert_eq!((m.ratio.to_bits(), m.index), (max.to_bits(), at));
    // the quiet maximum: no break from the settle-in 3τ before the sample to it
    let broken = |c: &CurvePoint| c.broken_tension + c.broken_shear;
    let quiet = r.curve[peak.index + 1..]
        .iter()
        .filter(|c| {
            let from = r
                .curve
                .iter()
                .find(|p| p.time >= c.time - tracking.gains.settle_time);
            from.is_none_or(|p| broken(p) == broken(c))
        })
        .map(CurvePoint::kinetic_to_stored)
        .reduce(f64::max);
    assert_eq!(
        k.max_quiet_after_peak.map(f64::to_bits),
        quiet.map(f64::to_bits)
    );
    assert_eq!(
        bits(servo),
        bits(&ServoReading::of(&r).expect("a servo result"))
    );

    // the JSON protocol_from_toml writes reads back bit for bit, with the documented fields
    let json = serde_json::to_string_pretty(servo).unwrap();
    let back: ServoReading = serde_json::from_str(&json).unwrap();
    assert_eq!(bits(&back), bits(servo));
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    for key in ["tracking", "post_peak_energy", "kinetic_ratio"] {
        assert!(v.get(key).is_some(), "{key} missing from {json}");
    }
    for key in ["gains", "all", "quiet", "windows", "kicks"] {
        assert!(v["tracking"].get(key).is_some(), "tracking.{key}");
    }
    for key in [
        "platen_work",
        "stored_change",
        "kinetic_change",
        "dissipated",
    ] {
        assert!(
            v["post_peak_energy"].get(key).is_some(),
            "post_peak_energy.{key}"
        );
    }
    for key in ["at_peak", "max_after_peak", "max_quiet_after_peak"] {
        assert!(v["kinetic_ratio"].get(key).is_some(), "kinetic_ratio.{key}");
    }
}

#[test]
fn an_axial_compression_by_toml_has_no_servo_figures() {
    // the shipped axial scene, stopped early by an axial-strain limit
    let text = include_str!("../../scenes/compression_quick.toml").replace(
        "post_peak_fraction = 0.7",
        "post_peak_fraction = 0.7\nmax_strain = 2e-4",
    );
    let spec = RunSpec::from_toml_str(&text, "axial scene").unwrap();
    assert_eq!(
        spec.compression.as_ref().map(|c| c.control),
        Some(PlatenControl::Axial)
    );
    let out = spec.run().unwrap();
    assert!(out.servo.is_none());
}
