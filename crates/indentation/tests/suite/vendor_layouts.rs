//! Every supported vendor layout, written by the test itself from a synthetic curve of
//! prescribed E, ν and H (Berkovich power-law unloading), then read → segmented → Oliver–Pharr:
//! the recovered M, E and H must equal the prescribed ones. No third-party data.
//!
//! Tolerance of the noise-free round trips: every number is written with at least 9
//! significant digits (relative rounding ≤ 5e-10 of h_max and P_max); the unloading fit maps
//! data errors into S with a gain of order 10² (three correlated parameters on ~170 points),
//! and M, H depend on S and h_max with gains ≤ 2. So 1e-6 holds a margin of ~10 over that
//! bound, and a reader that shifts a column, a unit or a segment by one sample fails it
//! (one-sample shift of h_max: ≥ 1e-4 in H).

use mesodem_indentation::oliver_pharr::reduced_modulus_for;
use mesodem_indentation::synthetic::{SyntheticCurveParams, synthetic_curve};
use mesodem_indentation::{
    IdealBerkovich, IndentationCurve, IndenterElasticity, OliverPharrParams, OliverPharrResult,
    ReaderParams, SegmentKind, SegmentSource, oliver_pharr, read_curve_bytes,
};

const TOL: f64 = 1e-6;

/// A prescribed material and test: E (Pa), ν, H (Pa), P_max (N), m.
struct Prescribed {
    young: f64,
    poisson: f64,
    hardness: f64,
    p_max: f64,
    m: f64,
}

impl Prescribed {
    fn params(&self, drift_hold_points: usize) -> SyntheticCurveParams {
        SyntheticCurveParams {
            reduced_modulus: reduced_modulus_for(
                self.young,
                self.poisson,
                &IndenterElasticity::DIAMOND,
            ),
            hardness: self.hardness,
            unloading_exponent: self.m,
            p_max: self.p_max,
            drift_hold_points,
            ..Default::default()
        }
    }

    fn curve(&self, drift_hold_points: usize) -> (SyntheticCurveParams, IndentationCurve) {
        let p = self.params(drift_hold_points);
        let (c, _) = synthetic_curve(&p, &IdealBerkovich).unwrap();
        (p, c)
    }

    /// Reads `bytes`, analyses them and checks M, E, H against the prescription.
    fn check(&self, layout: &str, bytes: &[u8], source: SegmentSource) -> OliverPharrResult {
        let curve = read_curve_bytes(bytes, &ReaderParams::default())
            .unwrap_or_else(|e| panic!("{layout}: {e}"));
        assert_eq!(curve.segment_source, source, "{layout}");
        let params = OliverPharrParams {
            sample_poisson_ratio: Some(self.poisson),
            ..Default::default()
        };
        let r = oliver_pharr(&curve, &IdealBerkovich, &params)
            .unwrap_or_else(|e| panic!("{layout}: {e}"));
        let m_true = self.young / (1.0 - self.poisson * self.poisson);
        let e = r.youngs_modulus.unwrap_or(f64::NAN);
        let errs = [
            r.indentation_modulus / m_true - 1.0,
            e / self.young - 1.0,
            r.hardness / self.hardness - 1.0,
        ];
        println!(
            "{layout}: {} samples, {} segments ({:?}); M {:.4} GPa (error {:.1e}), E {:.4} GPa \
             ({:.1e}), H {:.4} GPa ({:.1e}); fit {} points, R² 1 − {:.1e}",
            curve.len(),
            curve.segments.len(),
            curve.segment_source,
            r.indentation_modulus / 1e9,
            errs[0],
            e / 1e9,
            errs[1],
            r.hardness / 1e9,
            errs[2],
            r.fit.points,
            1.0 - r.fit.r_squared
        );
        assert!(errs.iter().all(|x| x.abs() < TOL), "{layout}: {errs:?}");
        r
    }
}

/// KLA/Agilent segment label of each sample, as the instruments name them.
fn kla_label(kind: SegmentKind) -> &'static str {
    match kind {
        SegmentKind::Loading => "Load Segment Type",
        SegmentKind::Hold => "Hold Segment Type",
        SegmentKind::Unloading => "Unload From Peak Segment Type",
        SegmentKind::ThermalDriftHold => "Thermal Drift Hold Segment",
    }
}

fn time(c: &IndentationCurve, i: usize) -> f64 {
    c.time.as_ref().map_or(i as f64, |t| t[i])
}

/// KLA/Agilent XP, exported as CSV: a quoted preamble, `Segment` first, the KLA channel
/// names with units in parentheses, one (quoted) label on every row, an `END` row without
/// data after the last segment.
#[test]
fn kla_agilent_xp_csv_with_segment_label_on_every_row() {
    let fused_silica = Prescribed {
        young: 72e9,
        poisson: 0.17,
        hardness: 9.0e9,
        p_max: 0.1,
        m: 1.35,
    };
    let (p, c) = fused_silica.curve(60);
    let kinds = p.sample_kinds();
    let mut s = String::from(
        "\"Test 001\"\n\"Sample Name\",\"Fused Silica\"\n\"Tip\",\"Berkovich\"\n\
         \"Number of Points\",\"0\"\n\n\
         Segment,Displacement Into Surface (nm),Load On Sample (mN),Time On Sample (s),\
         Harmonic Contact Stiffness (N/m)\n",
    );
    for (i, &kind) in kinds.iter().enumerate() {
        s.push_str(&format!(
            "\"{}\",{:.6},{:.9},{:.4},\n",
            kla_label(kind),
            c.depth[i] * 1e9,
            c.load[i] * 1e3,
            time(&c, i)
        ));
    }
    s.push_str("\"END\",,,,\n");
    let r = fused_silica.check("XP csv", s.as_bytes(), SegmentSource::FileLabels);
    assert_eq!(r.cycles, 1);
}

