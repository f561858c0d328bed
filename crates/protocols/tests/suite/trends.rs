//! The trends the paper's calibration relies on (Yang et al. 2026, §4.3.2–4.3.3), on genesis
//! specimens of the paper's mixture (M20L30, the calibration's quick scale: paste median
//! doubled) at the default loading rates: flexural strength rises monotonically with σt over
//! 5–20 MPa; compressive strength rises with c at fixed σt.
//!
//! Every run is also checked to be quasi-static: on the rising branch from 20 % of the peak
//! stress up to the first softening (the first sample 2 % below the running maximum) or the
//! peak, whichever comes first, the kinetic energy stays below 1 % of the stored energy. After
//! the first macroscopic crack the kinetic energy also holds its waves and the fragments it
//! released, which measure the fracture, not the loading: in a quick compression prism a burst
//! of 120 breaks at 95 % of the peak leaves K/U at 1.9e-2 for thousands of steps (a spalled
//! piece flies at constant speed, and local damping, ∝ |F|, does not slow a free body). That
//! maximum is reported, not asserted.

use crate::common::*;
use mesodem_packing::Geometry;
use mesodem_protocols::*;
use std::time::Instant;

/// The run `label` stopped after its peak, with at least 20 quasi-static samples before it
/// whose kinetic-to-stored energy ratio stays below 1 % ([`kinetic_ratios`]).
fn assert_quasi_static(m: &Measurements, samples: usize, quiet: f64, label: &str) {
    assert_eq!(m.stop, StopReason::PostPeakDrop);
    assert!(samples >= 20, "{label}: {samples} quasi-static samples");
    assert!(quiet < 0.01, "{label}: K/U before peak {quiet}");
}

/// (max K/U on the quasi-static branch, its sample count, max K/U over all samples from 20 %
/// of the peak to the peak). The quasi-static branch starts at the first sample at 20 % of the
/// peak and ends at the first sample 2 % below the running maximum of the stress from there, or
/// at the peak.
fn kinetic_ratios(curve: &[CurvePoint], peak: &Peak) -> (f64, usize, f64) {
    let (mut quiet, mut samples, mut all) = (0.0f64, 0usize, 0.0f64);
    let (mut running, mut softened) = (f64::NEG_INFINITY, false);
    let start = curve
        .iter()
        .position(|p| p.stress >= 0.2 * peak.stress)
        .unwrap_or(peak.index);
    for p in &curve[start..peak.index] {
        running = running.max(p.stress);
        softened |= p.stress < 0.98 * running;
        let ratio = p.kinetic_energy / p.stored_energy.max(f64::MIN_POSITIVE);
        all = all.max(ratio);
        if !softened {
            quiet = quiet.max(ratio);
            samples += 1;
        }
    }
    (quiet, samples, all)
}

#[test]
fn flexural_strength_rises_with_tensile_strength() {
    // The beam keeps the installation gap of 0.02 d50 that this test was written for. With
    // the default 0.2 d50 the quick beam breaks its first joints early and carries more load
    // after them, so its stress curve drops by more than 2 % within a sample or two of 20 %
    // of the peak and the quasi-static branch below has no points to check (1–2 samples on
    // 2026-12-17, at sample intervals of 100 and 10 steps). Open: a quasi-static criterion
    // for beams that do not fail at their first break.
    let beam = genesis_with_gap(Geometry::QUICK_FLEXURE, 5, 0.02);
    let mut strengths = Vec::new();
    for sigma_t in [5e6, 10e6, 15e6, 20e6] {
        let law = genesis_material(&beam, sigma_t, 150e6, 0.35);
        let cfg = FlexureConfig {
            seat_damping: Some(0.7),
            ..FlexureConfig::default()
                .scaled(Geometry::QUICK_FLEXURE.width / Geometry::FLEXURE.width)
        };
        let t0 = Instant::now();
        let r = run_flexure(&beam, law, genesis_support_law(&beam), &cfg).unwrap();
        let m = &r.measurements;
        let peak = m.peak.unwrap();
        let (quiet, samples, all) = kinetic_ratios(&r.curve, &peak);
        eprintln!(
            "σt {:.0} MPa: flexural strength {:.2} MPa at ε {:.3e}, stop {:?}, {} steps {:.1} s, \
             breaks {:?}, K/U before peak {quiet:.2e} over {samples} samples (all {all:.2e}), at peak \
             {:.2e}",
            sigma_t / 1e6,
            peak.stress / 1e6,
            peak.strain,
            m.stop,
            m.steps,
            t0.elapsed().as_secs_f64(),
            m.breaks,
            peak.kinetic_to_stored
        );
        assert_quasi_static(m, samples, quiet, &format!("σt {sigma_t}"));
        strengths.push(peak.stress);
    }
    assert!(strengths.windows(2).all(|w| w[1] > w[0]), "{strengths:?}");
}

#[test]
fn compressive_strength_rises_with_cohesion() {
    let (prism, quick_law) = quick_prism();
    let mut strengths = Vec::new();
    // c doubles per step: on a 366-particle prism the peak moves by up to 12 % from the
    // trajectory alone (docs/performance.md, noise floor), so 150 vs 100 MPa is not resolved
    for cohesion in [50e6, 100e6, 200e6] {
        let law = genesis_material(prism, 15e6, cohesion, 0.35);
        let t0 = Instant::now();
        let run;
        // c = 100 MPa is the quick prism's own material: its run is the one the binary shares
        let r = if law == quick_law {
            quick_uniaxial()
        } else {
            run = run_compression(prism, law, law.linear, &CompressionConfig::default()).unwrap();
            &run
        };
        let m = &r.measurements;
        let peak = m.peak.unwrap();
        let (quiet, samples, all) = kinetic_ratios(&r.curve, &peak);
        eprintln!(
            "c {:.0} MPa: compressive strength {:.1} MPa at ε {:.3e}, E {:.3e}, ν {:?}, stop {:?}, \
             {} steps {:.1} s, breaks {:?}, K/U before peak {quiet:.2e} over {samples} samples (all \
             {all:.2e})",
            cohesion / 1e6,
            peak.stress / 1e6,
            peak.strain,
            m.modulus.unwrap_or(f64::NAN),
            r.poisson_ratio,
            m.stop,
            m.steps,
            t0.elapsed().as_secs_f64(),
            m.breaks
        );
        assert_quasi_static(m, samples, quiet, &format!("c {cohesion}"));
        strengths.push(peak.stress);
    }
    // measured (seeds 5 and 7): ×1.31–1.47 per doubling of c
    assert!(
        strengths.windows(2).all(|w| w[1] > 1.15 * w[0]),
        "{strengths:?}"
    );
}
