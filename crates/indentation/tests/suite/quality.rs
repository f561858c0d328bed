//! Quality control: clean curves pass, pop-ins and load drops are caught with a reason.

use mesodem_indentation::quality::{Channel, QualityParams, check_curve};
use mesodem_indentation::synthetic::{PopIn, SyntheticCurveParams, synthetic_curve};
use mesodem_indentation::{IdealBerkovich, IndentationCurve, SegmentKind};

#[test]
fn clean_curves_pass_with_and_without_noise() {
    for seed in 0..20 {
        for noise in [0.0, 1.0] {
            let sp = SyntheticCurveParams {
                depth_noise: noise * 1e-9,
                load_noise: noise * 0.5e-3,
                drift_hold_points: 60,
                seed,
                ..Default::default()
            };
            let (c, _) = synthetic_curve(&sp, &IdealBerkovich).unwrap();
            let j = check_curve(&c, &QualityParams::default()).unwrap();
            assert!(
                j.is_empty(),
                "seed {seed} noise {noise}: {:?}",
                j.first().map(|j| j.reason())
            );
        }
    }
}

/// A 1 % h_max (≈ 190 nm) pop-in at half the peak load is found on loading, in depth.
#[test]
fn pop_in_on_loading_is_detected() {
    for seed in 0..10 {
        let (_, truth) =
            synthetic_curve(&SyntheticCurveParams::default(), &IdealBerkovich).unwrap();
        let jump = 0.01 * truth.h_max;
        let sp = SyntheticCurveParams {
            pop_in: Some(PopIn {
                load_fraction: 0.5,
                depth_jump: jump,
            }),
            depth_noise: 1e-9,
            load_noise: 0.5e-3,
            seed,
            ..Default::default()
        };
        let (c, _) = synthetic_curve(&sp, &IdealBerkovich).unwrap();
        let j = check_curve(&c, &QualityParams::default()).unwrap();
        assert_eq!(j.len(), 1, "{j:?}");
        assert_eq!(
            (j[0].segment, j[0].channel),
            (SegmentKind::Loading, Channel::Depth)
        );
        assert!((j[0].size / jump - 1.0).abs() < 0.05);
        assert!((j[0].load / sp.p_max - 0.5).abs() < 0.01);
        assert!(j[0].reason().contains("depth jump"));
    }
}

/// A sudden 3 % load drop during unloading (cracking) is found on the load channel.
#[test]
fn load_drop_on_unloading_is_detected() {
    let (c, _) = synthetic_curve(&SyntheticCurveParams::default(), &IdealBerkovich).unwrap();
    let u = c.segment(SegmentKind::Unloading).unwrap();
    let k = u.start + 50;
    let mut load = c.load.clone();
    for p in &mut load[k..u.end] {
        *p -= 0.03 * 7.5;
    }
    let c2 = IndentationCurve::new(c.depth.clone(), load, c.time.clone()).unwrap();
    let j = check_curve(&c2, &QualityParams::default()).unwrap();
    assert!(
        j.iter().any(|j| j.segment == SegmentKind::Unloading
            && j.channel == Channel::Load
            && j.index == k - 1),
        "{j:?}"
    );
}
