//! Servo-controlled compression into the post-peak (`servo_control`): set-point tracking, the
//! quiet post-peak and the snap-back to 30 % of the peak on a quick genesis prism (one run
//! shared by the three tests), bitwise
//! identity with the axial control when the switch is never reached, checkpoint resume and
//! thread count, and typed errors.

mod common;

use std::path::Path;
use std::sync::OnceLock;

use common::*;
use mesodem_core::InvalidValue;
use mesodem_packing::Geometry;
use mesodem_protocols::*;

fn bits<T: serde::Serialize + ?Sized>(x: &T) -> Vec<u8> {
    postcard::to_stdvec(x).unwrap()
}

fn servo(c: LateralControl) -> PlatenControl {
    PlatenControl::LateralStrainRate(c)
}

/// The quick genesis prism (M20L30, seed 5, σt = 15 MPa, c = 100 MPa) at the paper's platen
/// speed, switched at the default 30 MPa and stopped at 30 % of the peak (the stop):
/// through the peak into the post-peak in about 5.6e5 steps. Run once for the three tests that
/// read it.
fn quick_servo_run() -> &'static CompressionResult {
    static RUN: OnceLock<CompressionResult> = OnceLock::new();
    RUN.get_or_init(|| {
        let prism = genesis(Geometry::QUICK_PRISM, 5);
        let law = genesis_material(&prism, 15e6, 100e6, 0.35);
        let cfg = CompressionConfig {
            control: servo(LateralControl::default()),
            run: RunConfig {
                max_steps: 1_500_000,
                ..RunConfig::default()
            },
            ..CompressionConfig::default()
        };
        let t0 = std::time::Instant::now();
        let r = run_compression(&prism, law, law.linear, &cfg).unwrap();
        let m = &r.measurements;
        let s = r.servo.as_ref().unwrap();
        eprintln!(
            "servo: stop {:?}, {} steps, {:.1} s; peak {:.1} MPa at sample {}; gains {:?}; all \
             windows {:?}; quiet {:?}; post-peak energy {:?}; kicks at {:?}",
            m.stop,
            m.steps,
            t0.elapsed().as_secs_f64(),
            m.peak.unwrap().stress / 1e6,
            m.peak.unwrap().index,
            s.gains,
            s.all,
            s.quiet,
            r.post_peak_energy,
            s.kicks
        );
        r
    })
}

fn kinetic_ratio(c: &CurvePoint) -> f64 {
    c.kinetic_energy / c.stored_energy.max(f64::MIN_POSITIVE)
}

/// Whether no element broke from `span` seconds before sample `i` to it.
fn quiet_at(curve: &[CurvePoint], i: usize, span: f64) -> bool {
    let broken = |c: &CurvePoint| c.broken_tension + c.broken_shear;
    let from = curve
        .iter()
        .position(|c| c.time >= curve[i].time - span)
        .unwrap_or(i);
    broken(&curve[from]) == broken(&curve[i])
}

