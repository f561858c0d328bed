//! Folder analysis end to end: a seeded synthetic grid in a fresh temporary folder →
//! `analyse_folder` → CSV rows, JSON summary (with the coefficients' provenance and the
//! Gaussian-mixture phases) and SVG plots, each checked for its structure and numbers.

use mesodem_indentation::IdealBerkovich;
use mesodem_indentation::elastic_scaling::{PorousScheme, pi_m};
use mesodem_indentation::gaussian_mixture::{ComponentCount, GaussianMixtureParams};
use mesodem_indentation::grid_analysis::{
    GridParams, GridSummary, IndentStatus, analyse_folder, write_text,
};
use mesodem_indentation::hardness_scaling::{HardnessCoefficients, HardnessScaling};
use mesodem_indentation::inversion::{InversionParams, invert};
use mesodem_indentation::oliver_pharr::IndenterElasticity;
use mesodem_indentation::plots::{plot_c_alpha, plot_modulus_hardness};
use mesodem_indentation::synthetic::{PopIn, SyntheticCurveParams, curve_to_text, synthetic_curve};
use std::path::{Path, PathBuf};

/// A temporary folder unique to this process and test, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(tag: &str) -> Self {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos());
        let dir = std::env::temp_dir().join(format!(
            "mesodem_indentation_{tag}_{}_{nanos}",
            std::process::id()
        ));
        std::fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

const CSV_HEADER: &str = "name,p_max_N,h_max_m,stiffness_N_per_m,contact_depth_m,\
contact_area_m2,indentation_modulus_Pa,hardness_Pa,youngs_modulus_Pa,fit_window_lower,\
fit_window_upper,fit_points,m,r_squared,u_indentation_modulus_Pa,u_hardness_Pa,\
u_youngs_modulus_Pa,segment_source,cycles,status,reason";

/// Noise-free indents drawn from the microporomechanics model (SCS, ν_s 0.2, m_s 64 GPa,
/// c_s 150 MPa, α 0.3, reconstructed hardness scaling), η_n evenly in [0.70, 0.80]; indents 3
/// and 8 carry a 300 nm pop-in. Returns the true (M, H) per file, in name order.
fn write_grid(dir: &Path, n: usize) -> Vec<(f64, f64)> {
    let sc = HardnessCoefficients::reconstruction(PorousScheme::SelfConsistent);
    let h_s = 150e6 * sc.h_s_over_c_s(0.3);
    let ind = IndenterElasticity::DIAMOND;
    (0..n)
        .map(|k| {
            let eta = 0.70 + 0.10 * k as f64 / (n - 1) as f64;
            let m = 64e9 * pi_m(PorousScheme::SelfConsistent, 0.2, eta);
            let h = h_s * sc.pi_h(0.3, eta);
            let e_r = 1.0 / (1.0 / m + (1.0 - ind.poisson_ratio.powi(2)) / ind.youngs_modulus);
            let p = SyntheticCurveParams {
                reduced_modulus: e_r,
                hardness: h,
                unloading_exponent: 1.3 + 0.03 * k as f64,
                pop_in: (k == 3 || k == 8).then_some(PopIn {
                    load_fraction: 0.5,
                    depth_jump: 300e-9,
                }),
                ..Default::default()
            };
            let (curve, _) = synthetic_curve(&p, &IdealBerkovich).unwrap();
            std::fs::write(
                dir.join(format!("indent_{k:02}.csv")),
                curve_to_text(&curve),
            )
            .unwrap();
            (m, h)
        })
        .collect()
}

