//! Gaussian-mixture deconvolution: a seeded two-phase cloud is recovered within its sampling
//! error, one Gaussian is one phase by BIC, degenerate input gives typed errors.

use mesodem_indentation::IndentationError;
use mesodem_indentation::gaussian_mixture::{
    ComponentCount, GaussianMixtureFit, GaussianMixtureParams, GaussianMixturePhase,
    fit_gaussian_mixture,
};
use mesodem_indentation::inversion::IndentValue;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// A true phase: weight, means (Pa), standard deviations (Pa), correlation.
fn phase(w: f64, m: f64, h: f64, sm: f64, sh: f64, rho: f64) -> GaussianMixturePhase {
    GaussianMixturePhase {
        weight: w,
        modulus_mean: m,
        hardness_mean: h,
        modulus_std: sm,
        hardness_std: sh,
        correlation: rho,
    }
}

/// The fit choosing 1..=`max` phases by BIC, and each candidate's (BIC, EM iterations).
fn fit_by_bic(values: &[IndentValue], max: usize) -> (GaussianMixtureFit, Vec<(f64, usize)>) {
    let fit = fit_gaussian_mixture(
        values,
        &GaussianMixtureParams {
            components: ComponentCount::ByBic { max },
            ..Default::default()
        },
    )
    .unwrap();
    let bics = fit
        .candidates
        .iter()
        .map(|c| (c.bic, c.iterations))
        .collect();
    (fit, bics)
}

/// Draws `n` indents: phase by its weight, then (M, H) = μ + L z with L the Cholesky factor.
fn draw(truth: &[GaussianMixturePhase], n: usize, seed: u64) -> Vec<IndentValue> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let mut u: f64 = rng.gen_range(0.0..1.0);
            let p = truth
                .iter()
                .find(|p| {
                    u -= p.weight;
                    u < 0.0
                })
                .unwrap_or(&truth[truth.len() - 1]);
            let z1: f64 = rng.sample(StandardNormal);
            let z2: f64 = rng.sample(StandardNormal);
            IndentValue {
                modulus: p.modulus_mean + p.modulus_std * z1,
                hardness: p.hardness_mean
                    + p.hardness_std
                        * (p.correlation * z1 + (1.0 - p.correlation.powi(2)).sqrt() * z2),
            }
        })
        .collect()
}

/// Two well-separated phases (≥ 6 σ apart in M and in H), C-S-H-like and denser:
/// misclassification is negligible, so the complete-data standard errors apply.
fn two_phases() -> [GaussianMixturePhase; 2] {
    [
        phase(0.6, 20e9, 0.50e9, 2.0e9, 0.06e9, 0.6),
        phase(0.4, 38e9, 1.40e9, 3.0e9, 0.15e9, 0.4),
    ]
}

/// Four standard errors: each check fails by chance with probability 6e-5.
const Z: f64 = 4.0;

#[test]
fn two_phase_cloud_is_recovered_within_sampling_error() {
    let truth = two_phases();
    let n = 2000;
    for seed in 1..=5 {
        let values = draw(&truth, n, seed);
        let params = GaussianMixtureParams {
            components: ComponentCount::Fixed(2),
            ..Default::default()
        };
        let fit = fit_gaussian_mixture(&values, &params).unwrap();
        assert_eq!(fit.phases.len(), 2);
        assert_eq!(fit.free_parameters, 11);
        for (p, t) in fit.phases.iter().zip(&truth) {
            let nk = n as f64 * t.weight;
            // Binomial standard error of the weight; σ/√n_k of a mean; σ/√(2 n_k) of a
            // standard deviation; (1 − ρ²)/√n_k of a correlation.
            let se_w = (t.weight * (1.0 - t.weight) / n as f64).sqrt();
            let checks = [
                ("weight", p.weight, t.weight, se_w),
                (
                    "M mean",
                    p.modulus_mean,
                    t.modulus_mean,
                    t.modulus_std / nk.sqrt(),
                ),
                (
                    "H mean",
                    p.hardness_mean,
                    t.hardness_mean,
                    t.hardness_std / nk.sqrt(),
                ),
                (
                    "M std",
                    p.modulus_std,
                    t.modulus_std,
                    t.modulus_std / (2.0 * nk).sqrt(),
                ),
                (
                    "H std",
                    p.hardness_std,
                    t.hardness_std,
                    t.hardness_std / (2.0 * nk).sqrt(),
                ),
                (
                    "rho",
                    p.correlation,
                    t.correlation,
                    (1.0 - t.correlation.powi(2)) / nk.sqrt(),
                ),
            ];
            for (what, got, want, se) in checks {
                let z = (got - want) / se;
                println!("seed {seed} {what}: {got:.6e} vs {want:.6e} ({z:+.2} SE)");
                assert!(z.abs() < Z, "seed {seed} {what}: {got} vs {want}, {z} SE");
            }
        }
        let w: f64 = fit.phases.iter().map(|p| p.weight).sum();
        assert!((w - 1.0).abs() < 1e-12);

        // BIC over 1..=3 picks the two phases (three seeds: overfitted EM runs are slow).
        if seed > 3 {
            continue;
        }
        let (by_bic, bics) = fit_by_bic(&values, 3);
        println!("seed {seed} BIC k = 1..3: {bics:?}");
        assert_eq!(by_bic.phases.len(), 2, "BIC {bics:?}");
    }
}

