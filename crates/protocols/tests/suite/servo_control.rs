//! Servo-controlled compression into the post-peak (`servo_control`) on a quick genesis prism
//! (M20L30, seed 5; one run shared by the tests that read it): (a) set-point tracking after
//! the switch; (b) the post-peak reached to 30 % of the peak, K/U < 1 % on the quiet samples,
//! the crack-arrest kicks only after the peak; (c) the curve to the peak bitwise the servo's
//! without kicks, and with the switch above the peak bitwise the axial control (peak
//! included). Also on a lattice: checkpoint resume across thread counts, and typed errors.

use std::path::Path;
use std::sync::OnceLock;

use crate::common::*;
use mesodem_core::InvalidValue;
use mesodem_protocols::*;

fn bits<T: serde::Serialize + ?Sized>(x: &T) -> Vec<u8> {
    postcard::to_stdvec(x).unwrap()
}

fn servo(c: LateralControl) -> PlatenControl {
    PlatenControl::LateralStrainRate(c)
}

/// The quick prism under `control`, stopped at 30 % of the peak or at `max_steps`.
fn quick_run(control: PlatenControl, max_steps: u64) -> CompressionResult {
    let (prism, law) = quick_prism();
    let cfg = CompressionConfig {
        control,
        post_peak_fraction: 0.3,
        run: RunConfig {
            max_steps,
            ..RunConfig::default()
        },
        ..CompressionConfig::default()
    };
    run_compression(prism, law, law.linear, &cfg).unwrap()
}

