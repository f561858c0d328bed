//! Compression on a bonded hexagonal lattice: platen modulus vs the average stress and strain
//! tensors vs the closed-form lattice moduli (`docs/theory.md §"Affine elastic estimate"`).

use crate::common::*;
use mesodem_protocols::*;
use std::time::Instant;

fn elastic_config() -> CompressionConfig {
    elastic_compression(3e-4)
}

#[test]
fn platen_modulus_equals_tensor_modulus_within_3_percent() {
    let law = strong();
    let sp = prism(&law, 20, 46, 1e-4);
    let t0 = Instant::now();
    let r = run_compression(&sp, law, law.linear, &elastic_config()).unwrap();
    let m = &r.measurements;
    let (e_platen, e_tensor) = (m.modulus.unwrap(), r.region_modulus.unwrap());
    eprintln!(
        "n = {}, steps = {}, dt = {:.3e} s, {:.1} s wall; E platen {e_platen:.4e}, tensors \
         {e_tensor:.4e} ({:+.2} %); nu side {:?}, tensors {:?}; K/U at end {:.2e}",
        sp.particles.len(),
        m.steps,
        m.time_step,
        t0.elapsed().as_secs_f64(),
        100.0 * (e_platen / e_tensor - 1.0),
        r.poisson_ratio,
        r.region_poisson_ratio,
        m.peak.unwrap().kinetic_to_stored
    );
    assert_eq!(m.stop, StopReason::StrainLimit);
    assert!((e_platen / e_tensor - 1.0).abs() < 0.03);
    assert!((r.poisson_ratio.unwrap() / r.region_poisson_ratio.unwrap() - 1.0).abs() < 0.03);
}

#[test]
fn interior_moduli_equal_hex_lattice_theory() {
    let law = strong();
    let sp = prism(&law, 20, 46, 1e-4);
    let cfg = CompressionConfig {
        region: [0.6, 0.6],
        ..elastic_config()
    };
    let r = run_compression(&sp, law, law.linear, &cfg).unwrap();
    // flat joint, λ = 1, equal disks: K_n = k_n·2R·t = E*·t, K_s = K_n/κ*
    let (e_th, nu_th) = hex_lattice_moduli(E_STAR, E_STAR / KAPPA, 1.0);
    let (e, nu) = (r.region_modulus.unwrap(), r.region_poisson_ratio.unwrap());
    eprintln!(
        "interior: E {e:.4e} vs theory {e_th:.4e} ({:+.2} %), nu {nu:.4} vs {nu_th:.4}",
        100.0 * (e / e_th - 1.0)
    );
    assert!((e / e_th - 1.0).abs() < 0.01);
    assert!((nu - nu_th).abs() < 0.01);
}
