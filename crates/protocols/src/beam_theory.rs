//! Continuum references for the flexure test: four-point bending of a Timoshenko beam
//! (Timoshenko 1921).

/// Shear coefficient of a rectangular section used here, κ_s = 5/6 (Timoshenko's classical
/// value, Timoshenko 1921; it is also the plane-stress value of the energy-consistent definition
/// for a parabolic shear-stress profile).
pub const SHEAR_COEFFICIENT_RECTANGLE: f64 = 5.0 / 6.0;

/// Mid-span compliance δ/P (m/N) of a simply supported Timoshenko beam under four-point
/// loading: total load P split over two points a distance `shear_span` a from the supports,
/// support span L, rectangular section b × d (b = thickness t in 2-D), modulus E and Poisson
/// ratio ν (2-D plane-stress values, G = E/(2(1 + ν))):
///
/// δ_mid/P = a(3L² − 4a²)/(48EI) + a/(2κ_s G A),  I = bd³/12, A = bd, κ_s = 5/6.
///
/// Third-point loading is a = L/3 (ASTM C1609; `docs/theory.md §"Four-point flexure"` for the
/// bending term;
/// Timoshenko 1921 for the shear term).
#[must_use]
pub fn four_point_compliance(
    span: f64,
    shear_span: f64,
    depth: f64,
    thickness: f64,
    modulus: f64,
    poisson: f64,
) -> f64 {
    let (l, a) = (span, shear_span);
    let i = thickness * depth.powi(3) / 12.0;
    let area = thickness * depth;
    let g = modulus / (2.0 * (1.0 + poisson));
    a * (3.0 * l * l - 4.0 * a * a) / (48.0 * modulus * i)
        + a / (2.0 * SHEAR_COEFFICIENT_RECTANGLE * g * area)
}

/// Flexural stress of four-point bending, σ = 3P(L − s)/(2bd²) (= PL/(bd²) for third-point
/// loading, ASTM C1609 Eq. 1; `docs/theory.md §"Four-point flexure"`).
#[must_use]
pub fn flexural_stress(load: f64, span: f64, load_span: f64, thickness: f64, depth: f64) -> f64 {
    3.0 * load * (span - load_span) / (2.0 * thickness * depth * depth)
}

/// Equivalent flexural strain from the mid-span deflection δ, ε = 12dδ/(3L² − 4a²) with
/// a = (L − s)/2 (= 108dδ/(23L²) for third-point loading; DERIVED from Euler–Bernoulli
/// theory, `docs/theory.md §"Four-point flexure"`).
#[must_use]
pub fn flexural_strain(deflection: f64, span: f64, load_span: f64, depth: f64) -> f64 {
    let a = 0.5 * (span - load_span);
    12.0 * depth * deflection / (3.0 * span * span - 4.0 * a * a)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn third_point_formulas_match_the_note() {
        let (l, d, b) = (40e-3, 10e-3, 1.0);
        let s = l / 3.0;
        let p = 1234.0;
        assert!((flexural_stress(p, l, s, b, d) - p * l / (b * d * d)).abs() < 1e-6);
        let delta = 1e-5;
        let e = flexural_strain(delta, l, s, d);
        assert!((e - 108.0 * d * delta / (23.0 * l * l)).abs() < 1e-15);
        // slender limit: shear term negligible, bending term 23PL³/(1296EI)
        let c = four_point_compliance(1.0, 1.0 / 3.0, 1e-3, 1.0, 1e9, 0.2);
        let i = 1e-9 / 12.0;
        let eb = 23.0 / (1296.0 * 1e9 * i);
        assert!((c / eb - 1.0).abs() < 1e-4);
    }
}
