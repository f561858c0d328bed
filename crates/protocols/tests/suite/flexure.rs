//! Four-point flexure on a bonded hexagonal lattice beam: elastic slope vs Timoshenko theory
//! with E and ν measured in compression on the same packing; equal support reactions; the
//! slope on a pin and roller against frictional supports.

use crate::common::*;
use mesodem_contact::LinearLaw;
use mesodem_protocols::*;
use std::sync::OnceLock;
use std::time::Instant;

const R: f64 = 0.05e-3;

fn quick_beam_config(max_deflection_over_span: f64) -> FlexureConfig {
    FlexureConfig {
        max_deflection_over_span,
        seat_damping: Some(0.7),
        ..FlexureConfig::default().scaled(0.2)
    }
}

/// E, ν of the lattice beam's packing (same lattice, same law) from compression tensors,
/// measured once per test binary.
fn lattice_moduli() -> (f64, f64) {
    static MODULI: OnceLock<(f64, f64)> = OnceLock::new();
    *MODULI.get_or_init(|| {
        let law = strong();
        let prism = prism(&law, 20, 46, R);
        let rc = run_compression(
            &prism,
            law,
            law.linear,
            &CompressionConfig {
                region: [0.6, 0.6],
                ..elastic_compression(3e-4)
            },
        )
        .unwrap();
        (rc.region_modulus.unwrap(), rc.region_poisson_ratio.unwrap())
    })
}

/// The elastic four-point flexure of the 90 × 23 lattice beam with `supports` and walls
/// `walls`, and its wall time (s).
fn lattice_flexure(supports: SupportKind, walls: LinearLaw) -> (FlexureResult, f64) {
    let law = strong();
    let sp = beam(&law, 90, 23, R);
    let t0 = Instant::now();
    let cfg = FlexureConfig {
        supports,
        ..quick_beam_config(1.5e-4)
    };
    let r = run_flexure(&sp, law, walls, &cfg).unwrap();
    (r, t0.elapsed().as_secs_f64())
}

/// Timoshenko's mid-span stiffness P/δ of the run's beam (N/m) in the packing's E, ν.
fn timoshenko_stiffness(r: &FlexureResult) -> f64 {
    let (e, nu) = lattice_moduli();
    1.0 / four_point_compliance(r.span, 0.5 * (r.span - r.load_span), r.depth, 1.0, e, nu)
}

#[test]
fn elastic_slope_agrees_with_timoshenko_and_reactions_are_equal() {
    let law = strong();
    let sp = beam(&law, 90, 23, R);
    let (r, wall) = lattice_flexure(SupportKind::Frictional, law.linear);
    let (e, nu) = lattice_moduli();
    let k_th = timoshenko_stiffness(&r);
    let k_rel = r.relative_stiffness.unwrap();
    let k_abs = r.stiffness.unwrap();
    let m = &r.measurements;
    let last = r.samples.last().unwrap();
    let react = last.support_reactions;
    eprintln!(
        "flexure: n = {}, seat {} cycles (ratio {:.1e}), {} loading steps, dt {:.2e}, {wall:.1} s; \
         span {:.3e}, depth {:.3e}; E {e:.4e}, nu {nu:.4}; slope rel {k_rel:.4e} ({:+.2} % vs \
         Timoshenko {k_th:.4e}), abs {k_abs:.4e} ({:+.2} %); EB only {:.4e}; reactions {:?} \
         (asym {:.2e}), load {:.4e}; gauges {:?}",
        sp.particles.len(),
        r.seating.cycles,
        r.seating.ratio,
        m.steps,
        m.time_step,
        r.span,
        r.depth,
        100.0 * (k_rel / k_th - 1.0),
        100.0 * (k_abs / k_th - 1.0),
        {
            let a = 0.5 * (r.span - r.load_span);
            let i = r.depth.powi(3) / 12.0;
            48.0 * e * i / (a * (3.0 * r.span * r.span - 4.0 * a * a))
        },
        react,
        (react[0] - react[1]).abs() / (react[0] + react[1]),
        last.load,
        r.gauge_sizes
    );
    let peak = m.peak.unwrap();
    let k_over_u = r.curve[..=peak.index]
        .iter()
        .filter(|p| p.stress >= 0.2 * peak.stress && p.stored_energy > 0.0)
        .map(|p| p.kinetic_energy / p.stored_energy)
        .fold(0.0, f64::max);
    eprintln!("max K/U from 20 % of the largest load on: {k_over_u:.2e}");
    assert!(k_over_u < 0.01);
    assert!((k_rel / k_th - 1.0).abs() < 0.10);
    assert!((react[0] - react[1]).abs() < 0.01 * 0.5 * (react[0] + react[1]));
    assert!(((react[0] + react[1]) / last.load - 1.0).abs() < 0.05);
}

/// The pin and roller (frictionless walls) against frictional supports (μ = 0.5, the
/// calibration's) on the elastic lattice beam: the relative mid-span slope agrees with
/// Timoshenko's at least as well; friction on both supports stiffens the beam (arch action).
#[test]
fn pin_and_roller_slope_agrees_with_timoshenko_at_least_as_well_as_frictional_supports() {
    let frictional = LinearLaw::deformability(table(E_STAR, KAPPA), 0.5).unwrap();
    let frictionless = strong().linear;
    let (pinned, wp) = lattice_flexure(SupportKind::PinAndRoller, frictionless);
    let (held, wh) = lattice_flexure(SupportKind::Frictional, frictional);
    let error = |r: &FlexureResult| r.relative_stiffness.unwrap() / timoshenko_stiffness(r) - 1.0;
    let (ep, eh) = (error(&pinned), error(&held));
    eprintln!(
        "relative slope vs Timoshenko: pin and roller, μ 0: {:+.2} % (span {:.4e}, load span \
         {:.4e}, {wp:.1} s); frictional, μ 0.5: {:+.2} % (span {:.4e}, {wh:.1} s); absolute: \
         {:.4e} / {:.4e} N/m",
        100.0 * ep,
        pinned.span,
        pinned.load_span,
        100.0 * eh,
        held.span,
        pinned.stiffness.unwrap(),
        held.stiffness.unwrap()
    );
    assert!(ep.abs() < 0.10);
    assert!(
        ep.abs() <= eh.abs(),
        "pin and roller {ep:+.4}, frictional {eh:+.4}"
    );
}
