//! Two disks on a bonded linear spring k (m_eff = m/2, ω = √(k/m_eff)): period, energy
//! conservation, Cundall damping decay, and the stability edge Δt_crit = 2/ω.

use crate::common::{BondSpring, assert_balanced};
use mesodem_core::{Particles, Phase, Vec2};
use mesodem_integrator::IntegratorParams;
use mesodem_scene::{BalanceParams, Scene, SceneError};

const R: f64 = 0.01;
const M: f64 = 2.0;
const K: f64 = 1e6;
const U0: f64 = 1e-4; // initial relative speed × 1/ω gives the amplitude

fn omega() -> f64 {
    (K / (0.5 * M)).sqrt()
}

/// Disks at rest relative to their centre of mass, touching, with relative velocity ω·U0
/// (symmetric, so the centre of mass stays at rest); a leap-frog start at the equilibrium
/// gap, where the force is zero, needs no half-step correction.
fn pair(dt_factor: f64, alpha: f64) -> Scene<BondSpring> {
    let mut p = Particles::new(1.0);
    p.push(Vec2::ZERO, R, M, 0.5 * M * R * R, Phase::Paste)
        .unwrap();
    p.push(Vec2::new(2.0 * R, 0.0), R, M, 0.5 * M * R * R, Phase::Paste)
        .unwrap();
    let v = 0.5 * omega() * U0;
    p.velocity[0] = Vec2::new(-v, 0.0);
    p.velocity[1] = Vec2::new(v, 0.0);
    let law = BondSpring {
        kn: K,
        ks: 0.5 * K,
        strength: f64::INFINITY,
    };
    let dt = dt_factor * 2.0 / omega();
    let mut s = Scene::builder(p, law)
        .time_step(dt)
        .skin(0.1 * R)
        .integrator(IntegratorParams::new().with_damping(alpha).unwrap())
        .build()
        .unwrap();
    assert_eq!(s.install_bonds_within(1e-9).unwrap(), 1);
    s
}

fn gap(s: &Scene<BondSpring>) -> f64 {
    let p = s.particles();
    (p.position[1] - p.position[0]).length() - 2.0 * R
}

/// Period from upward zero crossings of the gap (linear interpolation), over 50 periods at
/// Δt = 0.05·Δt_crit: within 0.1 % of 2π√(m_eff/k), and equal to the leap-frog dispersion
/// relation sin(ω_dΔt/2) = ωΔt/2 to 1e-6.
#[test]
fn period_matches_analytic() {
    let f = 0.05;
    let mut s = pair(f, 0.0);
    let dt = s.dt();
    let mut crossings = Vec::new();
    let mut g0 = gap(&s);
    let mut k = 0u64;
    while crossings.len() < 51 {
        s.step().unwrap();
        k += 1;
        let g1 = gap(&s);
        if g0 < 0.0 && g1 >= 0.0 {
            crossings.push((k as f64 - 1.0 + g0 / (g0 - g1)) * dt);
        }
        g0 = g1;
    }
    let period = (crossings[50] - crossings[0]) / 50.0;
    let exact = 2.0 * std::f64::consts::PI / omega();
    let err = (period - exact).abs() / exact;
    let discrete = 2.0 * std::f64::consts::PI / (2.0 * (0.5 * omega() * dt).asin() / dt);
    println!(
        "period error vs 2π√(m_eff/k): {err:.3e}; vs leap-frog relation: {:.3e}",
        (period - discrete).abs() / discrete
    );
    assert!(err < 1e-3);
    assert!((period - discrete).abs() / discrete < 1e-6);
}

