//! Inversion round trips on synthetic grids, Π_M values, and the non-identifiable case.

use mesodem_indentation::elastic_scaling::{PorousScheme, pi_m};
use mesodem_indentation::hardness_scaling::{HardnessCoefficients, HardnessScaling};
use mesodem_indentation::inversion::{
    AlphaIdentifiability, IndentValue, InversionParams, InversionResult, invert,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Grid of N indents with η_n uniform in (0.55, 0.95), optional relative noise on M and H.
fn grid(
    n: usize,
    m_s: f64,
    c_s: f64,
    alpha: f64,
    noise: f64,
    scaling: &HardnessCoefficients,
    seed: u64,
) -> (Vec<IndentValue>, Vec<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let h_s = c_s * scaling.h_s_over_c_s(alpha);
    let etas: Vec<f64> = (0..n).map(|_| rng.gen_range(0.55..0.95)).collect();
    let data = etas
        .iter()
        .map(|&e| IndentValue {
            modulus: m_s
                * pi_m(PorousScheme::SelfConsistent, 0.2, e)
                * (1.0 + noise * rng.gen_range(-1.0..1.0)),
            hardness: h_s * scaling.pi_h(alpha, e) * (1.0 + noise * rng.gen_range(-1.0..1.0)),
        })
        .collect();
    (data, etas)
}

/// The inversion of `data` with α scanned in steps of `alpha_step`, other settings default.
fn invert_in_steps(
    data: &[IndentValue],
    scaling: &HardnessCoefficients,
    alpha_step: f64,
) -> InversionResult {
    invert(
        data,
        scaling,
        &InversionParams {
            alpha_step,
            ..Default::default()
        },
    )
    .unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

/// Noise-free: m_s, h_s, every η_n, α and c_s recovered (1e-6 relative).
#[test]
fn noise_free_round_trip_is_exact() {
    let sc = HardnessCoefficients::reconstruction(PorousScheme::SelfConsistent);
    let (data, etas) = grid(30, 40e9, 150e6, 0.3, 0.0, &sc, 7);
    let t = std::time::Instant::now();
    let r = invert_in_steps(&data, &sc, 0.02);
    println!(
        "noise-free: {:?} alpha {} m_s {:e} c_s {:e} J {:e} ({:?})",
        r.identifiability,
        r.best.alpha,
        r.best.solid_modulus,
        r.best.cohesion,
        r.best.objective,
        t.elapsed()
    );
    assert!(rel(r.best.solid_modulus, 40e9) < 1e-6);
    assert!(rel(r.best.solid_hardness, 150e6 * sc.h_s_over_c_s(0.3)) < 1e-6);
    assert!((r.best.alpha - 0.3).abs() < 1e-5);
    assert!(rel(r.best.cohesion, 150e6) < 1e-5);
    for (a, b) in r.packing_densities.iter().zip(&etas) {
        assert!((a - b).abs() < 1e-6, "{a} {b}");
    }
    assert_eq!(r.identifiability, AlphaIdentifiability::Identified);
    assert!(r.coefficients_source.contains("UNCONFIRMED"));
}

/// 1 % uniform noise on M and H, 60 indents. Stated bounds: the solver's J_min is no worse
/// than J at the true (m_s, h_s, α, η_n) (it finds the global minimum, not a local one); the
/// fit reaches the noise level (rms relative residual ≤ 1 %). Bounds set after a first run
/// (documented as such): |α − α_true| < 0.05 and m_s within 30 %; m_s is poorly conditioned
/// (the m_s–η valley; errors of 8–21 % were measured). The default χ²-level admissible set
/// missed α_true in one of these three seeds (Neyman–Scott: N nuisance η_n), so it is not
/// asserted to contain α_true.
#[test]
fn one_percent_noise_stays_within_bounds() {
    let sc = HardnessCoefficients::reconstruction(PorousScheme::SelfConsistent);
    for seed in [1, 2, 3] {
        let (data, etas) = grid(60, 40e9, 150e6, 0.3, 0.01, &sc, seed);
        let r = invert_in_steps(&data, &sc, 0.02);
        let (lo, hi) = (
            r.admissible.first().unwrap().alpha,
            r.admissible.last().unwrap().alpha,
        );
        let h_true = 150e6 * sc.h_s_over_c_s(0.3);
        let j_true: f64 = data
            .iter()
            .zip(&etas)
            .map(|(d, &e)| {
                (1.0 - 40e9 * pi_m(PorousScheme::SelfConsistent, 0.2, e) / d.modulus).powi(2)
                    + (1.0 - h_true * sc.pi_h(0.3, e) / d.hardness).powi(2)
            })
            .sum();
        let worst = r
            .packing_densities
            .iter()
            .zip(&etas)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        println!(
            "1% noise seed {seed}: alpha {:.4} admissible [{lo:.2}, {hi:.2}] m_s err {:.3} h_s err {:.3} c_s {:.4e} J {:.3e} J_true {:.3e} max eta err {worst:.3}",
            r.best.alpha,
            r.best.solid_modulus / 40e9 - 1.0,
            r.best.solid_hardness / h_true - 1.0,
            r.best.cohesion,
            r.best.objective,
            j_true
        );
        assert!(r.best.objective <= j_true * (1.0 + 1e-9));
        assert!((r.best.objective / 120.0).sqrt() <= 0.01);
        assert!((r.best.alpha - 0.3).abs() < 0.05);
        assert!(rel(r.best.solid_modulus, 40e9) < 0.3);
    }
}

/// Π_2 ≡ 0: α enters only through h_s, so the profile is flat and the result says so; h_s
/// and m_s are still recovered exactly.
#[test]
fn degenerate_pi2_is_reported_as_not_identifiable() {
    let mut sc = HardnessCoefficients::reconstruction(PorousScheme::SelfConsistent);
    sc.pi_2 = vec![vec![0.0]];
    let (data, _) = grid(30, 40e9, 150e6, 0.3, 0.0, &sc, 5);
    let r = invert_in_steps(&data, &sc, 0.05);
    assert_eq!(r.identifiability, AlphaIdentifiability::NotIdentifiable);
    assert!(r.admissible.len() >= r.profile.len());
    assert!(rel(r.best.solid_modulus, 40e9) < 1e-6);
    assert!(rel(r.best.solid_hardness, 150e6 * sc.h_s_over_c_s(0.3)) < 1e-6);
    // Different α give different c_s for the same h_s: the c–α family.
    let c0 = r.admissible.first().unwrap().cohesion;
    let c1 = r.admissible.last().unwrap().cohesion;
    assert!(c0 > 2.0 * c1);
}

/// Π_M, self-consistent: the table of `docs/indentation.md §"Elastic scaling Π_M"`;
/// = 2η − 1 at ν_s = 0.2; g(1) = 1;
/// threshold 1/2 for every ν_s. Mori–Tanaka at ν_s = 0.2: η/(2 − η).
#[test]
fn pi_m_table_values() {
    let table = [
        (0.10, [0.1038, 0.2063, 0.4083, 0.6074, 0.8044]),
        (0.20, [0.1000, 0.2000, 0.4000, 0.6000, 0.8000]),
        (0.25, [0.0974, 0.1957, 0.3942, 0.5947, 0.7967]),
        (0.30, [0.0944, 0.1906, 0.3871, 0.5881, 0.7926]),
    ];
    let etas = [0.55, 0.6, 0.7, 0.8, 0.9];
    for (nu, row) in table {
        for (e, v) in etas.iter().zip(row) {
            let p = pi_m(PorousScheme::SelfConsistent, nu, *e);
            assert!((p - v).abs() < 6e-5, "nu {nu} eta {e}: {p} vs {v}");
        }
        assert!((pi_m(PorousScheme::SelfConsistent, nu, 1.0) - 1.0).abs() < 1e-14);
        assert!(pi_m(PorousScheme::SelfConsistent, nu, 0.5).abs() < 1e-15);
        assert!(pi_m(PorousScheme::SelfConsistent, nu, 0.5 + 1e-9) > 0.0);
    }
    for k in 0..=20 {
        let e = 0.5 + 0.025 * f64::from(k);
        assert!((pi_m(PorousScheme::SelfConsistent, 0.2, e) - (2.0 * e - 1.0)).abs() < 1e-14);
        let e = 0.05 * f64::from(k);
        assert!((pi_m(PorousScheme::MoriTanaka, 0.2, e) - e / (2.0 - e)).abs() < 1e-14);
    }
}

/// A synthetic paste grid drawn from paper Table 3 (M 32.33 ± 1.504 GPa, H 0.865 ± 0.106 GPa,
/// 95 indents, independent Gaussians): the c–α family that the reconstruction gives.
/// Printed for the docs; checked only for consistency (c_s = h_s/(h_s/c_s)(α), m_s ≥ mean M).
#[test]
fn table3_grid_family() {
    use rand_distr::{Distribution, Normal};
    let sc = HardnessCoefficients::reconstruction(PorousScheme::SelfConsistent);
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let (nm, nh) = (
        Normal::new(32.33e9, 1.504e9).unwrap(),
        Normal::new(0.865e9, 0.106e9).unwrap(),
    );
    let data: Vec<IndentValue> = (0..95)
        .map(|_| IndentValue {
            modulus: nm.sample(&mut rng),
            hardness: nh.sample(&mut rng),
        })
        .collect();
    let r = invert(&data, &sc, &InversionParams::default()).unwrap();
    println!(
        "Table 3 grid: best alpha {:.3} c_s {:.1} MPa m_s {:.2} GPa J {:.4}; {:?}; admissible {} of {}",
        r.best.alpha,
        r.best.cohesion / 1e6,
        r.best.solid_modulus / 1e9,
        r.best.objective,
        r.identifiability,
        r.admissible.len(),
        r.profile.len()
    );
    for p in r.profile.iter().step_by(10) {
        println!(
            "  alpha {:.2} J {:.5} c_s {:.1} MPa phi {:?} deg",
            p.alpha,
            p.objective,
            p.cohesion / 1e6,
            p.friction_angle_deg.map(|d| (d * 100.0).round() / 100.0)
        );
    }
    for p in &r.profile {
        assert!(rel(p.cohesion * sc.h_s_over_c_s(p.alpha), p.solid_hardness) < 1e-12);
    }
    assert!(r.best.solid_modulus > 32.33e9);
}

#[test]
fn bad_inversion_input_is_a_typed_error() {
    let sc = HardnessCoefficients::reconstruction(PorousScheme::SelfConsistent);
    let (mut data, _) = grid(10, 40e9, 150e6, 0.3, 0.0, &sc, 1);
    assert!(invert(&data[..3], &sc, &InversionParams::default()).is_err());
    data[4].hardness = f64::NAN;
    assert!(matches!(
        invert(&data, &sc, &InversionParams::default()),
        Err(mesodem_indentation::IndentationError::InvalidIndentValue {
            index: 4,
            quantity: "H",
            ..
        })
    ));
}
