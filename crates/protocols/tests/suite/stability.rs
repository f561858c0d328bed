//! Stiff and extreme cases run to their stop rule or return a typed error, never NaN:
//! 100× aggregate/paste stiffness contrast, 10× the default velocity, σt → 0, zero damping,
//! and the step cap.

use crate::common::*;
use mesodem_contact::{ElasticProps, PhaseTable};
use mesodem_protocols::*;

fn finite_curve(curve: &[CurvePoint]) -> bool {
    curve.iter().all(|p| {
        p.stress.is_finite()
            && p.strain.is_finite()
            && p.kinetic_energy.is_finite()
            && p.stored_energy.is_finite()
    })
}

/// The stop rules of a loading test: the post-peak drop, the strain cap, the step cap.
const LOADING_STOPS: [StopReason; 3] = [
    StopReason::PostPeakDrop,
    StopReason::StrainLimit,
    StopReason::MaxSteps,
];

/// The case `name` ended by one of the stop rules `rules` with a finite curve.
fn assert_ended_by(name: &str, curve: &[CurvePoint], stop: StopReason, rules: &[StopReason]) {
    assert!(finite_curve(curve), "{name}");
    assert!(rules.contains(&stop), "{name}: {stop:?}");
}

fn check(name: &str, r: Result<CompressionResult, ProtocolError>) {
    match r {
        Ok(r) => {
            let m = &r.measurements;
            eprintln!(
                "{name}: stop {:?} after {} steps, peak {:.3e} Pa, breaks {:?}",
                m.stop,
                m.steps,
                m.peak.map_or(f64::NAN, |p| p.stress),
                m.breaks
            );
            assert!(finite_curve(&r.curve));
            assert!(serde_json::to_string(&r).is_ok());
        }
        Err(e) => eprintln!("{name}: typed error: {e}"),
    }
}

fn small_run() -> RunConfig {
    RunConfig {
        max_steps: 400_000,
        ..RunConfig::default()
    }
}

#[test]
fn stiffness_contrast_100x_runs_to_the_stop_rule() {
    let materials = PhaseTable {
        paste: ElasticProps::new(E_STAR, KAPPA).unwrap(),
        aggregate: ElasticProps::new(100.0 * E_STAR, KAPPA).unwrap(),
    };
    let law = material(materials, 15e6, 150e6, 0.35);
    let sp = jittered(&law, 10, 20, 1e-4, false, 3);
    let cfg = TensionConfig {
        run: small_run(),
        ..TensionConfig::default()
    };
    let r = run_tension(&sp, law, &cfg).unwrap();
    eprintln!(
        "contrast 100x tension: dt {:.3e}, stop {:?}, {} steps, peak {:?}",
        r.measurements.time_step,
        r.measurements.stop,
        r.measurements.steps,
        r.measurements.peak.map(|p| p.stress)
    );
    assert!(r.measurements.finished());
    assert!(finite_curve(&r.curve));
}

#[test]
fn ten_times_the_velocity_runs_to_the_stop_rule() {
    let law = material(table(E_STAR, KAPPA), 15e6, 150e6, 0.35);
    let sp = jittered(&law, 10, 20, 1e-4, false, 5);
    let cfg = TensionConfig {
        grip_velocity: 0.1,
        run: small_run(),
        ..TensionConfig::default()
    };
    let r = run_tension(&sp, law, &cfg).unwrap();
    eprintln!(
        "tension 10x: stop {:?}, {} steps, peak {:?}",
        r.measurements.stop, r.measurements.steps, r.measurements.peak
    );
    assert!(r.measurements.finished());
    assert!(finite_curve(&r.curve));
}

#[test]
fn vanishing_tensile_strength_falls_apart_gracefully() {
    let law = material(table(E_STAR, KAPPA), 1e-3, 1e-3, 0.35);
    let sp = jittered(&law, 10, 20, 1e-4, false, 9);
    let cfg = TensionConfig {
        run: small_run(),
        ..TensionConfig::default()
    };
    match run_tension(&sp, law, &cfg) {
        Ok(r) => {
            eprintln!(
                "σt→0 tension: stop {:?}, {} steps, peak {:?}, breaks {:?}",
                r.measurements.stop,
                r.measurements.steps,
                r.measurements.peak.map(|p| p.stress),
                r.measurements.breaks
            );
            assert!(finite_curve(&r.curve));
            assert!(r.measurements.breaks.total() > 0);
        }
        Err(e) => eprintln!("σt→0 tension: typed error {e}"),
    }
    let cfg = CompressionConfig {
        run: small_run(),
        ..CompressionConfig::default()
    };
    check(
        "σt→0 compression",
        run_compression(&sp, law, law.linear, &cfg),
    );
}

