//! Oliver–Pharr on synthetic curves of known E_r, H, m and area function.

use mesodem_core::InvalidValue;
use mesodem_indentation::synthetic::{SyntheticCurveParams, synthetic_curve};
use mesodem_indentation::{
    AreaFunction, CalibratedSeries, IdealBerkovich, IndentationError, OliverPharrParams,
    StiffnessAt, ThermalDrift, oliver_pharr,
};

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

/// Pure power law, ideal tip: S, h_c, A_c, E_r, H, m exact to round-off.
#[test]
fn pure_power_law_gives_exact_stiffness_and_contact_depth() {
    let sp = SyntheticCurveParams::default();
    let (curve, truth) = synthetic_curve(&sp, &IdealBerkovich).unwrap();
    let r = oliver_pharr(&curve, &IdealBerkovich, &OliverPharrParams::default()).unwrap();
    println!(
        "noise-free: S {:e}, h_c {:e}, E_r {:e}",
        rel(r.stiffness, truth.stiffness),
        rel(r.contact_depth, truth.contact_depth),
        rel(r.reduced_modulus, sp.reduced_modulus)
    );
    assert!(rel(r.h_max, truth.h_max) < 1e-14);
    assert!(
        rel(r.stiffness, truth.stiffness) < 1e-8,
        "S {}",
        rel(r.stiffness, truth.stiffness)
    );
    assert!(rel(r.contact_depth, truth.contact_depth) < 1e-9);
    assert!(rel(r.fit.m, sp.unloading_exponent) < 1e-8);
    assert!(rel(r.fit.h_f, truth.h_f) < 1e-9);
    assert!(rel(r.reduced_modulus, sp.reduced_modulus) < 1e-8);
    assert!(rel(r.hardness, sp.hardness) < 1e-8);
}

/// Several (E_r, H, m) and a calibrated five-term series: recovered within 0.1 % (in fact ~1e-8).
#[test]
fn calibrated_area_function_recovers_properties() {
    let tip = CalibratedSeries::from_nm(&[24.5, 5.0e4, 5.0e4, -1.0e4, 2.0e3]).unwrap();
    for (er, h, m) in [(20e9, 0.5e9, 1.2), (31e9, 0.865e9, 1.4), (45e9, 1.2e9, 1.9)] {
        let sp = SyntheticCurveParams {
            reduced_modulus: er,
            hardness: h,
            unloading_exponent: m,
            ..Default::default()
        };
        let (curve, truth) = synthetic_curve(&sp, &tip).unwrap();
        let r = oliver_pharr(&curve, &tip, &OliverPharrParams::default()).unwrap();
        assert!(rel(tip.area(r.contact_depth), truth.contact_area) < 1e-8);
        assert!(
            rel(r.reduced_modulus, er) < 1e-3 && rel(r.reduced_modulus, er) < 1e-7,
            "E_r {}",
            rel(r.reduced_modulus, er)
        );
        assert!(rel(r.hardness, h) < 1e-7);
        assert!(rel(r.fit.m, m) < 1e-7);
        // With the ideal-tip assumption instead the modulus is off by far more than 0.1 %:
        let wrong = oliver_pharr(&curve, &IdealBerkovich, &OliverPharrParams::default()).unwrap();
        assert!(rel(wrong.hardness, h) > 1e-2);
    }
}

/// Worst and rms relative errors of (E_r, H) over 20 seeds at the given noise.
fn noise_errors(depth_noise: f64, load_noise: f64) -> [f64; 4] {
    let (mut w_e, mut w_h, mut s_e, mut s_h) = (0.0_f64, 0.0_f64, 0.0, 0.0);
    for seed in 0..20 {
        let sp = SyntheticCurveParams {
            depth_noise,
            load_noise,
            seed,
            ..Default::default()
        };
        let (curve, _) = synthetic_curve(&sp, &IdealBerkovich).unwrap();
        let r = oliver_pharr(&curve, &IdealBerkovich, &OliverPharrParams::default()).unwrap();
        let (e, h) = (
            rel(r.reduced_modulus, sp.reduced_modulus),
            rel(r.hardness, sp.hardness),
        );
        w_e = w_e.max(e);
        w_h = w_h.max(h);
        s_e += e * e / 20.0;
        s_h += h * h / 20.0;
    }
    [w_e, w_h, s_e.sqrt(), s_h.sqrt()]
}

/// Noise of 0.25 nm (depth) and 0.25 mN (load, P_max 7.5 N), 300 unloading points at 15 Hz:
/// every one of 20 seeds within 0.1 % on E_r and H. With 1 nm / 0.5 mN the rms error is still
/// below 0.1 % (single curves reach ~0.2 %: depth noise acts as S·σ_h ≈ 3 mN of load noise,
/// and S is the slope of a 3-parameter fit extrapolated to the window edge).
#[test]
fn noisy_curves_recover_within_a_tenth_of_a_percent() {
    let low = noise_errors(0.25e-9, 0.25e-3);
    let high = noise_errors(1e-9, 0.5e-3);
    println!(
        "noise 0.25 nm/0.25 mN worst E_r {:e} H {:e}; 1 nm/0.5 mN worst E_r {:e} H {:e}, rms E_r {:e} H {:e}",
        low[0], low[1], high[0], high[1], high[2], high[3]
    );
    assert!(low[0] < 1e-3 && low[1] < 1e-3, "{low:?}");
    assert!(high[2] < 1e-3 && high[3] < 1e-3, "{high:?}");
}