/// (ii) From the switch through the peak to the end of the post-peak branch the kinetic energy
/// stays below 1 % of the stored energy (the bound `trends.rs` asserts on the rising branch)
/// on every sample with no break in the settle-in 3τ before it (the quiet rule of the rate
/// windows, `ServoReport::quiet`): the servo itself causes no dynamic burst. Fracture bursts
/// are asserted only by the bound of (ii b): a group of a hundred or more joints breaking
/// within a few microseconds lifts K/U above 1 % under either control (docs/validation.md: 3
/// of 8 quick-prism seeds under the unfiltered servo, 5 of 8 under the filtered one, before
/// the peak), faster than any platen acts. The maximum over all samples is printed. The run
/// must really pass its
/// peak: the stress after the peak falls by more than the sampling noise of the quiet branch
/// (2 %, `trends.rs`).
#[test]
fn servo_reaches_the_post_peak_quasi_statically() {
    let r = quick_servo_run();
    let m = &r.measurements;
    assert_eq!(m.stop, StopReason::PostPeakDrop);
    let peak = m.peak.unwrap();
    let g = r.servo.as_ref().unwrap().gains;
    assert!(g.switch_index < peak.index && peak.index + 1 < r.curve.len());
    let after: f64 = r.curve[peak.index..]
        .iter()
        .map(|c| c.stress)
        .fold(f64::INFINITY, f64::min);
    let samples = g.switch_index..r.curve.len();
    let ku_all = samples
        .clone()
        .map(|i| kinetic_ratio(&r.curve[i]))
        .fold(0.0f64, f64::max);
    let quiet: Vec<usize> = samples
        .filter(|&i| quiet_at(&r.curve, i, g.settle_time))
        .collect();
    let ku = quiet
        .iter()
        .map(|&i| kinetic_ratio(&r.curve[i]))
        .fold(0.0f64, f64::max);
    eprintln!(
        "post-peak: lowest stress after the peak {:.1} % of it; after the switch max K/U \
         {ku:.2e} over {} quiet samples, {ku_all:.2e} over all {}",
        100.0 * after / peak.stress,
        quiet.len(),
        r.curve.len() - g.switch_index
    );
    assert!(after < 0.98 * peak.stress);
    // the bound says something only if the quiet rule leaves much of the run
    assert!(
        quiet.len() * 3 > r.curve.len() - g.switch_index,
        "{}",
        quiet.len()
    );
    assert!(ku < 0.01, "K/U {ku}");
    // the energy balance after the peak closes on the ledger's terms
    let e = r.post_peak_energy.unwrap();
    assert!(e.dissipated > 0.0 && e.dissipated.is_finite());
}

/// The relative error of the lateral strain rate over windows of `k` time constants on the
/// run's samples, as `ServoReport` measures it for k = 1 (quiet windows only).
fn quiet_error(r: &CompressionResult, k: f64) -> (usize, f64, f64) {
    let g = r.servo.as_ref().unwrap().gains;
    let (c, x) = (&r.curve, &r.samples);
    let ts = c[g.switch_index].time;
    let mut i = c.iter().position(|p| p.time >= ts + g.settle_time).unwrap();
    let mut errors = Vec::new();
    for j in i + 1..c.len() {
        let dt = c[j].time - c[i].time;
        if dt >= k * g.time_constant {
            if quiet_at(c, j, dt + g.settle_time) {
                let rate = (x[j].lateral_strain_median - x[i].lateral_strain_median) / dt;
                errors.push(rate / g.set_point - 1.0);
            }
            i = j;
        }
    }
    let n = errors.len();
    let rms = (errors.iter().map(|e| e * e).sum::<f64>() / n.max(1) as f64).sqrt();
    let max = errors.iter().map(|e| e.abs()).fold(0.0f64, f64::max);
    (n, rms, max)
}

/// (i) The lateral strain rate over windows of one time constant τ, after the settle-in 3τ,
/// on the windows without a break from 3τ before them (`ServoReport::quiet`), stays within
/// 10 % of the set-point. Longer windows are printed for the trade-off (fewer windows, each
/// averaging more).
#[test]
fn servo_holds_the_lateral_strain_rate_within_10_percent() {
    let r = quick_servo_run();
    let s = r.servo.as_ref().unwrap();
    for k in [1.0, 2.0, 3.0, 5.0] {
        let (n, rms, max) = quiet_error(r, k);
        eprintln!("windows of {k} τ: {n} quiet, rms {rms:.4}, max {max:.4}");
    }
    let (n, rms, max) = quiet_error(r, 1.0);
    assert_eq!(n, s.quiet.windows);
    assert!((rms - s.quiet.rms).abs() < 1e-12 && (max - s.quiet.max).abs() < 1e-12);
    assert!(s.quiet.windows >= 20, "{:?}", s.quiet);
    assert!(s.quiet.max < 0.10, "{:?}", s.quiet);
}