#[test]
fn zero_damping_runs_to_the_stop_rule_or_a_typed_error() {
    let law = material(table(E_STAR, KAPPA), 15e6, 150e6, 0.35);
    let sp = jittered(&law, 10, 20, 1e-4, false, 13);
    let cfg = CompressionConfig {
        run: RunConfig {
            damping: 0.0,
            ..small_run()
        },
        ..CompressionConfig::default()
    };
    check("zero damping", run_compression(&sp, law, law.linear, &cfg));
}

#[test]
fn step_cap_returns_an_unfinished_result() {
    let law = strong();
    let sp = prism(&law, 6, 10, 1e-4);
    let cfg = capped_compression(500);
    let r = run_compression(&sp, law, law.linear, &cfg).unwrap();
    assert_eq!(r.measurements.stop, StopReason::MaxSteps);
    assert_eq!(r.measurements.steps, 500);
    assert!(matches!(
        r.measurements.require_finished(),
        Err(ProtocolError::NotFinished { max_steps: 500 })
    ));
}

/// The four extreme cases of the lab tests beyond the paper: (name, law, platen speed (m/s),
/// damping): 100× aggregate/paste stiffness contrast, 10× the default speed, σt = c → 0 and
/// zero damping.
fn extreme_cases() -> [(&'static str, mesodem_contact::FlatJointedMaterial, f64, f64); 4] {
    let contrast = PhaseTable {
        paste: ElasticProps::new(E_STAR, KAPPA).unwrap(),
        aggregate: ElasticProps::new(100.0 * E_STAR, KAPPA).unwrap(),
    };
    [
        (
            "contrast 100x",
            material(contrast, 15e6, 150e6, 0.35),
            0.1,
            0.1,
        ),
        (
            "10x speed",
            material(table(E_STAR, KAPPA), 15e6, 150e6, 0.35),
            0.1,
            0.1,
        ),
        (
            "σt = c → 0",
            material(table(E_STAR, KAPPA), 1e-3, 1e-3, 0.35),
            0.01,
            0.1,
        ),
        (
            "zero damping",
            material(table(E_STAR, KAPPA), 15e6, 150e6, 0.35),
            0.01,
            0.0,
        ),
    ]
}

/// The run settings of the lab tests' extreme cases: local damping `damping`, sampled every 50
/// steps, capped at 4·10⁵ steps.
fn extreme_run(damping: f64) -> RunConfig {
    RunConfig {
        damping,
        sample_every: 50,
        max_steps: 400_000,
        ..RunConfig::default()
    }
}

/// Runs `run` on a jittered lattice prism of 10 × 20 particles (genesis seed `seed` + the
/// case's index) under each of the [`extreme_cases`]: a result goes to `check` with the case's
/// name, a typed error is printed (the case ended without NaN or a hang).
fn on_extreme_prisms<R, E: std::fmt::Display>(
    test: &str,
    seed: u64,
    run: impl Fn(&TestSpecimen, mesodem_contact::FlatJointedMaterial, f64, f64) -> Result<R, E>,
    check: impl Fn(&str, R),
) {
    for (k, (name, law, velocity, damping)) in extreme_cases().into_iter().enumerate() {
        let sp = jittered(&law, 10, 20, 1e-4, false, seed + k as u64);
        match run(&sp, law, velocity, damping) {
            Ok(r) => check(name, r),
            Err(e) => eprintln!("{test} {name}: typed error: {e}"),
        }
    }
}

/// The Brazilian test (ISRM jaws, a jittered lattice disk of about 500 particles, carved from
/// a square) under the same extreme cases: 100× aggregate/paste contrast, 10× the default
/// platen speed, σt = c → 0 and zero damping. Each ends by its stop rule (post-peak drop or
/// the displacement cap) with a finite curve, or with a typed error; never NaN or a hang (the
/// step cap bounds every run).
#[test]
fn brazilian_extreme_cases_end_by_their_stop_rule() {
    let disk = |law: &mesodem_contact::FlatJointedMaterial, seed: u64| {
        let sq = jittered(law, 26, 30, 1e-4, false, seed);
        let c = 0.5 * (sq.min + sq.max);
        sq.carve_disk(c, 4.8e-3).unwrap()
    };
    let config = |velocity: f64, damping: f64| BrazilianConfig {
        jaws: Jaws::Curved,
        platen_velocity: velocity,
        run: extreme_run(damping),
        ..BrazilianConfig::default()
    };
    let cases = extreme_cases();
    for (k, (name, law, velocity, damping)) in cases.into_iter().enumerate() {
        let sp = disk(&law, 31 + k as u64);
        let walls = mesodem_contact::LinearLaw::deformability(table(E_STAR, KAPPA), 0.5).unwrap();
        match run_brazilian(&sp, law, walls, &config(velocity, damping)) {
            Ok(r) => {
                let m = &r.measurements;
                eprintln!(
                    "brazilian {name}: stop {:?} after {} steps, σ_sp {:?}, breaks {:?}",
                    m.stop, m.steps, r.splitting_strength, m.breaks
                );
                assert_ended_by(name, &r.curve, m.stop, &LOADING_STOPS);
                assert!(
                    r.splitting_strength
                        .is_none_or(|s| s.is_finite() && s >= 0.0)
                );
            }
            Err(e) => eprintln!("brazilian {name}: typed error: {e}"),
        }
    }
}

/// The biaxial test (σ₃ = 10 MPa, a jittered lattice prism of 200 particles, capped at an
/// axial strain of 2 %) under the same extreme cases: 100× aggregate/paste contrast, 10× the
/// default platen speed, σt = c → 0 and zero damping. Each ends by its stop rule (post-peak
/// drop or the strain cap) with finite curves, σ₁ and σ₃ readings included, or with a typed
/// error (a confinement stage that cannot balance is [`ProtocolError::NotConfined`]); never
/// NaN or a hang (the step caps of both stages bound every run). The 100× contrast prism
/// ends with that error: its walls ring (module `wall_servo`). Without damping the specimen
/// keeps its elastic waves and its balanced ratio stays near 2.6e-2 (measured): that case
/// ends its confinement at a balanced ratio of 0.05 instead of 1e-3.
#[test]
fn biaxial_extreme_cases_end_by_their_stop_rule() {
    let config = |velocity: f64, damping: f64| BiaxialConfig {
        confining_stress: 10e6,
        confinement_balance: if damping > 0.0 { 1e-3 } else { 0.05 },
        platen_velocity: velocity,
        confinement_max_steps: 400_000,
        run: extreme_run(damping),
        ..BiaxialConfig::default()
    };
    on_extreme_prisms(
        "biaxial",
        41,
        |sp, law, velocity, damping| run_biaxial(sp, law, law.linear, &config(velocity, damping)),
        |name, r| {
            let m = &r.measurements;
            eprintln!(
                "biaxial {name}: confinement {} steps, stop {:?} after {} steps, σ1 peak {:?}, \
             confinement error {:?} (steady {:?}), breaks {:?}",
                r.confinement.steps,
                m.stop,
                m.steps,
                r.peak_axial_stress,
                r.confinement_error,
                r.steady_confinement_error,
                m.breaks
            );
            assert_ended_by(
                name,
                &r.curve,
                m.stop,
                &[StopReason::PostPeakDrop, StopReason::StrainLimit],
            );
            assert!(
                r.samples.iter().all(|s| s.axial_stress.is_finite()
                    && s.confining_stress.is_finite()
                    && s.lateral_strain.is_finite()),
                "{name}"
            );
            assert!(serde_json::to_string(&r).is_ok());
        },
    );
}

/// Compression under the lateral-strain-rate servo (`LateralControl::default`: the switch at
/// 30 MPa, gains derived from the specimen) on a jittered lattice prism of 200 particles,
/// stopped at 30 % of the peak after it, under the same extreme cases: 100× aggregate/paste
/// contrast, 10× the default platen speed, σt = c → 0 (the switch stress is never reached:
/// the run stays under axial control and has no servo reading) and zero damping. Each ends by
/// a stop rule of the servo run (post-peak drop, a strain cap, the step cap, or the servo's
/// `LateralControlLost`) with a finite curve and finite servo and post-peak figures, or with a
/// typed error; never NaN or a hang.
#[test]
fn servo_compression_extreme_cases_end_by_their_stop_rule() {
    let config = |velocity: f64, damping: f64| CompressionConfig {
        control: PlatenControl::LateralStrainRate(LateralControl::default()),
        platen_velocity: velocity,
        post_peak_fraction: 0.3,
        run: extreme_run(damping),
        ..CompressionConfig::default()
    };
    on_extreme_prisms(
        "servo",
        51,
        |sp, law, velocity, damping| {
            run_compression(sp, law, law.linear, &config(velocity, damping))
        },
        |name, r| {
            let m = &r.measurements;
            eprintln!(
                "servo {name}: stop {:?} after {} steps, peak {:?} Pa, servo {}, set-point \
                 error (quiet) {:?}, post-peak {:?}",
                m.stop,
                m.steps,
                m.peak.map(|p| p.stress),
                r.servo.is_some(),
                r.servo.as_ref().map(|s| s.quiet),
                r.post_peak_energy
            );
            assert_ended_by(
                name,
                &r.curve,
                m.stop,
                &[
                    StopReason::PostPeakDrop,
                    StopReason::StrainLimit,
                    StopReason::LateralStrainLimit,
                    StopReason::MaxSteps,
                    StopReason::LateralControlLost,
                ],
            );
            let reached = m.peak.is_some_and(|p| p.stress >= 30e6);
            assert_eq!(
                r.servo.is_some(),
                reached,
                "{name}: the servo acts past 30 MPa"
            );
            if let Some(s) = &r.servo {
                let g = serde_json::to_value(s).unwrap();
                assert!(all_finite(&g), "{name}: {g}");
            }
            if let Some(e) = &r.post_peak_energy {
                let energies = [
                    e.platen_work,
                    e.stored_change,
                    e.kinetic_change,
                    e.dissipated,
                ];
                assert!(energies.iter().all(|x| x.is_finite()), "{name}: {e:?}");
            }
            assert!(serde_json::to_string(&r).is_ok());
        },
    );
}

/// Direct tension continued into the softening branch (stopped at 5 % of the peak, as the lab
/// tests' softening rig) on a jittered lattice prism of 200 particles, under the same extreme
/// cases. Each ends by its stop rule with a finite curve, and where a peak was passed its
/// crack opening and fracture energy are finite and G_F ≥ 0; or it ends with a typed error;
/// never NaN or a hang.
#[test]
fn softening_tension_extreme_cases_end_by_their_stop_rule() {
    let config = |velocity: f64, damping: f64| TensionConfig {
        post_peak_fraction: 0.05,
        grip_velocity: velocity,
        run: extreme_run(damping),
        ..TensionConfig::default()
    };
    on_extreme_prisms(
        "softening",
        61,
        |sp, law, velocity, damping| run_tension(sp, law, &config(velocity, damping)),
        |name, r| {
            let m = &r.measurements;
            let g = r.crack_opening.as_ref().and_then(|c| c.fracture_energy);
            eprintln!(
                "softening {name}: stop {:?} after {} steps, peak {:?} Pa, G_F {:?}",
                m.stop,
                m.steps,
                m.peak.map(|p| p.stress),
                g
            );
            assert_ended_by(name, &r.curve, m.stop, &LOADING_STOPS);
            if let Some(g) = g {
                assert!(
                    g.value.is_finite() && g.value >= 0.0,
                    "{name}: G_F {:?}",
                    g.value
                );
                assert!(g.opening_at_peak.is_finite() && g.final_opening.is_finite());
                assert!(g.final_stress_fraction.is_finite());
            }
            assert!(serde_json::to_string(&r).is_ok());
        },
    );
}

/// Every number in a JSON value is finite (serde_json writes a non-finite float as null, so
/// a null counts as not finite).
fn all_finite(v: &serde_json::Value) -> bool {
    match v {
        serde_json::Value::Null => false,
        serde_json::Value::Number(n) => n.as_f64().is_some_and(f64::is_finite),
        serde_json::Value::Array(a) => a.iter().all(all_finite),
        serde_json::Value::Object(o) => o.values().all(all_finite),
        _ => true,
    }
}