/// Thermal drift 0.5 nm/s with a 150-sample drift hold: corrected within 0.1 %, uncorrected
/// not. The rate's tolerance is 4σ of the least-squares slope: σ = σ_h·√(12/n)/T over the 80 %
/// of the hold that is regressed (n = 120 samples, T = 8 s).
#[test]
fn thermal_drift_is_removed_from_the_hold_segment() {
    let sp = SyntheticCurveParams {
        drift_rate: 0.5e-9,
        drift_hold_points: 150,
        depth_noise: 0.25e-9,
        load_noise: 0.25e-3,
        ..Default::default()
    };
    let (curve, _) = synthetic_curve(&sp, &IdealBerkovich).unwrap();
    let p = OliverPharrParams {
        thermal_drift: ThermalDrift::FromDriftHold,
        ..Default::default()
    };
    let r = oliver_pharr(&curve, &IdealBerkovich, &p).unwrap();
    let rate = r.drift_rate.unwrap();
    println!(
        "drift: rate {:e}, E_r {:e}, H {:e}",
        rel(rate, 0.5e-9),
        rel(r.reduced_modulus, sp.reduced_modulus),
        rel(r.hardness, sp.hardness)
    );
    let sigma = 0.25e-9 * (12.0_f64 / 120.0).sqrt() / 8.0;
    assert!(
        (rate - 0.5e-9).abs() < 4.0 * sigma,
        "rate {rate:e}, 4 sigma {:e}",
        4.0 * sigma
    );
    assert!(rel(r.reduced_modulus, sp.reduced_modulus) < 1e-3);
    assert!(rel(r.hardness, sp.hardness) < 1e-3);
    let raw = oliver_pharr(&curve, &IdealBerkovich, &OliverPharrParams::default()).unwrap();
    assert!(
        rel(raw.hardness, sp.hardness) > 1e-3,
        "uncorrected drift must fail the 0.1 % criterion: {}",
        rel(raw.hardness, sp.hardness)
    );
}

/// Frame compliance C_f = 1e-8 m/N (3 % of 1/S): removed exactly.
#[test]
fn frame_compliance_is_removed() {
    let sp = SyntheticCurveParams {
        frame_compliance: 1e-8,
        ..Default::default()
    };
    let (curve, truth) = synthetic_curve(&sp, &IdealBerkovich).unwrap();
    let p = OliverPharrParams {
        frame_compliance: 1e-8,
        ..Default::default()
    };
    let r = oliver_pharr(&curve, &IdealBerkovich, &p).unwrap();
    assert!(rel(r.stiffness, truth.stiffness) < 1e-8);
    let raw = oliver_pharr(&curve, &IdealBerkovich, &OliverPharrParams::default()).unwrap();
    assert!(rel(raw.stiffness, truth.stiffness) > 0.02);
}

/// S at 98 % of P_max equals B m (h_98 − h_f)^(m−1) = S_max·0.98^((m−1)/m) on a power law.
#[test]
fn stiffness_at_98_percent_of_peak() {
    let sp = SyntheticCurveParams::default();
    let (curve, truth) = synthetic_curve(&sp, &IdealBerkovich).unwrap();
    let p = OliverPharrParams {
        stiffness_at: StiffnessAt::FractionOfMaxLoad(0.98),
        ..Default::default()
    };
    let r = oliver_pharr(&curve, &IdealBerkovich, &p).unwrap();
    let m = sp.unloading_exponent;
    let expect = truth.stiffness * 0.98_f64.powf((m - 1.0) / m);
    assert!(rel(r.stiffness, expect) < 1e-8);
    println!(
        "S(0.98)/S(1) - 1 = {:e}",
        r.stiffness / truth.stiffness - 1.0
    );
}

/// E for a given ν and M from Eq. (1) with diamond constants.
#[test]
fn indentation_and_youngs_modulus() {
    let sp = SyntheticCurveParams::default();
    let (curve, _) = synthetic_curve(&sp, &IdealBerkovich).unwrap();
    let p = OliverPharrParams {
        sample_poisson_ratio: Some(0.2),
        ..Default::default()
    };
    let r = oliver_pharr(&curve, &IdealBerkovich, &p).unwrap();
    let m_expect = 1.0 / (1.0 / sp.reduced_modulus - (1.0 - 0.07_f64.powi(2)) / 1141e9);
    assert!(rel(r.indentation_modulus, m_expect) < 1e-8);
    assert!(rel(r.youngs_modulus.unwrap(), 0.96 * m_expect) < 1e-8);
    // Eq. (1) vs reading E_r as M (paper §4.3.1): about 2.8 % apart at 31 GPa.
    assert!((r.indentation_modulus / r.reduced_modulus - 1.0) > 0.02);
}