/// Undamped, Δt = 0.1·Δt_crit, 10⁴ periods (≈ 3.1·10⁵ steps): (K + U) drifts by < 1e-6 of the
/// initial energy (the synchronous kinetic energy makes it round-off).
#[test]
fn undamped_energy_does_not_drift() {
    let mut s = pair(0.1, 0.0);
    let steps = (1e4 * 2.0 * std::f64::consts::PI / (omega() * s.dt())).ceil() as u64;
    let e0 = 0.5 * 0.5 * M * (omega() * U0).powi(2);
    let mut worst: f64 = 0.0;
    for k in 0..steps {
        s.step().unwrap();
        if k % 1000 == 0 {
            worst = worst.max(s.ledger().balance_error().abs() / e0);
        }
    }
    worst = worst.max(s.ledger().balance_error().abs() / e0);
    let l = s.ledger();
    let e_end = l.kinetic() + l.stored();
    println!(
        "steps {steps}: relative drift of K+U {:.3e}, worst balance error {worst:.3e}",
        (e_end - l.reference()).abs() / e0
    );
    assert!((l.reference() - e0).abs() / e0 < 0.01); // the reference is the physical energy
    assert!((e_end - l.reference()).abs() / e0 < 1e-6);
    assert!(worst < 1e-6);
}

/// Cundall damping α on a linear oscillator: each half cycle toward equilibrium runs on
/// k(1 − α), away from it on k(1 + α), so successive maxima of the gap shrink by
/// (1 − α)/(1 + α) per cycle. Δt = 0.005·Δt_crit (ωΔt = 0.01): error O((ωΔt)²).
#[test]
fn damped_amplitude_decay_matches_cundall_factor() {
    let alpha = 0.1;
    let mut s = pair(0.005, alpha);
    let mut peaks = Vec::new();
    let (mut g_prev, mut g) = (f64::NEG_INFINITY, gap(&s));
    while peaks.len() < 6 {
        s.step().unwrap();
        let g_next = gap(&s);
        if g > g_prev && g >= g_next && g > 0.0 {
            // parabola through the three samples
            let peak = g + 0.125 * (g_next - g_prev).powi(2) / (2.0 * g - g_prev - g_next);
            peaks.push(peak);
        }
        g_prev = g;
        g = g_next;
    }
    let expected = (1.0 - alpha) / (1.0 + alpha);
    let mut worst: f64 = 0.0;
    for w in peaks.windows(2) {
        worst = worst.max((w[1] / w[0] - expected).abs() / expected);
    }
    println!("decay factor {expected:.6}: worst relative error {worst:.3e}");
    assert!(worst < 1e-3);
    assert!(s.ledger().damping_dissipation() > 0.0);
    assert_balanced(s.ledger(), 1e-9);
}

/// Stable at 0.9·Δt_crit (amplitude bounded by the leap-frog envelope U/√(1 − (ωΔt/2)²)),
/// reported as a typed divergence at 1.1·Δt_crit.
#[test]
fn stability_edge() {
    let mut s = pair(0.9, 0.0);
    let amp = U0 / (1.0 - 0.81f64).sqrt();
    for _ in 0..20_000 {
        s.step().unwrap();
        assert!(gap(&s).abs() <= amp * (1.0 + 1e-9));
    }
    let mut s = pair(1.1, 0.0);
    let err = (0..20_000).try_for_each(|_| s.step()).unwrap_err();
    match err {
        SceneError::Diverged {
            step,
            particle,
            quantity,
            value,
        } => {
            println!(
                "diverged at step {step}, particle {}, {quantity} = {value:e}",
                particle.0
            );
            assert!(particle.0 <= 1 && step < 200);
        }
        other => panic!("{other:?}"),
    }
}

/// Two free disks on one spring: each disk's unbalanced force *is* its contact force, so the
/// balanced ratio stays 1 and the solve must stop at its cap with a typed error, not hang.
#[test]
fn balanced_solve_stops_at_the_cycle_cap() {
    let mut s = pair(0.2, 0.0);
    s.particles_mut().position[1].x += U0; // start stretched, away from the force zero
    match s.solve_balanced(&BalanceParams::new(1e-5, 500).unwrap(), &mut []) {
        Err(SceneError::NotBalanced {
            cycles: 500,
            ratio,
            tol,
        }) => {
            assert!((ratio - 1.0).abs() < 1e-12, "{ratio}");
            assert!((tol - 1e-5).abs() < 1e-20);
        }
        other => panic!("{other:?}"),
    }
}
