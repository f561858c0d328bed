//! Direct tension on the bonded hexagonal lattice: the elastic modulus equals the compression
//! modulus of the same packing and the closed form.

use crate::common::*;
use mesodem_protocols::*;
use std::time::Instant;

#[test]
fn tension_modulus_equals_compression_modulus_within_3_percent() {
    let law = strong();
    let sp = prism(&law, 20, 46, 1e-4);
    let t0 = Instant::now();
    let cfg = TensionConfig {
        max_strain: Some(3e-4),
        ..TensionConfig::default()
    };
    let rt = run_tension(&sp, law, &cfg).unwrap();
    let wall_t = t0.elapsed().as_secs_f64();
    let rc = run_compression(&sp, law, law.linear, &elastic_compression(3e-4)).unwrap();
    let (e_th, nu_th) = hex_lattice_moduli(E_STAR, E_STAR / KAPPA, 1.0);
    let e_t = rt.measurements.modulus.unwrap();
    let e_c = rc.region_modulus.unwrap();
    let e_cp = rc.measurements.modulus.unwrap();
    let grip: Vec<f64> = rt.samples.iter().map(|s| s.grip_stress).collect();
    let last = rt.curve.len() - 1;
    eprintln!(
        "tension: {} steps, {wall_t:.1} s; E {e_t:.4e} vs compression tensors {e_c:.4e} ({:+.2} %), \
         platens {e_cp:.4e} ({:+.2} %), theory {e_th:.4e} ({:+.2} %); nu {:?} vs {nu_th:.4}; \
         grip stress / section stress at end {:.4}; gauges {:?}",
        rt.measurements.steps,
        100.0 * (e_t / e_c - 1.0),
        100.0 * (e_t / e_cp - 1.0),
        100.0 * (e_t / e_th - 1.0),
        rt.poisson_ratio,
        grip[last] / rt.curve[last].stress,
        rt.gauge_sizes
    );
    assert!((e_t / e_c - 1.0).abs() < 0.03);
    assert!((e_t / e_cp - 1.0).abs() < 0.03);
    // the full-width section includes the softer free zigzag sides (compression shows the same
    // −2.6 % between its full-width and interior regions), hence 3 % against the closed form
    assert!((e_t / e_th - 1.0).abs() < 0.03);
    assert!((grip[last] / rt.curve[last].stress - 1.0).abs() < 0.05);
}
