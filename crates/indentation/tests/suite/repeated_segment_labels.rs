//! Regression (#16): a KLA/Agilent export whose segment column repeats the label on every row
//! failed with "unloading fit window: 0 points, at least 5 needed". Cause: the reader started
//! a new segment at every non-blank label cell, so each row became a one-sample segment and
//! Oliver–Pharr got a two-sample "unloading". Consecutive equal labels now form one segment.

use mesodem_indentation::grid_analysis::{GridParams, IndentStatus, analyse_curve};
use mesodem_indentation::oliver_pharr::reduced_modulus_for;
use mesodem_indentation::synthetic::{SyntheticCurveParams, synthetic_curve};
use mesodem_indentation::{
    IdealBerkovich, IndentationCurve, IndentationError, IndenterElasticity, OliverPharrParams,
    ReaderParams, SegmentKind, SegmentSource, ThermalDrift, oliver_pharr, read_curve_str,
};

/// Fused silica–like sample tested on an XP at 100 mN (h_max ≈ 0.96 µm).
const E: f64 = 72e9;
const NU: f64 = 0.17;
const H: f64 = 9.0e9;

fn params() -> SyntheticCurveParams {
    SyntheticCurveParams {
        reduced_modulus: reduced_modulus_for(E, NU, &IndenterElasticity::DIAMOND),
        hardness: H,
        unloading_exponent: 1.35,
        p_max: 0.1,
        drift_hold_points: 60,
        ..Default::default()
    }
}

fn label(kind: SegmentKind) -> &'static str {
    match kind {
        SegmentKind::Loading => "Load Segment Type",
        SegmentKind::Hold => "Hold Segment Type",
        SegmentKind::Unloading => "Unload From Peak Segment Type",
        SegmentKind::ThermalDriftHold => "Thermal Drift Hold Segment",
    }
}

/// The layout: `Time (s),Depth (nm),Load (mN),Segment`, a label on every row, rows
/// given as (time s, depth m, load N, label).
fn write_csv(rows: &[(f64, f64, f64, &str)]) -> String {
    let mut s = String::from("Time (s),Depth (nm),Load (mN),Segment\n");
    for (t, h, p, l) in rows {
        s.push_str(&format!("{t:.4},{:.6},{:.9},{l}\n", h * 1e9, p * 1e3));
    }
    s
}

fn rows_of<'a>(c: &IndentationCurve, kinds: &[SegmentKind]) -> Vec<(f64, f64, f64, &'a str)> {
    let t = c.time.as_ref().unwrap();
    (0..c.len())
        .map(|i| (t[i], c.depth[i], c.load[i], label(kinds[i])))
        .collect()
}

fn kinds(c: &IndentationCurve) -> Vec<SegmentKind> {
    c.segments.iter().map(|s| s.kind).collect()
}

