//! Confined (biaxial) compression (issue 28, point 3) on the quick genesis prism of the paper's
//! mixture (M20L30, 4 × 8 mm, 366 particles, seed 5; σt = 15 MPa, c = 100 MPa, φ = 0.35 rad,
//! the servo and trend tests' material) at the default platen speed: the side walls hold σ₃
//! within 2 % between fracture events, σ₃ = 0 gives the uniaxial peak, the peak rises
//! with σ₃ by more than σ₃ (φ > 0). On a jittered lattice: checkpoint and resume are
//! bitwise, 1 and 2 threads agree bitwise, invalid configurations are typed errors.

use crate::common::*;
use mesodem_contact::{FlatJointedMaterial, LinearLaw};
use mesodem_protocols::*;
use std::sync::OnceLock;
use std::time::Instant;

fn confined(sigma3: f64) -> BiaxialConfig {
    BiaxialConfig {
        confining_stress: sigma3,
        ..BiaxialConfig::default()
    }
}

/// The quick prism in its material at σ₃ = `sigma3` (Pa), the default platen speed; reported.
fn quick_biaxial(sigma3: f64) -> BiaxialResult {
    let (prism, law) = quick_prism();
    let t0 = Instant::now();
    let r = run_biaxial(prism, law, law.linear, &confined(sigma3)).unwrap();
    let label = format!("σ3 = {} MPa", sigma3 / 1e6);
    report(&label, &r, t0.elapsed().as_secs_f64());
    r
}

/// The quick prism at σ₃ = 0, run once for the two tests that read it.
fn unconfined() -> &'static BiaxialResult {
    static RUN: OnceLock<BiaxialResult> = OnceLock::new();
    RUN.get_or_init(|| quick_biaxial(0.0))
}

fn report(label: &str, r: &BiaxialResult, seconds: f64) {
    let m = &r.measurements;
    eprintln!(
        "{label}: confinement {} steps, walls {:?} MPa; peak q {:.2} MPa, σ1 {:.2} MPa at ε {:.3e}, \
         σ3 at peak {:.3} MPa; confinement error up to the peak {:?} (max {:?} Pa), over the \
         steady samples {:?} ({:?} of the samples); ν {:?}; stop {:?} after {} steps, {seconds:.1} s",
        r.confinement.steps,
        r.confinement.wall_stresses.map(|s| s / 1e6),
        m.peak.unwrap().stress / 1e6,
        r.peak_axial_stress.unwrap() / 1e6,
        m.peak.unwrap().strain,
        r.peak_confining_stress.unwrap() / 1e6,
        r.confinement_error,
        r.max_confinement_deviation,
        r.steady_confinement_error,
        r.steady_samples,
        r.poisson_ratio,
        m.stop,
        m.steps
    );
}

/// At σ₃ = 10 MPa the confinement stage brings all four walls within 0.5 % of σ₃, and the
/// side walls then hold the mean σ₃ within 2 % (the criterion) at every steady sample
/// up to the peak, one in whose sampling interval no element broke (measured 0.7 % on
/// 2026-12-24, over 1,902 of the 2,020 samples). In the fracture bursts (tens of breaks in
/// 100 steps) the specimen dilates faster than the proportional servo follows and the walls
/// read a transient excess for one to three samples: the maximum over every sample up to the
/// peak is reported (measured 4.9 %) and bounded at 10 %.
#[test]
fn the_side_walls_hold_sigma3_within_2_percent_up_to_the_peak() {
    let r = quick_biaxial(10e6);
    assert_eq!(r.measurements.stop, StopReason::PostPeakDrop);
    assert!(r.confinement.steps > 0);
    assert!(
        r.confinement
            .wall_stresses
            .iter()
            .all(|s| (s / 10e6 - 1.0).abs() <= 0.005)
    );
    assert!(r.confinement.balanced_ratio <= 1e-3);
    let [steady, all] = r.steady_samples.unwrap();
    assert!(steady >= 20 && steady * 10 >= 9 * all, "{steady} of {all}");
    assert!(r.steady_confinement_error.unwrap() < 0.02);
    assert!(r.confinement_error.unwrap() < 0.10);
    // q = σ1 − σ3,m at every sample
    for (c, x) in r.curve.iter().zip(&r.samples) {
        assert!((c.stress - (x.axial_stress - x.confining_stress)).abs() <= 1e-6 * x.axial_stress);
    }
    let csv = r.curve_csv();
    assert_eq!(csv.lines().count(), r.curve.len() + 1);
    assert!(csv.starts_with("step,time_s,axial_strain,lateral_strain,axial_stress_pa"));
}

/// With σ₃ = 0 the side walls only give way, and the peak is the uniaxial compression's
/// within 10 %: the lower end of the ±10–25 % band by which any change of the trajectory
/// moves a quick prism's compression peak (docs/performance.md, "Compression peaks are
/// trajectory-chaotic"). Measured +5.1 % (150.2 against 142.9 MPa).
#[test]
fn without_confinement_the_peak_is_the_uniaxial_one() {
    let (u, r) = (quick_uniaxial(), unconfined());
    let (uniaxial, biaxial) = (
        u.measurements.peak.unwrap().stress,
        r.peak_axial_stress.unwrap(),
    );
    eprintln!(
        "uniaxial {:.2} MPa, biaxial σ3 = 0 {:.2} MPa ({:+.1} %)",
        uniaxial / 1e6,
        biaxial / 1e6,
        100.0 * (biaxial / uniaxial - 1.0)
    );
    assert_eq!(r.confinement.steps, 0);
    assert!(r.confinement_error.is_none());
    assert!((biaxial / uniaxial - 1.0).abs() < 0.10);
}

