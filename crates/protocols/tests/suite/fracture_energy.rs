//! Direct tension into the softening branch: crack opening across the most damaged section and
//! the fracture energy G_F = ∫σ dw (`crack_opening`, `fracture_energy`) on a quick genesis
//! prism. The integrator's exactness on a linear softening law is a unit test of
//! `fracture_energy.rs`.

use crate::common::*;
use mesodem_protocols::*;

fn bits<T: serde::Serialize + ?Sized>(x: &T) -> Vec<u8> {
    postcard::to_stdvec(x).unwrap()
}

#[test]
fn quick_prism_has_a_positive_fracture_energy_and_opens_from_zero_at_the_peak() {
    let (prism, law) = quick_prism();
    let cfg = TensionConfig {
        post_peak_fraction: 0.05,
        ..TensionConfig::default()
    };
    let r = run_tension(prism, law, &cfg).unwrap();
    let m = &r.measurements;
    let peak = m.peak.unwrap();
    let c = r.crack_opening.as_ref().unwrap();
    let g = c.fracture_energy.unwrap();
    // the gauge's elastic elongation at the peak, and its ringing: by equipartition the
    // vibration's displacement is √(K/U) of the static one, the resolution of w at the peak
    let elastic = peak.stress * c.gauge_length / c.gauge_modulus;
    let resolution = peak.kinetic_to_stored.sqrt() * elastic;
    eprintln!(
        "tension: stop {:?}, {} steps, peak {:.2} MPa at sample {} (K/U {:.2e}); section at \
         {:.3} mm ({} breaks), gauge {:.3} mm, E_g {:.3e} Pa; w at peak {:.3e} m (resolution \
         {resolution:.3e}, elastic {elastic:.3e}); w at end {:.3e} m, σ/σ_peak {:.3}; G_F {:.3} J/m²; \
         samples after the peak {}",
        m.stop,
        m.steps,
        peak.stress / 1e6,
        peak.index,
        peak.kinetic_to_stored,
        1e3 * c.section,
        c.damage,
        1e3 * c.gauge_length,
        c.gauge_modulus,
        g.opening_at_peak,
        g.final_opening,
        g.final_stress_fraction,
        g.value,
        r.curve.len() - 1 - peak.index
    );
    assert_eq!(m.stop, StopReason::PostPeakDrop);
    assert!(g.final_stress_fraction < 0.05);
    assert!(g.value.is_finite() && g.value > 0.0, "{g:?}");
    assert!(g.opening_at_peak.abs() <= resolution, "{g:?}");
    assert!(g.final_opening > 10.0 * resolution);
    // the section lies between the gauge lines, inside the free length
    assert!(c.gauge_lines[0] < c.section && c.section < c.gauge_lines[1]);

    // the gauge is read after the test: another gauge length leaves the run bitwise unchanged
    let other = TensionConfig {
        crack_gauge_length: 0.25,
        ..cfg.clone()
    };
    let r2 = run_tension(prism, law, &other).unwrap();
    assert_eq!(bits(&r.curve), bits(&r2.curve));
    assert_eq!(bits(&r.measurements), bits(&r2.measurements));
    assert!(r2.crack_opening.unwrap().gauge_length < c.gauge_length);
}

#[test]
fn invalid_crack_gauge_length_names_the_field() {
    let e = TensionConfig::from_toml_str("crack_gauge_length = 0.0\n").unwrap_err();
    assert!(matches!(
        e,
        ProtocolError::Invalid(mesodem_core::InvalidValue {
            name: "crack_gauge_length",
            ..
        })
    ));
}