/// The quick prism under the default servo (switched at 30 MPa, kicks on, stopped at 30 % of
/// the peak, the stop): through the peak into the post-peak in about 3.8e5 steps.
/// Run once for the tests that read it.
fn quick_servo_run() -> &'static CompressionResult {
    static RUN: OnceLock<CompressionResult> = OnceLock::new();
    RUN.get_or_init(|| {
        let t0 = std::time::Instant::now();
        let r = quick_run(servo(LateralControl::default()), 1_500_000);
        let m = &r.measurements;
        let s = r.servo.as_ref().unwrap();
        eprintln!(
            "servo: stop {:?}, {} steps, {:.1} s; peak {:.2} MPa at sample {}; gains {:?}; all \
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

/// The quick prism under axial control, stopped at 30 % of the peak (as the servo run).
fn quick_axial_run() -> &'static CompressionResult {
    static RUN: OnceLock<CompressionResult> = OnceLock::new();
    RUN.get_or_init(|| quick_run(PlatenControl::Axial, 1_500_000))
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
/// windows, `ServoTracking::quiet`): the servo itself causes no dynamic burst. Fracture bursts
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
/// run's samples, as `ServoTracking` measures it for k = 1 (quiet windows only).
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
/// on the windows without a break from 3τ before them (`ServoTracking::quiet`), stays within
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
    let split = s.around(r.measurements.peak.unwrap().index);
    eprintln!(
        "windows of 1 τ around the peak: quiet before {:?}, quiet after {:?}, all after {:?}",
        split.quiet_before, split.quiet_after, split.all_after
    );
    assert!(split.quiet_before.windows + split.quiet_after.windows <= s.quiet.windows);
}

/// (ii b) The same run reaches the stop, 30 % of the peak, by the post-peak rule, and
/// the crack-arrest kicks act only after the peak: every kick starts at a sample more than 30 %
/// below the running maximum of the stress (the gate), after the peak sample. K/U after the
/// peak over all samples, bursts included, is printed, not asserted: the crack run through
/// the peak of this μ = 0 prism is dynamic before any platen can act (max K/U 0.29 with the
/// kicks, 0.49 without, docs/validation.md); the quasi-static bound is the 1 % of (ii) on the
/// quiet samples, as `trends.rs` bounds only the branch before the first softening.
#[test]
fn servo_reaches_30_percent_of_the_peak_with_kicks_after_it_only() {
    let r = quick_servo_run();
    let m = &r.measurements;
    let peak = m.peak.unwrap();
    let s = r.servo.as_ref().unwrap();
    let after = &r.curve[peak.index..];
    let last = after[after.len() - 1];
    let ku = after.iter().map(kinetic_ratio).fold(0.0f64, f64::max);
    eprintln!(
        "to 30 %: stop {:?}, {} steps; peak {:.2} MPa at sample {}, ε {:.3e}; end {:.1} % at ε \
         {:.3e}, {} samples ({:.1} µs) after the peak; max K/U after it {ku:.2e}; kicks at {:?}; \
         post-peak energy {:?}",
        m.stop,
        m.steps,
        peak.stress / 1e6,
        peak.index,
        peak.strain,
        100.0 * last.stress / peak.stress,
        last.strain,
        after.len() - 1,
        1e6 * (last.time - after[0].time),
        s.kicks,
        r.post_peak_energy
    );
    assert_eq!(m.stop, StopReason::PostPeakDrop);
    assert!(last.stress < 0.3 * peak.stress);
    assert!(!s.kicks.is_empty());
    for &k in &s.kicks {
        let top = r.curve[..=k]
            .iter()
            .map(|c| c.stress)
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(
            k > peak.index && r.curve[k].stress < 0.7 * top,
            "kick at {k}"
        );
    }
    assert!(r.post_peak_energy.unwrap().dissipated > 0.0);
}

/// (ii c) The post-peak requirement on the same run, sharp: the run ends by its 30 %
/// stop or a strain limit, at least one quiet window of τ starts at or after the peak and every
/// such window holds the set-point within 10 %, and K/U stays below 1 % (`trends.rs`' bound) on
/// the quiet samples after the peak, of which there are at least one window's worth.
///
/// **Open (issue 28), so ignored.** Today's controller has no quiet window after the peak
/// (the prism reaches 27.2 % of the peak 19.7 µs after it, under one τ = 42.9 µs). The
/// probes of docs/validation.md ("the post-peak of the quick prism is a collapse at fixed
/// platens") find no platen control that meets it on this μ = 0 prism: with the platens held
/// fixed from the first sample with breaks the stress still falls to 35.7 %, K/U passes 1 %
/// 0.22–0.66 µs after the first break (before a P wave from the nearer platen gets there, at
/// a sampling of 0.1 µs), and a collapse arrested by an oracle retraction reloads elastically
/// and collapses again. Run with `--ignored` to see where it
/// stands; the collapse's timeline is printed.
#[test]
#[ignore = "issue 28 open: no platen control follows the μ = 0 quick prism's post-peak collapse (docs/validation.md)"]
fn servo_holds_the_set_point_after_the_peak() {
    let r = quick_servo_run();
    let s = r.servo.as_ref().unwrap();
    let peak = r.measurements.peak.unwrap();
    let c = &r.curve;
    let broken = |i: usize| c[i].broken_tension + c[i].broken_shear;
    let first = (peak.index + 1..c.len()).find(|&i| broken(i) > broken(i - 1));
    let above = |f: f64| (peak.index..c.len()).find(|&i| c[i].stress < f * peak.stress);
    let hot = (peak.index..c.len()).find(|&i| kinetic_ratio(&c[i]) > 0.01);
    let split = s.around(peak.index);
    let g = s.gains;
    let quiet: Vec<usize> = (peak.index..c.len())
        .filter(|&i| quiet_at(c, i, g.settle_time))
        .collect();
    let ku = quiet
        .iter()
        .map(|&i| kinetic_ratio(&c[i]))
        .fold(0.0f64, f64::max);
    eprintln!(
        "after the peak (sample {}): first sample with breaks {first:?}, first K/U > 1 % at \
         {hot:?}, below 70 % at {:?}, below 30 % at {:?}; quiet windows after it {:?}; {} quiet \
         samples after it, max K/U there {ku:.2e}; stop {:?}",
        peak.index,
        above(0.7),
        above(0.3),
        split.quiet_after,
        quiet.len(),
        r.measurements.stop
    );
    assert!(matches!(
        r.measurements.stop,
        StopReason::PostPeakDrop | StopReason::LateralStrainLimit | StopReason::StrainLimit
    ));
    assert!(split.quiet_after.windows >= 1, "{:?}", split.quiet_after);
    assert!(split.quiet_after.max < 0.10, "{:?}", split.quiet_after);
    let dt = c[1].time - c[0].time;
    assert!(
        quiet.len() as f64 * dt >= g.time_constant,
        "{}",
        quiet.len()
    );
    assert!(ku < 0.01, "K/U {ku}");
}

/// (iii a) The kicks leave the curve to the peak as it is: the run without them
/// (`crack_arrest = false`), stopped at the sample of the first kick, is bitwise the run with
/// them up to there (curve, samples), peak included.
#[test]
fn kicks_leave_the_curve_to_the_peak_bitwise_as_the_slow_law() {
    let r = quick_servo_run();
    let first = r.servo.as_ref().unwrap().kicks[0];
    let slow = quick_run(
        servo(LateralControl {
            crack_arrest: false,
            ..LateralControl::default()
        }),
        r.curve[first].step,
    );
    let n = slow.curve.len();
    eprintln!(
        "without kicks to sample {first}: {n} samples, peak {:.2} MPa at sample {}; with: {:.2} \
         MPa at {}",
        slow.measurements.peak.unwrap().stress / 1e6,
        slow.measurements.peak.unwrap().index,
        r.measurements.peak.unwrap().stress / 1e6,
        r.measurements.peak.unwrap().index
    );
    assert_eq!(n, first + 1);
    assert_eq!(bits(&slow.curve), bits(&r.curve[..n]));
    assert_eq!(bits(&slow.samples), bits(&r.samples[..n]));
    assert_eq!(
        bits(&slow.measurements.peak),
        bits(&r.measurements.peak),
        "peak"
    );
    assert!(slow.servo.unwrap().kicks.is_empty());
}

/// (iii b) On the quick prism, with the switch stress above the axial control's peak, the servo
/// (kicks on) never acts: curve, samples and measurements, the peak with them, are bitwise the
/// axial control's. The servo's own peak (switched at 30 MPa) is printed beside it: lateral
/// control changes the path after the switch, and a single run's peak then differs within the
/// prism's chaotic scatter (docs/validation.md: seed 5 over 1 % changes of the platen speed,
/// 132–150 MPa axial, 112–140 MPa servo).
#[test]
fn a_switch_above_the_peak_is_bitwise_the_axial_control_on_the_quick_prism() {
    let a = quick_axial_run();
    let peak = a.measurements.peak.unwrap();
    let b = quick_run(
        servo(LateralControl {
            switch_stress: 1.5 * peak.stress,
            ..LateralControl::default()
        }),
        1_500_000,
    );
    let s = quick_servo_run().measurements.peak.unwrap();
    eprintln!(
        "axial: {} steps, peak {:.2} MPa at ε {:.3e}, stop {:?}; servo from 30 MPa: peak {:.2} \
         MPa at ε {:.3e} ({:+.1} %)",
        a.measurements.steps,
        peak.stress / 1e6,
        peak.strain,
        a.measurements.stop,
        s.stress / 1e6,
        s.strain,
        100.0 * (s.stress / peak.stress - 1.0)
    );
    assert!(b.servo.is_none());
    assert_eq!(bits(&a.measurements.peak), bits(&b.measurements.peak));
    assert_eq!(bits(&a.curve), bits(&b.curve));
    assert_eq!(bits(&a.samples), bits(&b.samples));
    assert_eq!(bits(&a.measurements), bits(&b.measurements));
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
