//! Readers: formats, unit conversion, segment labels, and typed errors on bad input.

use mesodem_indentation::synthetic::{SyntheticCurveParams, synthetic_curve};
use mesodem_indentation::{
    IdealBerkovich, IndentationError, OliverPharrParams, ReaderParams, SegmentKind, SegmentSource,
    oliver_pharr, read_curve_bytes, read_curve_str,
};
use proptest::prelude::*;
use std::sync::LazyLock;

fn rd(s: &str) -> Result<mesodem_indentation::IndentationCurve, IndentationError> {
    read_curve_str(s, &ReaderParams::default())
}

/// A loading–hold–unloading table with `n` rows, values in nm, mN, s.
fn rows(n: usize) -> Vec<(f64, f64, f64)> {
    (0..n)
        .map(|i| {
            let x = i as f64 / (n - 1) as f64;
            let p = if x < 0.5 {
                2.0 * x
            } else {
                2.0 * (1.0 - x) + 0.2 * (x - 0.5)
            };
            (1000.0 * p.sqrt(), 100.0 * p, 0.5 * i as f64)
        })
        .collect()
}

fn table(sep: &str, decimal_comma: bool, header: &str, n: usize) -> String {
    let mut s = String::from(header);
    s.push('\n');
    for (h, p, t) in rows(n) {
        let line = format!("{h}{sep}{p}{sep}{t}\n");
        s.push_str(&if decimal_comma {
            line.replace('.', ",")
        } else {
            line
        });
    }
    s
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs().max(1e-300)
}

#[test]
fn comma_separated_with_micrometres_converts_to_si() {
    let s = "Pd [µm],Fn [mN],Time [s]\n1.5,2.0,0.1\n".to_string() + &"2.0,3.0,0.2\n".repeat(9);
    let c = rd(&s).unwrap();
    assert!(
        close(c.depth[0], 1.5e-6)
            && close(c.load[0], 2e-3)
            && close(c.time.as_ref().unwrap()[0], 0.1)
    );
}

#[test]
fn semicolon_decimal_comma_with_preamble() {
    let body = table(";", true, "Pd [nm];Fn [mN];Time [s]", 40);
    let s = format!("Sample;UHPC paste\nMethod;Berkovich 20 µm\nIndenter;Berkovich\n\n{body}");
    let c = rd(&s).unwrap();
    let r = rows(40);
    assert_eq!(c.len(), 40);
    assert!(close(c.depth[7], r[7].0 * 1e-9) && close(c.load[7], r[7].1 * 1e-3));
    assert_eq!(c.segment_source, SegmentSource::Detected);
    assert!(c.segment(SegmentKind::Unloading).is_some());
}

#[test]
fn tab_separated_with_decimal_comma() {
    let c = rd(&table("\t", true, "Pd (nm)\tFn (mN)\tTime (s)", 30)).unwrap();
    assert_eq!(c.len(), 30);
}

#[test]
fn hysitron_text_with_cr_line_ends_and_volt_columns() {
    let mut s = String::from(
        "12/03/2024 10:31:02 AM\rNumber of Points = 30\r\rDepth (nm)\tLoad (µN)\tTime (s)\tDepth (V)\tLoad (V)\r",
    );
    for (i, (h, p, t)) in rows(30).into_iter().enumerate() {
        s.push_str(&format!("{h}\t{}\t{t}\t0.1\t0.2\r", p * 1000.0));
        if i == 14 {
            s.push('\r'); // blank line between segments
        }
    }
    let c = rd(&s).unwrap();
    assert_eq!(c.len(), 30);
    assert!(close(c.load[5], rows(30)[5].1 * 1e-3)); // µN × 1000 → same N as mN table
}

#[test]
fn whitespace_header_with_units_in_parentheses() {
    let c = rd(&table(" ", false, "Depth (nm) Load (µN) Time (s)", 20)).unwrap();
    assert!(close(c.load[3], rows(20)[3].1 * 1e-6));
}