/// m outside (1, 2] is reported as a failure with the exponent.
#[test]
fn exponent_out_of_range_is_a_failure() {
    let sp = SyntheticCurveParams {
        unloading_exponent: 2.4,
        ..Default::default()
    };
    let (curve, _) = synthetic_curve(&sp, &IdealBerkovich).unwrap();
    match oliver_pharr(&curve, &IdealBerkovich, &OliverPharrParams::default()) {
        Err(IndentationError::ExponentOutOfRange { m }) => assert!((m - 2.4).abs() < 1e-6),
        other => panic!("expected ExponentOutOfRange, got {other:?}"),
    }
}

/// Invalid parameters are typed errors naming the value.
#[test]
fn invalid_parameters_are_rejected() {
    let sp = SyntheticCurveParams::default();
    let (curve, _) = synthetic_curve(&sp, &IdealBerkovich).unwrap();
    let p = OliverPharrParams {
        fit_window: (0.9, 0.5),
        ..Default::default()
    };
    assert!(matches!(
        oliver_pharr(&curve, &IdealBerkovich, &p),
        Err(IndentationError::Invalid(InvalidValue {
            name: "fit_window.1",
            ..
        }))
    ));
    let p = OliverPharrParams {
        thermal_drift: ThermalDrift::FromDriftHold,
        ..Default::default()
    };
    assert!(matches!(
        oliver_pharr(&curve, &IdealBerkovich, &p),
        Err(IndentationError::MissingSegment { .. })
    ));
}

/// The standard uncertainties from the fit's covariance match the scatter over noise seeds.
///
/// 40 seeds of 1 nm depth and 0.5 mN load noise on the paper-like indent. The sample standard
/// deviation of 40 values has a relative standard error 1/√(2·39) = 11 %, so std/u must lie in
/// [0.67, 1.33] (3 standard errors). u(M) is the fit's alone (the noisy h_max shifts S by
/// (m − 1)σ_h/(h_max − h_f) ≈ 1e-4, 1 % of u in quadrature). For H the single samples read as
/// h_max and P_max add (2H/h_c)·σ_h and (1/A + 2H ε/(h_c S))·σ_P in quadrature, which the
/// uncertainty does not include (documented), so the test adds them to the comparison.
#[test]
fn fit_uncertainty_matches_the_scatter_over_noise_seeds() {
    let (sigma_h, sigma_p) = (1e-9, 0.5e-3);
    let n = 40;
    let (mut m, mut h, mut um, mut uh) = (vec![], vec![], vec![], vec![]);
    let mut reading = 0.0;
    for seed in 1..=n {
        let sp = SyntheticCurveParams {
            depth_noise: sigma_h,
            load_noise: sigma_p,
            seed,
            ..Default::default()
        };
        let (curve, truth) = synthetic_curve(&sp, &IdealBerkovich).unwrap();
        let r = oliver_pharr(&curve, &IdealBerkovich, &OliverPharrParams::default()).unwrap();
        m.push(r.indentation_modulus);
        h.push(r.hardness);
        um.push(r.uncertainty.indentation_modulus.unwrap());
        uh.push(r.uncertainty.hardness.unwrap());
        let (hc, a) = (truth.contact_depth, truth.contact_area);
        let dh_dhmax = 2.0 * sp.hardness / hc;
        let dh_dp = 1.0 / a + 2.0 * sp.hardness * 0.75 / (hc * truth.stiffness);
        reading = (dh_dhmax * sigma_h).hypot(dh_dp * sigma_p);
    }
    let std = |v: &[f64]| {
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
    };
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    let ratio_m = std(&m) / rms(&um);
    let ratio_h = std(&h) / rms(&uh).hypot(reading);
    println!(
        "M: std {:.3e} Pa, rms u {:.3e} Pa, ratio {ratio_m:.3}; H: std {:.3e} Pa, rms u {:.3e} \
         Pa (+ reading {:.3e}), ratio {ratio_h:.3}",
        std(&m),
        rms(&um),
        std(&h),
        rms(&uh),
        reading
    );
    assert!((0.67..=1.33).contains(&ratio_m), "M: {ratio_m}");
    assert!((0.67..=1.33).contains(&ratio_h), "H: {ratio_h}");
}

/// Noise-free curves fit exactly: R² = 1 to round-off, the whole window's points, zero
/// uncertainty; m and the window bounds reported.
#[test]
fn noise_free_fit_quality_numbers() {
    let sp = SyntheticCurveParams::default();
    let (curve, _) = synthetic_curve(&sp, &IdealBerkovich).unwrap();
    let r = oliver_pharr(&curve, &IdealBerkovich, &OliverPharrParams::default()).unwrap();
    assert!(1.0 - r.fit.r_squared < 1e-12, "R² {}", r.fit.r_squared);
    let (lo, hi) = r.fit_window_used;
    assert!(
        (0.40..0.41).contains(&lo) && (0.97..=0.98).contains(&hi),
        "{lo} {hi}"
    );
    assert!(r.uncertainty.indentation_modulus.unwrap() < 1e-6 * r.indentation_modulus);
    assert_eq!(r.cycles, 1);
}