/// KLA G200 (NanoSuite) exported as tab-separated text: preamble, header row of channel names,
/// a unit row below it, the label on every row.
#[test]
fn kla_g200_text_with_unit_row_and_segment_labels() {
    let uhpc = Prescribed {
        young: 35e9,
        poisson: 0.2,
        hardness: 1.1e9,
        p_max: 0.5,
        m: 1.5,
    };
    let (p, c) = uhpc.curve(40);
    let kinds = p.sample_kinds();
    let mut s = String::from(
        "Test 002\nMethod\tG-Series XP CSM Standard Hardness\nAllowable Drift Rate\t0.05\n\
         Segment\tTime On Sample\tDisplacement Into Surface\tLoad On Sample\tHarmonic Contact \
         Stiffness\n\ts\tnm\tmN\tN/m\n",
    );
    for (i, &kind) in kinds.iter().enumerate() {
        s.push_str(&format!(
            "{}\t{:.4}\t{:.6}\t{:.9}\t0\n",
            kla_label(kind),
            time(&c, i),
            c.depth[i] * 1e9,
            c.load[i] * 1e3
        ));
    }
    uhpc.check("G200 text", s.as_bytes(), SegmentSource::FileLabels);
}

/// Anton Paar (Indentation software ASCII export): preamble, `;` separators, decimal comma,
/// `Pd [nm]` and `Fn [mN]`, no segment column (segments detected).
#[test]
fn anton_paar_semicolon_decimal_comma_pd_fn() {
    let paste = Prescribed {
        young: 30e9,
        poisson: 0.2,
        hardness: 0.865e9,
        p_max: 7.5,
        m: 1.4,
    };
    let (_, c) = paste.curve(0);
    let mut s = String::from(
        "Anton Paar Indentation\r\nSample;UHPC paste F17.5\r\nIndenter;Berkovich\r\n\
         Approach speed;2000 nm/min\r\n\r\nTime [s];Pd [nm];Fn [mN]\r\n",
    );
    for i in 0..c.len() {
        s.push_str(
            &format!(
                "{:.4};{:.5};{:.7}\r\n",
                time(&c, i),
                c.depth[i] * 1e9,
                c.load[i] * 1e3
            )
            .replace('.', ","),
        );
    }
    paste.check("Anton Paar", s.as_bytes(), SegmentSource::Detected);
}

/// Bruker/Hysitron TriboScan text: Latin-1 `µ`, CR-only line ends, date and `Number of
/// Points = …` preamble, `Depth (nm)`, `Load (µN)`, `Time (s)` and volt channels, blank lines
/// between segments.
#[test]
fn hysitron_triboscan_text_cr_line_ends_latin1() {
    let steel = Prescribed {
        young: 210e9,
        poisson: 0.3,
        hardness: 4.0e9,
        p_max: 5e-3,
        m: 1.45,
    };
    let (p, c) = steel.curve(0);
    let kinds = p.sample_kinds();
    let mut s = format!(
        "12/03/2024 10:31:02 AM\rNumber of Points = {}\r\rDepth (nm)\tLoad (\u{b5}N)\tTime (s)\t\
         Depth (V)\tLoad (V)\r",
        c.len()
    );
    for i in 0..c.len() {
        if i > 0 && kinds[i] != kinds[i - 1] {
            s.push('\r');
        }
        s.push_str(&format!(
            "{:.6}\t{:.6}\t{:.4}\t{:.6}\t{:.6}\r",
            c.depth[i] * 1e9,
            c.load[i] * 1e6,
            time(&c, i),
            c.depth[i] * 1e5,
            c.load[i] * 1e2
        ));
    }
    let latin1: Vec<u8> = s.chars().map(|ch| ch as u8).collect();
    assert!(
        std::str::from_utf8(&latin1).is_err(),
        "µ must be one Latin-1 byte"
    );
    steel.check("TriboScan", &latin1, SegmentSource::Detected);
}

/// A generic CSV: no preamble, `_unit` suffixes, SI-prefixed units, decimal point.
#[test]
fn generic_csv_with_unit_suffixes() {
    let alloy = Prescribed {
        young: 110e9,
        poisson: 0.33,
        hardness: 3.0e9,
        p_max: 0.2,
        m: 1.3,
    };
    let (_, c) = alloy.curve(0);
    let mut s = String::from("time_s,depth_um,load_mN\n");
    for i in 0..c.len() {
        s.push_str(&format!(
            "{:.4},{:.9},{:.9}\n",
            time(&c, i),
            c.depth[i] * 1e6,
            c.load[i] * 1e3
        ));
    }
    alloy.check("generic csv", s.as_bytes(), SegmentSource::Detected);
}