#[test]
fn latin1_and_utf16_are_decoded() {
    let text = table("\t", false, "Depth (nm)\tLoad (\u{b5}N)\tTime (s)", 20);
    let latin1: Vec<u8> = text.chars().map(|c| c as u8).collect();
    assert!(std::str::from_utf8(&latin1).is_err());
    let c = read_curve_bytes(&latin1, &ReaderParams::default()).unwrap();
    assert!(close(c.load[3], rows(20)[3].1 * 1e-6));
    let mut utf16 = vec![0xFF, 0xFE];
    utf16.extend(text.encode_utf16().flat_map(u16::to_le_bytes));
    assert_eq!(
        read_curve_bytes(&utf16, &ReaderParams::default())
            .unwrap()
            .len(),
        20
    );
}

#[test]
fn unit_row_below_header() {
    let mut s = String::from("Pd\tFn\tTime\n[nm]\t[mN]\t[s]\n");
    for (h, p, t) in rows(12) {
        s.push_str(&format!("{h}\t{p}\t{t}\n"));
    }
    assert!(close(rd(&s).unwrap().depth[2], rows(12)[2].0 * 1e-9));
}

#[test]
fn kla_segment_labels_are_used() {
    let mut s = String::from(
        "Segment\tDisplacement Into Surface [nm]\tLoad On Sample [mN]\tTime On Sample [s]\n",
    );
    let labels = [
        (0, "Load Segment Type"),
        (10, "Hold Segment Type"),
        (14, "Unload From Peak Segment Type"),
        (24, "Thermal Drift Hold Segment"),
    ];
    for i in 0..34 {
        let lab = labels.iter().find(|l| l.0 == i).map_or("", |l| l.1);
        let (h, p) = match i {
            0..10 => (100.0 * i as f64, 10.0 * i as f64),
            10..14 => (1000.0 + i as f64, 100.0),
            14..24 => (
                1013.0 - 20.0 * (i - 13) as f64,
                100.0 - 9.0 * (i - 13) as f64,
            ),
            _ => (800.0, 10.0),
        };
        s.push_str(&format!("{lab}\t{h}\t{p}\t{i}\n"));
    }
    let c = rd(&s).unwrap();
    assert_eq!(c.segment_source, SegmentSource::FileLabels);
    let u = c.segment(SegmentKind::Unloading).unwrap();
    assert_eq!((u.start, u.end), (13, 24)); // starts at the last hold sample
    assert_eq!(c.segment(SegmentKind::ThermalDriftHold).unwrap().start, 24);
    assert_eq!(c.segment(SegmentKind::Hold).unwrap().end, 13);
}

/// Write a synthetic curve as an Anton Paar–style export (µm, mN, semicolon, decimal comma),
/// read it back and analyse: same E_r and H as the in-memory curve to text precision.
#[test]
fn anton_paar_style_round_trip_through_text() {
    let sp = SyntheticCurveParams::default();
    let (curve, _) = synthetic_curve(&sp, &IdealBerkovich).unwrap();
    let s = mesodem_indentation::synthetic::curve_to_text(&curve);
    assert!(s.contains("Pd [µm];Fn [mN];Time [s]") && s.contains(','));
    let back = rd(&s).unwrap();
    let a = oliver_pharr(&curve, &IdealBerkovich, &OliverPharrParams::default()).unwrap();
    let b = oliver_pharr(&back, &IdealBerkovich, &OliverPharrParams::default()).unwrap();
    assert!((a.reduced_modulus / b.reduced_modulus - 1.0).abs() < 1e-6);
    assert!((a.hardness / b.hardness - 1.0).abs() < 1e-6);
}