/// ln L reported in SI equals Σ ln Σ_k w_k N_k(x_n) evaluated from the SI phases, to round-off.
#[test]
fn log_likelihood_is_in_si_units() {
    let values = draw(&two_phases(), 500, 7);
    let params = GaussianMixtureParams {
        components: ComponentCount::Fixed(2),
        ..Default::default()
    };
    let fit = fit_gaussian_mixture(&values, &params).unwrap();
    let terms: Vec<f64> = values
        .iter()
        .map(|v| {
            fit.phases
                .iter()
                .map(|p| p.weight * p.log_density(*v).exp())
                .sum::<f64>()
                .ln()
        })
        .collect();
    let ll: f64 = terms.iter().sum();
    let scale: f64 = terms.iter().map(|t| t.abs()).sum();
    let tol = 64.0 * f64::EPSILON * scale;
    println!(
        "ln L {} vs {ll} (diff {:e}, tol {tol:e})",
        fit.log_likelihood,
        fit.log_likelihood - ll
    );
    assert!((fit.log_likelihood - ll).abs() < tol);
    let bic = -2.0 * ll + 11.0 * (500.0_f64).ln();
    assert!((fit.bic - bic).abs() < 2.0 * tol);
    // Posterior: sums to one and puts a phase's own mean in that phase.
    for (k, p) in fit.phases.iter().enumerate() {
        let post = fit.posterior(IndentValue {
            modulus: p.modulus_mean,
            hardness: p.hardness_mean,
        });
        assert!((post.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!(post[k] > 1.0 - 1e-6, "{post:?}");
    }
}

/// A single Gaussian (paper Table 3 moments, ρ 0.5) is one phase by BIC, for every seed.
#[test]
fn one_gaussian_is_one_phase_by_bic() {
    let truth = [phase(1.0, 32.33e9, 0.865e9, 1.504e9, 0.106e9, 0.5)];
    for seed in 1..=10 {
        let values = draw(&truth, 300, seed);
        let (fit, bics) = fit_by_bic(&values, 4);
        println!("seed {seed} BIC k = 1..4: {bics:?}");
        assert_eq!(fit.candidates.len(), 4);
        assert_eq!(fit.phases.len(), 1, "BIC {bics:?}");
        assert!((fit.phases[0].weight - 1.0).abs() < 1e-15);
    }
}

#[test]
fn same_seed_same_fit() {
    let values = draw(&two_phases(), 400, 3);
    let p = GaussianMixtureParams::default();
    assert_eq!(
        fit_gaussian_mixture(&values, &p).unwrap(),
        fit_gaussian_mixture(&values, &p).unwrap()
    );
}

fn v(m: f64, h: f64) -> IndentValue {
    IndentValue {
        modulus: m,
        hardness: h,
    }
}

fn fixed(k: usize) -> GaussianMixtureParams {
    GaussianMixtureParams {
        components: ComponentCount::Fixed(k),
        ..Default::default()
    }
}

#[test]
fn fewer_points_than_parameters_is_an_error() {
    let values = draw(&two_phases(), 11, 1);
    // k = 2 has 11 free parameters: 11 points are not enough, 12 are.
    assert_eq!(
        fit_gaussian_mixture(&values, &fixed(2)),
        Err(IndentationError::TooFewPoints {
            what: "Gaussian mixture (more points than free parameters 6k - 1)",
            found: 11,
            required: 12
        })
    );
    assert!(fit_gaussian_mixture(&draw(&two_phases(), 12, 1), &fixed(2)).is_ok());
    assert!(matches!(
        fit_gaussian_mixture(&values[..5], &fixed(1)),
        Err(IndentationError::TooFewPoints {
            found: 5,
            required: 6,
            ..
        })
    ));
    assert!(matches!(
        fit_gaussian_mixture(&[], &GaussianMixtureParams::default()),
        Err(IndentationError::TooFewPoints { found: 0, .. })
    ));
}

#[test]
fn identical_points_are_a_degenerate_cloud() {
    let same = vec![v(30e9, 0.9e9); 40];
    assert!(matches!(
        fit_gaussian_mixture(&same, &fixed(1)),
        Err(IndentationError::DegenerateCloud { quantity: "M", .. })
    ));
    let same_h: Vec<IndentValue> = (0..40).map(|i| v(30e9 + i as f64 * 1e8, 0.9e9)).collect();
    assert!(matches!(
        fit_gaussian_mixture(&same_h, &fixed(1)),
        Err(IndentationError::DegenerateCloud { quantity: "H", .. })
    ));
    // Two distinct points repeated cannot seed three phases.
    let two: Vec<IndentValue> = (0..40)
        .map(|i| {
            if i % 2 == 0 {
                v(20e9, 0.5e9)
            } else {
                v(40e9, 1.5e9)
            }
        })
        .collect();
    assert!(matches!(
        fit_gaussian_mixture(&two, &fixed(3)),
        Err(IndentationError::TooFewPoints {
            found: 2,
            required: 3,
            ..
        })
    ));
    // ... but two phases, each on one point, are held off the singularity by the floor:
    // σ = √floor · (cloud σ) exactly, the likelihood finite.
    let fit = fit_gaussian_mixture(&two, &fixed(2)).unwrap();
    assert!(fit.log_likelihood.is_finite());
    for p in &fit.phases {
        assert!((p.weight - 0.5).abs() < 1e-12);
        assert!((p.modulus_std / (1e-3 * 10e9) - 1.0).abs() < 1e-9, "{p:?}");
    }
}

#[test]
fn points_on_a_line_are_held_by_the_covariance_floor() {
    // H exactly proportional to M: a singular covariance without the floor.
    let values: Vec<IndentValue> = (0..50)
        .map(|i| {
            let m = 25e9 + i as f64 * 0.2e9;
            v(m, m / 35.0)
        })
        .collect();
    let fit = fit_gaussian_mixture(&values, &fixed(1)).unwrap();
    let p = fit.phases[0];
    assert!(fit.log_likelihood.is_finite());
    assert!(p.correlation < 1.0 && p.correlation > 1.0 - 2e-6, "{p:?}");
}

#[test]
fn non_finite_or_non_positive_values_are_rejected() {
    let mut values = draw(&two_phases(), 50, 2);
    values[3].hardness = f64::NAN;
    assert!(matches!(
        fit_gaussian_mixture(&values, &fixed(1)),
        Err(IndentationError::InvalidIndentValue {
            index: 3,
            quantity: "H",
            ..
        })
    ));
    values[3].hardness = 1e9;
    values[7].modulus = -1.0;
    assert_eq!(
        fit_gaussian_mixture(&values, &fixed(1)),
        Err(IndentationError::InvalidIndentValue {
            index: 7,
            quantity: "M",
            value: -1.0
        })
    );
}

#[test]
fn iteration_cap_is_a_typed_error() {
    let values = draw(&two_phases(), 200, 4);
    let p = GaussianMixtureParams {
        max_iterations: 1,
        ..fixed(3)
    };
    assert_eq!(
        fit_gaussian_mixture(&values, &p),
        Err(IndentationError::NoConvergence {
            what: "Gaussian-mixture EM",
            iterations: 1
        })
    );
}

#[test]
fn invalid_settings_are_rejected() {
    let values = draw(&two_phases(), 50, 2);
    let bad = [
        fixed(0),
        GaussianMixtureParams {
            components: ComponentCount::ByBic { max: 0 },
            ..Default::default()
        },
        GaussianMixtureParams {
            covariance_floor: 0.0,
            ..Default::default()
        },
        GaussianMixtureParams {
            tolerance: f64::NAN,
            ..Default::default()
        },
        GaussianMixtureParams {
            starts: 0,
            ..Default::default()
        },
        GaussianMixtureParams {
            max_iterations: 0,
            ..Default::default()
        },
    ];
    for p in bad {
        assert!(
            matches!(
                fit_gaussian_mixture(&values, &p),
                Err(IndentationError::Invalid(_))
            ),
            "{p:?}"
        );
    }
}