/// Load, hold, unload and thermal-drift hold, labelled on every row, with instrument-like
/// noise (0.2 nm, 0.5 µN) and 0.05 nm/s drift (KLA's default allowable drift rate) corrected
/// from a 60 s drift hold: E and H within 0.5 % of the prescription (the criterion).
/// The hold is long enough that the drift rate's own error (σ_h/√(n T²/12) ≈ 4e-4 nm/s over
/// 60 s) moves h_max by < 0.05 nm, 1e-4 of h_c.
#[test]
fn label_on_every_row_load_hold_unload_drift_gives_prescribed_e_and_h() {
    let p = SyntheticCurveParams {
        depth_noise: 0.2e-9,
        load_noise: 0.5e-6,
        drift_rate: 0.05e-9,
        drift_hold_points: 900,
        seed: 16,
        ..params()
    };
    let (c, _) = synthetic_curve(&p, &IdealBerkovich).unwrap();
    let text = write_csv(&rows_of(&c, &p.sample_kinds()));
    let curve = read_curve_str(&text, &ReaderParams::default()).unwrap();
    assert_eq!(curve.segment_source, SegmentSource::FileLabels);
    assert_eq!(
        kinds(&curve),
        [
            SegmentKind::Loading,
            SegmentKind::Hold,
            SegmentKind::Unloading,
            SegmentKind::ThermalDriftHold
        ]
    );
    let lengths: Vec<usize> = curve.segments.iter().map(|s| s.len()).collect();
    // The unloading starts at the last hold sample (h_max, P_max).
    assert_eq!(lengths, [400, 44, 301, 900]);
    let op = OliverPharrParams {
        sample_poisson_ratio: Some(NU),
        thermal_drift: ThermalDrift::FromDriftHold,
        ..Default::default()
    };
    let r = oliver_pharr(&curve, &IdealBerkovich, &op).unwrap();
    let e = r.youngs_modulus.unwrap();
    let (de, dh) = (e / E - 1.0, r.hardness / H - 1.0);
    let (ue, uh) = (
        r.uncertainty.youngs_modulus.unwrap() / E,
        r.uncertainty.hardness.unwrap() / H,
    );
    println!(
        "E {:.3} GPa (error {de:.2e}, u {ue:.1e}), H {:.4} GPa (error {dh:.2e}, u {uh:.1e}), \
         drift {:.4} nm/s, {} fit points, R² 1 − {:.1e}",
        e / 1e9,
        r.hardness / 1e9,
        r.drift_rate.unwrap() * 1e9,
        r.fit.points,
        1.0 - r.fit.r_squared
    );
    assert!(de.abs() < 5e-3 && dh.abs() < 5e-3, "E {de:e}, H {dh:e}");
    assert_eq!((r.cycles, r.segment_source), (1, SegmentSource::FileLabels));
}

/// The same file with the label only on the first row of each segment (blank cells below)
/// reads into the same segments.
#[test]
fn label_on_first_row_only_reads_the_same() {
    let p = params();
    let (c, _) = synthetic_curve(&p, &IdealBerkovich).unwrap();
    let k = p.sample_kinds();
    let every = write_csv(&rows_of(&c, &k));
    let mut first = rows_of(&c, &k);
    for i in (1..first.len()).rev() {
        if first[i].3 == first[i - 1].3 {
            first[i].3 = "";
        }
    }
    let a = read_curve_str(&every, &ReaderParams::default()).unwrap();
    let b = read_curve_str(&write_csv(&first), &ReaderParams::default()).unwrap();
    assert_eq!(a.segments, b.segments);
    assert_eq!(a.segments.len(), 4);
}

/// Two cycles: load to P_max/4, unload to half of that, reload, then load to the peak, hold,
/// unload, drift hold. The label "Load Segment Type" comes back, so it starts a second loading
/// segment; Oliver–Pharr takes the last unloading from the peak and reports two cycles.
#[test]
fn a_second_cycle_starts_new_segments_and_the_last_unloading_from_peak_is_used() {
    let p = params();
    let (c, _) = synthetic_curve(&p, &IdealBerkovich).unwrap();
    let k = p.sample_kinds();
    let base = rows_of(&c, &k);
    let split = p.loading_points / 2;
    let (hk, pk) = (c.depth[split], c.load[split]);
    let s1 = 4.0 * pk / hk; // an elastic unloading slope, twice the loading slope 2P/h
    let mut rows: Vec<(f64, f64, f64, &str)> = base[..=split].to_vec();
    for j in 1..=20 {
        let load = pk * (1.0 - 0.5 * f64::from(j) / 20.0);
        rows.push((0.0, hk - (pk - load) / s1, load, "Unload Segment Type"));
    }
    for j in 1..20 {
        let load = pk * (0.5 + 0.5 * f64::from(j) / 20.0);
        rows.push((0.0, hk - (pk - load) / s1, load, "Load Segment Type"));
    }
    rows.extend_from_slice(&base[split + 1..]);
    for (i, r) in rows.iter_mut().enumerate() {
        r.0 = i as f64 * p.sample_interval;
    }
    let curve = read_curve_str(&write_csv(&rows), &ReaderParams::default()).unwrap();
    assert_eq!(
        kinds(&curve),
        [
            SegmentKind::Loading,
            SegmentKind::Unloading,
            SegmentKind::Loading,
            SegmentKind::Hold,
            SegmentKind::Unloading,
            SegmentKind::ThermalDriftHold
        ]
    );
    assert_eq!(curve.cycles(), 2);
    let last = curve.unloading_from_peak().unwrap();
    assert_eq!(last, curve.segments[4]);
    let op = OliverPharrParams {
        sample_poisson_ratio: Some(NU),
        ..Default::default()
    };
    let r = oliver_pharr(&curve, &IdealBerkovich, &op).unwrap();
    let (de, dh) = (r.youngs_modulus.unwrap() / E - 1.0, r.hardness / H - 1.0);
    println!("two cycles: E error {de:.2e}, H error {dh:.2e}");
    // Noise-free, 9 significant digits written: as in tests/vendor_layouts.rs.
    assert!(de.abs() < 1e-6 && dh.abs() < 1e-6, "E {de:e}, H {dh:e}");
    assert_eq!(r.cycles, 2);
    assert!((r.p_max / p.p_max - 1.0).abs() < 1e-12);
    let row = analyse_curve(
        "two_cycles.csv",
        Ok(curve),
        &IdealBerkovich,
        &GridParams::default(),
    );
    assert_eq!(row.status, IndentStatus::Accepted, "{:?}", row.reason);
    assert_eq!(row.fit.map(|q| q.cycles), Some(2));
}

