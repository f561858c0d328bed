//! Quantiles of Student's t distribution, for the confidence intervals of a regression.
//!
//! The distribution function of t with ν degrees of freedom is, for t ≥ 0,
//!
//! ```text
//! F(t) = 1 − ½ I_x(ν/2, ½),   x = ν / (ν + t²)
//! ```
//!
//! with I_x(a, b) the regularised incomplete beta function (Abramowitz & Stegun 1964, 26.7.1
//! and 26.5.27), evaluated by its continued fraction (A&S 26.5.8) with the modified Lentz
//! method (Press et al. 2007, *Numerical Recipes*, 3rd ed., §6.4 and §5.2). The quantile
//! t_p inverts F by bisection: F is increasing, and 60 halvings of [0, 10⁶] locate it far
//! below the precision any interval needs.

/// ln Γ(x) for x > 0 (Lanczos 1964, SIAM J Numer Anal B 1:86; the common coefficient set
/// g = 7, n = 9), relative error below 1e-13.
fn ln_gamma(x: f64) -> f64 {
    const G: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // reflection: Γ(x)Γ(1 − x) = π / sin(πx)
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = G[0];
    let t = x + 7.5;
    for (k, &g) in G.iter().enumerate().skip(1) {
        a += g / (x + k as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Continued fraction of I_x(a, b) (A&S 26.5.8), modified Lentz.
fn beta_fraction(a: f64, b: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..300 {
        let m = f64::from(m);
        let m2 = 2.0 * m;
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 + aa * d;
        d = if d.abs() < TINY { TINY } else { d };
        c = 1.0 + aa / c;
        c = if c.abs() < TINY { TINY } else { c };
        d = 1.0 / d;
        h *= d * c;
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 + aa * d;
        d = if d.abs() < TINY { TINY } else { d };
        c = 1.0 + aa / c;
        c = if c.abs() < TINY { TINY } else { c };
        d = 1.0 / d;
        let del = d * c;
        h *= del;
        if (del - 1.0).abs() < 1e-15 {
            break;
        }
    }
    h
}

/// Regularised incomplete beta function I_x(a, b), x ∈ [0, 1], a, b > 0.
fn incomplete_beta(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let front =
        (ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln()).exp();
    // the fraction converges fast for x < (a + 1)/(a + b + 2); else use the symmetry
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_fraction(a, b, x) / a
    } else {
        1.0 - front * beta_fraction(b, a, 1.0 - x) / b
    }
}

/// F(t) of Student's t with `dof` degrees of freedom, t ≥ 0.
fn cdf(t: f64, dof: f64) -> f64 {
    1.0 - 0.5 * incomplete_beta(0.5 * dof, 0.5, dof / (dof + t * t))
}

/// The quantile t_p of Student's t with `dof` > 0 degrees of freedom, for p ∈ [½, 1): the
/// value with F(t_p) = p (for a two-sided interval of confidence γ, p = (1 + γ)/2).
pub(crate) fn quantile(p: f64, dof: f64) -> f64 {
    let (mut lo, mut hi) = (0.0f64, 1e6f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if cdf(mid, dof) < p {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-12 * hi {
            break;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_match_the_tables() {
        // two-sided 95 % (p = 0.975) and 90 % (p = 0.95) values (A&S Table 26.10)
        for (p, dof, t) in [
            (0.975, 1.0, 12.706_204_736),
            (0.975, 2.0, 4.302_652_730),
            (0.975, 3.0, 3.182_446_305),
            (0.975, 10.0, 2.228_138_852),
            (0.975, 1e6, 1.959_966_0),
            (0.95, 2.0, 2.919_985_580),
            (0.5, 4.0, 0.0),
        ] {
            let q = quantile(p, dof);
            assert!(
                (q - t).abs() <= 1e-6 * t.max(1.0),
                "p {p}, ν {dof}: {q} vs {t}"
            );
        }
    }
}