#[test]
fn folder_analysis_writes_consistent_csv_json_and_svg() {
    let tmp = TempDir::new("grid_analysis");
    let n = 10;
    let truth = write_grid(&tmp.0, n);
    // An unreadable curve file fails with a reason; other extensions and folders are skipped.
    std::fs::write(tmp.0.join("indent_99.txt"), "not an indentation curve\n").unwrap();
    std::fs::write(tmp.0.join("notes.json"), "{}").unwrap();
    std::fs::create_dir_all(tmp.0.join("results.csv")).unwrap();

    let analysis = analyse_folder(&tmp.0, &IdealBerkovich, &GridParams::default()).unwrap();
    assert_eq!(analysis.rows.len(), n + 1);
    let status: Vec<IndentStatus> = analysis.rows.iter().map(|r| r.status).collect();
    let accepted = n - 2;
    for (k, s) in status.iter().enumerate() {
        let want = match k {
            3 | 8 => IndentStatus::Rejected,
            10 => IndentStatus::Failed,
            _ => IndentStatus::Accepted,
        };
        assert_eq!(*s, want, "row {k} ({})", analysis.rows[k].name);
    }
    assert_eq!(analysis.statistics.accepted, accepted);
    assert_eq!(analysis.statistics.rejected, 3);

    // CSV: the documented header, one row per indent, parseable numbers. Noise-free curves
    // written with 9 decimals in µm and mN are analysed exactly to ~1e-10; the CSV keeps 7
    // significant digits (rounding ≤ 5e-7), so M and H match the truth to 1e-6.
    let csv = analysis.to_csv();
    let out = tmp.0.join("results");
    std::fs::create_dir_all(&out).unwrap();
    write_text(&out.join("indents.csv"), &csv).unwrap();
    let csv = std::fs::read_to_string(out.join("indents.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some(CSV_HEADER));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.splitn(21, ',').collect()).collect();
    assert_eq!(rows.len(), n + 1);
    for (k, f) in rows.iter().enumerate() {
        assert_eq!(f.len(), 21, "row {k}: {f:?}");
        assert_eq!(f[0], analysis.rows[k].name);
        assert_eq!(f[19], format!("{:?}", analysis.rows[k].status));
        let reason = f[20].trim_matches('"');
        let nums: Vec<Option<f64>> = f[1..8]
            .iter()
            .map(|s| (!s.is_empty()).then(|| s.parse::<f64>().unwrap()))
            .collect();
        match analysis.rows[k].status {
            IndentStatus::Failed => {
                assert!(nums.iter().all(Option::is_none), "row {k}: {f:?}");
                assert!(!reason.is_empty());
            }
            s => {
                assert!(nums.iter().all(|x| x.is_some_and(|x| x > 0.0)), "row {k}");
                let (m, h) = truth[k];
                let (m_csv, h_csv) = (nums[5].unwrap_or(0.0), nums[6].unwrap_or(0.0));
                println!(
                    "row {k}: M error {:.1e}, H error {:.1e}",
                    m_csv / m - 1.0,
                    h_csv / h - 1.0
                );
                assert!((m_csv / m - 1.0).abs() < 1e-6, "row {k}: M {m_csv} vs {m}");
                assert!((h_csv / h - 1.0).abs() < 1e-6, "row {k}: H {h_csv} vs {h}");
                // Quality numbers of a noise-free, single-cycle, detected-segment curve: the
                // whole [0.40, 0.98] window of 300 unloading points (~175 of them), R² = 1.
                assert_eq!((f[17], f[18]), ("detected", "1"), "row {k}");
                let points: usize = f[11].parse().unwrap();
                assert!(points > 100, "row {k}: {points} points");
                let lower: f64 = f[9].parse().unwrap();
                let upper: f64 = f[10].parse().unwrap();
                assert!((0.40..0.41).contains(&lower) && (0.97..=0.98).contains(&upper));
                assert!(
                    f[13].parse::<f64>().unwrap() > 1.0 - 1e-9,
                    "row {k}: R² {}",
                    f[13]
                );
                if s == IndentStatus::Rejected {
                    assert!(reason.contains("depth jump"), "row {k}: {reason}");
                } else {
                    assert!(reason.is_empty(), "row {k}: {reason}");
                }
            }
        }
    }

    // JSON summary: parses, names the coefficients' provenance, carries the phases.
    let scaling = HardnessCoefficients::reconstruction(PorousScheme::SelfConsistent);
    let inv = invert(
        &analysis.accepted_values(),
        &scaling,
        &InversionParams::default(),
    )
    .unwrap();
    let phases = analysis
        .deconvolve_phases(&GaussianMixtureParams {
            components: ComponentCount::Fixed(1),
            ..Default::default()
        })
        .unwrap();
    let admissible = inv.admissible.len();
    println!(
        "{admissible} admissible; best alpha {:.3}, c_s {:.1} MPa",
        inv.best.alpha,
        inv.best.cohesion / 1e6
    );
    let summary = GridSummary::new(&analysis, Some(inv.clone())).with_phases(phases);
    write_text(&out.join("summary.json"), &summary.to_json().unwrap()).unwrap();
    let text = std::fs::read_to_string(out.join("summary.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    let source = json["coefficients_source"].as_str().unwrap_or("");
    assert!(source.contains("UNCONFIRMED"), "{source}");
    assert_eq!(
        json["inversion"]["coefficients_source"].as_str(),
        Some(source)
    );
    assert_eq!(
        json["statistics"]["accepted"].as_u64(),
        Some(accepted as u64)
    );
    assert_eq!(json["statistics"]["rejected"].as_u64(), Some(3));
    let frac = json["discarded_fraction"].as_f64().unwrap_or(f64::NAN);
    assert!((frac - 3.0 / 11.0).abs() < 1e-15);
    let phase = &json["phases"]["phases"][0];
    assert_eq!(phase["weight"].as_f64(), Some(1.0));
    let mean_m = analysis
        .statistics
        .indentation_modulus
        .map_or(0.0, |s| s.mean);
    let got = phase["modulus_mean"].as_f64().unwrap_or(0.0);
    assert!((got / mean_m - 1.0).abs() < 1e-12, "{got} vs {mean_m}");
    // Round trip.
    let back: GridSummary = serde_json::from_str(&text).unwrap();
    assert_eq!(back.coefficients_source, summary.coefficients_source);
    assert_eq!(back.phases.map(|p| p.phases.len()), Some(1));
    // Per-indent rows with their fit quality, exactly as analysed (float round trip).
    assert_eq!(back.indents, analysis.rows);
    assert!(json["indents"][0]["fit"]["r_squared"].as_f64().is_some());

    // SVG: well-formed text, one filled circle per accepted indent in the M–H plot, one per
    // admissible member in the c–α plot.
    let mh = out.join("modulus_hardness.svg");
    let ca = out.join("c_alpha.svg");
    plot_modulus_hardness(&analysis, &mh).unwrap();
    plot_c_alpha(&inv, &ca).unwrap();
    for (path, circles) in [(&mh, accepted), (&ca, admissible)] {
        let svg = std::fs::read_to_string(path).unwrap();
        let head = svg.trim_start();
        assert!(
            head.starts_with("<svg") || head.starts_with("<?xml"),
            "{path:?}"
        );
        assert!(svg.trim_end().ends_with("</svg>"), "{path:?}");
        assert_eq!(svg.matches("<circle").count(), circles, "{path:?}");
    }
}

#[test]
fn outputs_are_written_atomically() {
    let tmp = TempDir::new("atomic");
    let names = |dir: &Path| {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    let path = tmp.0.join("summary.json");
    write_text(&path, "{\"old\": true}").unwrap();
    write_text(&path, "{\"new\": true}").unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "{\"new\": true}");
    // a target that cannot be replaced (a non-empty folder): typed error, no temporary left
    let blocked = tmp.0.join("blocked.csv");
    std::fs::create_dir_all(blocked.join("inside")).unwrap();
    assert!(matches!(
        write_text(&blocked, "x"),
        Err(mesodem_indentation::IndentationError::Io { .. })
    ));
    assert_eq!(names(&tmp.0), ["blocked.csv", "summary.json"]);
    // the synthetic grid writer goes through the same path: 100 files and nothing else
    let grid = tmp.0.join("grid");
    assert_eq!(
        mesodem_indentation::synthetic::write_synthetic_grid(&grid, 1).unwrap(),
        100
    );
    let files = names(&grid);
    assert_eq!(files.len(), 100);
    assert!(
        files
            .iter()
            .all(|f| f.starts_with("indent_") && f.ends_with(".csv"))
    );
}