/// σ₁ at the peak rises with σ₃ by more than σ₃ itself (k > 1, φ > 0): 0 → 20 MPa. Measured
/// σ1 150.2 → 226.3 MPa, k ≈ 3.8 between the two (the four-point fit gives 3.1).
#[test]
fn the_peak_rises_with_the_confining_stress() {
    let at_20 = quick_biaxial(20e6);
    let mut points = Vec::new();
    for r in [unconfined(), &at_20] {
        assert_eq!(r.measurements.stop, StopReason::PostPeakDrop);
        points.push(r.strength_point().unwrap());
    }
    let [[s0, p0], [s1, p1]] = [points[0], points[1]];
    assert!(p1 - p0 > s1 - s0, "{points:?}");
    let fit = fit_mohr_coulomb(&points, 0.95).unwrap();
    assert!(fit.friction_angle > 0.0 && fit.cohesion > 0.0);
    assert!(fit.cohesion_interval.is_none(), "two points: no interval");
}

fn brittle() -> FlatJointedMaterial {
    material(table(E_STAR, KAPPA), 15e6, 150e6, 0.35)
}

fn walls() -> LinearLaw {
    wall_law(table(E_STAR, KAPPA))
}

/// A jittered lattice prism (10 × 20 disks) at ten times the default platen speed, σ₃ = 10 MPa,
/// to an axial strain of 3e-3.
fn fast_config() -> BiaxialConfig {
    BiaxialConfig {
        platen_velocity: 0.1,
        max_strain: 3e-3,
        run: RunConfig {
            sample_every: 50,
            max_steps: 200_000,
            ..RunConfig::default()
        },
        ..confined(10e6)
    }
}

fn bits(r: &BiaxialResult) -> Vec<u8> {
    let mut r = r.clone();
    r.config.run.checkpoint = None;
    r.config.run.threads = 1;
    postcard::to_stdvec(&r).unwrap()
}

#[test]
fn resumed_from_its_checkpoint_and_on_two_threads_is_bitwise_the_plain_run() {
    let law = brittle();
    let sp = jittered(&law, 10, 20, 1e-4, false, 3);
    let cfg = fast_config();
    let t0 = Instant::now();
    let plain = run_biaxial(&sp, law, walls(), &cfg).unwrap();
    let m = &plain.measurements;
    eprintln!(
        "jittered prism: confinement {} steps, loading {} steps, stop {:?}, {:.2} s",
        plain.confinement.steps,
        m.steps,
        m.stop,
        t0.elapsed().as_secs_f64()
    );
    assert_eq!(m.stop, StopReason::StrainLimit);

    let run = |c: &BiaxialConfig| run_biaxial(&sp, law, walls(), c).unwrap();
    let rerun = Rerun::new(|c| &mut c.run, run, bits);
    let mut mid = rerun.checkpoint_at_mid_run("biaxial", &cfg, &plain, m.steps);
    let ck = BiaxialCheckpoint::<FlatJointedMaterial, LinearLaw>::read(&mid.path).unwrap();
    assert_eq!(ck.protocol, "biaxial");
    assert_eq!(ck.progress.as_ref().unwrap().steps, mid.every);
    assert_eq!(ck.stage, plain.confinement);

    rerun.resumed_on_two_threads(&mut mid, &plain);
    // another confining stress's checkpoint is refused
    let mut other = mid.with.clone();
    other.confining_stress = 20e6;
    let e = run_biaxial(&sp, law, walls(), &other).unwrap_err();
    assert!(is_other_run(&e), "{e}");
    std::fs::remove_dir_all(&mid.dir).unwrap();
}

#[test]
fn invalid_configurations_are_typed_errors() {
    let named = |text: &str| invalid_field(BiaxialConfig::from_toml_str, text);
    assert_eq!(named("confining_stress = -1.0\n"), "confining_stress");
    assert_eq!(named("confining_stress = nan\n"), "confining_stress");
    assert_eq!(named("platen_velocity = 0.0\n"), "platen_velocity");
    assert_eq!(named("post_peak_fraction = 1.0\n"), "post_peak_fraction");
    assert_eq!(named("max_strain = 0.0\n"), "max_strain");
    assert_eq!(
        named("confinement_tolerance = 0.0\n"),
        "confinement_tolerance"
    );
    assert_eq!(
        named("confinement_max_steps = 0\n"),
        "confinement_max_steps"
    );
    assert_eq!(named("wall_overhang = 0.0\n"), "wall_overhang");
    assert!(matches!(
        BiaxialConfig::from_toml_str("sigma3 = 1.0\n"),
        Err(ProtocolError::Toml { .. })
    ));
    let c = BiaxialConfig::from_toml_str("confining_stress = 40e6\n").unwrap();
    assert_eq!(
        BiaxialConfig::from_toml_str(&c.to_toml_string().unwrap()).unwrap(),
        c
    );
    // a confinement stage cut short is a typed error naming its figures
    let law = brittle();
    let sp = jittered(&law, 10, 20, 1e-4, false, 3);
    let short = BiaxialConfig {
        confinement_max_steps: 10,
        ..fast_config()
    };
    let e = run_biaxial(&sp, law, walls(), &short).unwrap_err();
    assert!(
        matches!(e, ProtocolError::NotConfined { steps: 10, .. }),
        "{e}"
    );
}
