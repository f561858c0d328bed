//! Arbitrary short curves (random values, random caller-given segments) through quality
//! control, Oliver–Pharr, the grid row and the Gaussian mixture never panic: they fail with a typed
//! error or succeed.

use mesodem_indentation::gaussian_mixture::{
    ComponentCount, GaussianMixtureParams, fit_gaussian_mixture,
};
use mesodem_indentation::grid_analysis::{GridParams, analyse_curve};
use mesodem_indentation::inversion::IndentValue;
use mesodem_indentation::quality::{QualityParams, check_curve};
use mesodem_indentation::{
    IdealBerkovich, IndentationCurve, OliverPharrParams, ReaderParams, Segment, SegmentKind,
    SegmentSource, oliver_pharr, read_curve_str,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[test]
fn arbitrary_curves_never_panic() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let kinds = [
        SegmentKind::Loading,
        SegmentKind::Hold,
        SegmentKind::Unloading,
        SegmentKind::ThermalDriftHold,
    ];
    for case in 0..20000 {
        let n = rng.gen_range(8..24);
        let pick = |rng: &mut ChaCha8Rng| match rng.gen_range(0..4) {
            0 => 0.0,
            1 => rng.gen_range(-1.0..1.0),
            2 => 1.0,
            _ => rng.gen_range(0.0..1e-5),
        };
        let h: Vec<f64> = (0..n).map(|_| pick(&mut rng)).collect();
        let p: Vec<f64> = (0..n).map(|_| pick(&mut rng)).collect();
        let t: Vec<f64> = (0..n).map(|i| i as f64 * rng.gen_range(0.0..2.0)).collect();
        let curves = [
            IndentationCurve::new(h.clone(), p.clone(), Some(t.clone())),
            {
                let mut segs = Vec::new();
                let mut s = 0;
                while s < n {
                    let e = (s + rng.gen_range(1..6)).min(n);
                    segs.push(Segment {
                        kind: kinds[rng.gen_range(0..4)],
                        start: s,
                        end: e,
                    });
                    s = e;
                }
                IndentationCurve::with_segments(
                    h.clone(),
                    p.clone(),
                    Some(t.clone()),
                    segs,
                    SegmentSource::FileLabels,
                )
            },
        ];
        for c in curves {
            if let Ok(c) = &c {
                let _ = check_curve(c, &QualityParams::default());
                for drift in [false, true] {
                    let mut op = OliverPharrParams::default();
                    if drift {
                        op.thermal_drift = mesodem_indentation::ThermalDrift::FromDriftHold;
                    }
                    let _ = oliver_pharr(c, &IdealBerkovich, &op);
                }
            }
            let _ = analyse_curve(
                &format!("case {case}"),
                c,
                &IdealBerkovich,
                &GridParams::default(),
            );
        }
        let text: String = (0..n).map(|i| format!("{};{}\n", h[i], p[i])).collect();
        let _ = read_curve_str(
            &format!("Pd [nm];Fn [mN]\n{text}"),
            &ReaderParams::default(),
        );
        let v: Vec<IndentValue> = (0..n)
            .map(|i| IndentValue {
                modulus: h[i].abs() + 1.0,
                hardness: p[i].abs() + 1.0,
            })
            .collect();
        let _ = fit_gaussian_mixture(
            &v,
            &GaussianMixtureParams {
                components: ComponentCount::ByBic { max: 3 },
                starts: 1,
                max_iterations: 200,
                ..Default::default()
            },
        );
    }
}

/// Realistic curves, truncated anywhere and with a few samples overwritten.
#[test]
fn damaged_synthetic_curves_never_panic() {
    use mesodem_indentation::synthetic::{SyntheticCurveParams, synthetic_curve};
    let sp = SyntheticCurveParams {
        drift_hold_points: 30,
        depth_noise: 0.5e-9,
        ..Default::default()
    };
    let (c, _) = synthetic_curve(&sp, &IdealBerkovich).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for _ in 0..400 {
        let len = rng.gen_range(8..=c.len());
        let from = rng.gen_range(0..=(c.len() - len).min(50));
        let mut h = c.depth[from..from + len].to_vec();
        let mut p = c.load[from..from + len].to_vec();
        let t = c.time.as_ref().map(|t| t[from..from + len].to_vec());
        for _ in 0..rng.gen_range(0..4) {
            let i = rng.gen_range(0..len);
            let v = [0.0, -1e-6, 1.0, 1e-12][rng.gen_range(0..4)];
            if rng.gen_range(0..2) == 0 {
                h[i] = v
            } else {
                p[i] = v
            }
        }
        let curve = IndentationCurve::new(h, p, t);
        let op = OliverPharrParams {
            thermal_drift: mesodem_indentation::ThermalDrift::FromDriftHold,
            ..Default::default()
        };
        if let Ok(c) = &curve {
            let _ = oliver_pharr(c, &IdealBerkovich, &op);
        }
        let _ = analyse_curve("damaged", curve, &IdealBerkovich, &GridParams::default());
    }
}