/// (ii b) The same run reaches the stop, 30 % of the peak, by the post-peak rule, along
/// a snap-back: after the peak the stress and the axial strain both fall (class II), the
/// platens retracting under the crack-arrest kicks. The kinetic energy after the peak stays
/// below 10 % of the stored energy on every sample, bursts included (the servo without kicks:
/// 1.19, a collapse from 139.6 MPa to 23 % within 7 µs). The 1 % is met only on the
/// quiet samples of (ii): the first microsecond of a crack run, before any platen can act,
/// already carries a few per cent (docs/validation.md).
#[test]
fn servo_run_to_30_percent_of_the_peak_is_a_bounded_snap_back() {
    let r = quick_servo_run();
    let m = &r.measurements;
    let peak = m.peak.unwrap();
    let s = r.servo.as_ref().unwrap();
    let after = &r.curve[peak.index..];
    let last = after[after.len() - 1];
    let ku = after.iter().map(kinetic_ratio).fold(0.0f64, f64::max);
    let kicks_after = s.kicks.iter().filter(|&&k| k >= peak.index).count();
    eprintln!(
        "to 30 %: stop {:?}, {} steps; peak {:.1} MPa at ε {:.3e}; end {:.1} % at ε {:.3e}, {} \
         samples ({:.1} µs) after the peak; max K/U after it {ku:.2e}; kicks {} ({} after the \
         peak); post-peak energy {:?}",
        m.stop,
        m.steps,
        peak.stress / 1e6,
        peak.strain,
        100.0 * last.stress / peak.stress,
        last.strain,
        after.len() - 1,
        1e6 * (last.time - after[0].time),
        s.kicks.len(),
        kicks_after,
        r.post_peak_energy
    );
    assert_eq!(m.stop, StopReason::PostPeakDrop);
    assert!(last.stress < 0.3 * peak.stress);
    // class II: the axial strain ends well below the peak's (not only the stress)
    assert!(
        last.strain < 0.8 * peak.strain,
        "{} vs {}",
        last.strain,
        peak.strain
    );
    assert!(kicks_after > 0);
    assert!(ku < 0.1, "K/U {ku}");
    assert!(r.post_peak_energy.unwrap().dissipated.is_finite());
}

fn brittle() -> mesodem_contact::FlatJointedMaterial {
    material(table(E_STAR, KAPPA), 15e6, 150e6, 0.35)
}

/// (iii) With the switch stress above the peak the servo never acts: the curve, samples and
/// measurements are bitwise those of the axial control with the same stop fraction.
#[test]
fn a_switch_above_the_peak_is_bitwise_the_axial_control() {
    let law = brittle();
    let sp = jittered(&law, 12, 24, 1e-4, false, 21);
    let axial = CompressionConfig {
        post_peak_fraction: 0.3,
        ..fast_compression(200_000)
    };
    let a = run_compression(&sp, law, law.linear, &axial).unwrap();
    let high = CompressionConfig {
        control: servo(LateralControl {
            switch_stress: 10.0 * a.measurements.peak.unwrap().stress,
            ..LateralControl::default()
        }),
        ..axial.clone()
    };
    let b = run_compression(&sp, law, law.linear, &high).unwrap();
    eprintln!(
        "axial: {} steps, peak {:.1} MPa, stop {:?}",
        a.measurements.steps,
        a.measurements.peak.unwrap().stress / 1e6,
        a.measurements.stop
    );
    assert!(b.servo.is_none());
    assert_eq!(bits(&a.curve), bits(&b.curve));
    assert_eq!(bits(&a.samples), bits(&b.samples));
    assert_eq!(bits(&a.measurements), bits(&b.measurements));
    // and the servo does act when switched below the peak
    let low = CompressionConfig {
        control: servo(LateralControl::default()),
        ..axial.clone()
    };
    let c = run_compression(&sp, law, law.linear, &low).unwrap();
    assert!(c.servo.is_some());
    assert_ne!(bits(&a.curve), bits(&c.curve));
}