/// An unloading too short for the fit window: a typed error that names the file, lists the
/// segments with their lengths and says what would fix it; the grid row carries it.
#[test]
fn too_short_an_unloading_is_a_typed_error_naming_file_segments_and_fix() {
    let p = SyntheticCurveParams {
        unloading_points: 4,
        ..params()
    };
    let (c, _) = synthetic_curve(&p, &IdealBerkovich).unwrap();
    let text = write_csv(&rows_of(&c, &p.sample_kinds()));
    let curve = read_curve_str(&text, &ReaderParams::default()).unwrap();
    let e = oliver_pharr(&curve, &IdealBerkovich, &OliverPharrParams::default())
        .unwrap_err()
        .in_file("indent_07.csv");
    let IndentationError::NoUsableUnloading {
        file,
        segments,
        unloading_points,
        window_points,
        required,
        ..
    } = &e
    else {
        panic!("{e:?}")
    };
    assert_eq!(file.as_deref(), Some("indent_07.csv"));
    assert_eq!((segments.len(), *unloading_points, *required), (4, 5, 5));
    assert!(*window_points < 5);
    let msg = e.to_string();
    println!("{msg}");
    for needle in [
        "indent_07.csv",
        "segments found (labels)",
        "unloading (samples 444..449, 5 points)",
        "thermal drift hold (samples 449..509, 60 points)",
        "to fix: widen the fit window",
    ] {
        assert!(msg.contains(needle), "missing '{needle}' in: {msg}");
    }
    let row = analyse_curve(
        "indent_07.csv",
        Ok(curve),
        &IdealBerkovich,
        &GridParams::default(),
    );
    assert_eq!(row.status, IndentStatus::Failed);
    assert!(
        row.reason
            .unwrap()
            .contains("indent_07.csv: no usable unloading segment")
    );
}

/// A curve that only loads: the error says there is no unloading and how to fix it.
#[test]
fn a_curve_without_unloading_is_a_typed_error() {
    let h: Vec<f64> = (0..50).map(|i| 1e-8 * f64::from(i)).collect();
    let p: Vec<f64> = h.iter().map(|v| 1e10 * v * v).collect();
    let curve = IndentationCurve::new(h, p, None).unwrap();
    let e = oliver_pharr(&curve, &IdealBerkovich, &OliverPharrParams::default()).unwrap_err();
    assert!(matches!(
        e,
        IndentationError::NoUsableUnloading {
            unloading_points: 0,
            segment_source: SegmentSource::Detected,
            ..
        }
    ));
    let msg = e.in_file("only_loading.txt").to_string();
    println!("{msg}");
    assert!(msg.starts_with("only_loading.txt: no usable unloading segment"));
    assert!(msg.contains("the curve has no unloading segment") && msg.contains("loading (samples"));
    assert!(msg.contains("the load never falls after its peak"));
}