#[test]
fn typed_errors_on_bad_input() {
    assert_eq!(rd(""), Err(IndentationError::Empty));
    assert_eq!(rd("\n\r\n  \n"), Err(IndentationError::Empty));
    assert!(matches!(
        rd("hello world\nfoo bar\n"),
        Err(IndentationError::NoHeader { .. })
    ));
    assert!(matches!(
        rd(&table(",", false, "Depth,Load,Time", 10)),
        Err(IndentationError::MissingUnit { .. })
    ));
    assert!(matches!(
        rd(&table(",", false, "Depth (V),Load (mN),Time (s)", 10)),
        Err(IndentationError::WrongUnit {
            expected: "length",
            ..
        })
    ));
    assert!(matches!(
        rd(&table(",", false, "Depth (furlong),Load (mN),Time (s)", 10)),
        Err(IndentationError::UnknownUnit { .. })
    ));
    assert!(matches!(
        rd(&table(",", false, "Depth (nm),Time (s),Other (V)", 10)),
        Err(IndentationError::MissingColumn { quantity: "load" })
    ));
    assert!(matches!(
        rd(&table(",", false, "Time (s),Load (mN),Other (V)", 10)),
        Err(IndentationError::MissingColumn { quantity: "depth" })
    ));
    let nan = table(",", false, "Depth (nm),Load (mN),Time (s)", 10).replacen("\n0,", "\nNaN,", 1);
    assert!(matches!(
        rd(&nan),
        Err(IndentationError::NonFinite { line: 2, column: 1 })
    ));
    let mut trunc = table(",", false, "Depth (nm),Load (mN),Time (s)", 12);
    trunc.truncate(trunc.len() - 6);
    assert!(
        matches!(
            rd(&trunc),
            Err(IndentationError::MissingField { .. }) | Err(IndentationError::BadNumber { .. })
        ),
        "{:?}",
        rd(&trunc)
    );
    let text = table(",", false, "Depth (nm),Load (mN),Time (s)", 10) + "end of data,x,y\n";
    assert!(matches!(
        rd(&text),
        Err(IndentationError::BadNumber { line: 12, .. })
    ));
    assert!(matches!(
        rd(&table(",", false, "Depth (nm),Load (mN),Time (s)", 5)),
        Err(IndentationError::TooFewPoints { .. })
    ));
    let neg = table(",", false, "Depth (nm),Load (mN),Time (s)", 10)
        .replace(",", ",-")
        .replacen(",-Load (mN),-Time", ",Load (mN),Time", 1);
    assert!(
        matches!(rd(&neg), Err(IndentationError::NonPositiveLoad { .. })),
        "{:?}",
        rd(&neg)
    );
}

/// Valid files of every supported layout, as bytes: semicolon + decimal comma + CRLF (Anton
/// Paar), tab, whitespace with units in parentheses, Hysitron CR line ends, UTF-16.
fn valid_files() -> Vec<Vec<u8>> {
    let crlf = table(";", true, "Pd [µm];Fn [mN];Time [s]", 60).replace("\n", "\r\n");
    let tab = table("\t", false, "Depth (nm)\tLoad (µN)\tTime (s)", 40);
    let space = table(" ", false, "Depth (nm) Load (µN) Time (s)", 30);
    let cr = table("\t", false, "Depth (nm)\tLoad (µN)\tTime (s)", 30).replace('\n', "\r");
    let mut utf16 = vec![0xFF, 0xFE];
    utf16.extend(tab.encode_utf16().flat_map(u16::to_le_bytes));
    vec![
        crlf.into_bytes(),
        tab.into_bytes(),
        space.into_bytes(),
        cr.into_bytes(),
        utf16,
    ]
}

static FILES: LazyLock<Vec<Vec<u8>>> = LazyLock::new(valid_files);

#[test]
fn the_fuzzed_valid_files_read() {
    for f in FILES.iter() {
        assert!(read_curve_bytes(f, &ReaderParams::default()).unwrap().len() >= 30);
    }
}

proptest! {
    #![proptest_config(mesodem_core::fuzz::config())]

    /// Curve reader fuzz target: random bytes and mutated valid files (flips, cuts,
    /// insertions, deletions, duplications) read as a curve of equal-length finite arrays
    /// or give a typed error, never a panic.
    #[test]
    fn fuzz_curve_reader(
        k in 0usize..5,
        random in mesodem_core::fuzz::bytes(2000),
        edits in proptest::collection::vec(mesodem_core::fuzz::mutation(), 1..=8),
    ) {
        let mut m = FILES[k].clone();
        for e in &edits {
            e.apply(&mut m);
        }
        for bytes in [random, m] {
            if let Ok(c) = read_curve_bytes(&bytes, &ReaderParams::default()) {
                prop_assert_eq!(c.depth.len(), c.load.len());
                prop_assert!(c.depth.iter().chain(&c.load).all(|v| v.is_finite()));
            }
        }
    }

    /// Random printable text with separators and numbers never panics.
    #[test]
    fn random_tables_never_panic(s in "[0-9a-zA-Z ,;\t\r\n\\.\\-\\[\\]\\(\\)µ]{0,600}") {
        let _ = read_curve_str(&s, &ReaderParams::default());
        let _ = read_curve_str(&format!("Depth (nm);Load (mN)\n{s}"), &ReaderParams::default());
    }
}