fn servo_config(path: Option<&Path>, every: u64, resume: bool) -> CompressionConfig {
    let mut c = CompressionConfig {
        control: servo(LateralControl {
            max_lateral_strain: Some(1e-3),
            ..LateralControl::default()
        }),
        ..fast_compression(60_000)
    };
    c.run.checkpoint = path.map(|p| CheckpointConfig {
        path: p.to_path_buf(),
        every_steps: every,
        resume,
        every_seconds: None,
    });
    c
}

fn result_bits(r: &CompressionResult) -> Vec<u8> {
    let mut r = r.clone();
    r.config.run.checkpoint = None;
    r.config.run.threads = 1;
    bits(&r)
}

/// (iv) A servo run resumed on 2 threads from a checkpoint taken after the switch is bitwise
/// the uninterrupted 1-thread run (the servo's state is rebuilt from the saved samples).
#[test]
fn servo_run_resumed_on_two_threads_is_bitwise_the_uninterrupted_run() {
    let law = brittle();
    let sp = jittered(&law, 12, 24, 1e-4, false, 21);
    let plain = run_compression(&sp, law, law.linear, &servo_config(None, 1, false)).unwrap();
    let g = plain.servo.as_ref().unwrap().gains;
    let steps = plain.measurements.steps;
    let switch_step = plain.curve[g.switch_index].step;
    eprintln!(
        "servo lattice: {steps} steps, stop {:?}, switch at step {switch_step}",
        plain.measurements.stop
    );
    // one checkpoint, half-way between the switch and the end
    let every = (switch_step + steps) / 2;
    assert!(switch_step < every && 2 * every > steps);
    let dir = scratch_dir("servo", "resume");
    let path = dir.join("run.ckpt");
    let written = run_compression(
        &sp,
        law,
        law.linear,
        &servo_config(Some(&path), every, false),
    )
    .unwrap();
    assert_eq!(result_bits(&written), result_bits(&plain));
    let mut cfg = servo_config(Some(&path), every, true);
    cfg.run.threads = 2;
    let resumed = run_compression(&sp, law, law.linear, &cfg).unwrap();
    assert_eq!(result_bits(&resumed), result_bits(&plain));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// (v) Invalid servo settings are typed errors naming the field.
#[test]
fn invalid_servo_settings_name_the_field() {
    for (text, field) in [
        (
            "[control.LateralStrainRate]\nswitch_stress = -1.0\n",
            "control.switch_stress",
        ),
        (
            "[control.LateralStrainRate]\nset_point = 0.0\n",
            "control.set_point",
        ),
        (
            "[control.LateralStrainRate]\npost_peak_fraction = 1.0\n",
            "control.post_peak_fraction",
        ),
        (
            "[control.LateralStrainRate]\nmax_lateral_strain = 2.0\n",
            "control.max_lateral_strain",
        ),
    ] {
        match CompressionConfig::from_toml_str(text) {
            Err(ProtocolError::Invalid(InvalidValue { name, .. })) => assert_eq!(name, field),
            other => panic!("{text}: {other:?}"),
        }
    }
    assert!(matches!(
        CompressionConfig::from_toml_str("[control.LateralStrainRate]\ngain = 1.0\n"),
        Err(ProtocolError::Toml { .. })
    ));
    let c = CompressionConfig::from_toml_str("[control.LateralStrainRate]\n").unwrap();
    assert_eq!(c.control, servo(LateralControl::default()));
    assert_eq!(
        CompressionConfig::from_toml_str(&c.to_toml_string().unwrap()).unwrap(),
        c
    );
    assert_eq!(CompressionConfig::default().control, PlatenControl::Axial);
}
