//! The hardness scaling H = c_s·(h_s/c_s)(α)·Π_H(α, η) of a porous Drucker–Prager solid under
//! the Berkovich-equivalent cone (70.32°), by limit analysis, and its polynomial fit in the
//! form of `mesodem-indentation`'s `HardnessCoefficients` (paper Eqs. 13–14):
//!
//! `cargo run --release -p mesodem-yield-design --example hardness_table -- [scs|mt] [OUT_DIR] [POINTS_CSV [ALPHAS]]`
//!
//! writes `OUT_DIR/hardness_limit_analysis_<scheme>.toml` (the coefficient table) and
//! `OUT_DIR/hardness_limit_analysis_<scheme>_points.csv` (every computed bracket, with the
//! triangles and domain radius of its mesh), and prints the fit errors and the run time.
//! With `POINTS_CSV` the brackets of an earlier run are refitted without solving; with
//! `ALPHAS` too (comma-separated, e.g. `0.65,0.7,0.75`) those rows are solved on the
//! extension mesh (finer, larger domain: friction widens the collapse mechanism) and
//! appended before the fit.

use mesodem_yield_design::{
    IndentationProblem, Indenter, MeshParams, Morphology, PorousDruckerPrager, Symmetry,
};
use std::fmt::Write as _;

/// Degree of the Π_1 polynomial in φ = 1 − η, and the α and φ sizes of the Π_2 matrix.
const N1: usize = 4;
const N2A: usize = 3;
const N2E: usize = 4;
const ALPHAS: [f64; 7] = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6];
const ETAS: [f64; 6] = [0.55, 0.6, 0.7, 0.8, 0.9, 1.0];

/// The table mesh: 12 × 16 cells across and outside the contact, 16 over the depth, domain
/// 8a × 6a, grading 20 (1792 triangles).
fn table_mesh() -> MeshParams {
    MeshParams {
        n_contact: 12,
        n_outside: 16,
        n_depth: 16,
        extent: 8.0,
        depth: 6.0,
        grading: 20.0,
    }
}

/// The extension mesh for α > 0.6: 20 × 30 cells across and outside the contact, 30 over the
/// depth, domain 12a × 9a, grading 20 (6000 triangles). At α = 0.7, η = 1 the table mesh
/// gives a 9.9 % gap (87.6–96.7), this one 6.1 % (90.0–95.7;
/// `docs/indentation.md §"The coefficient table"`).
fn extension_mesh() -> MeshParams {
    MeshParams {
        n_contact: 20,
        n_outside: 30,
        n_depth: 30,
        extent: 12.0,
        depth: 9.0,
        grading: 20.0,
    }
}

fn mesh_triangles(m: MeshParams) -> usize {
    4 * (m.n_contact + m.n_outside) * m.n_depth
}

/// Both bounds of one (α, η) point on `mesh`, printed, as a CSV row and a fit row.
fn solve_point(
    morph: Morphology,
    alpha: f64,
    eta: f64,
    mesh: MeshParams,
    csv: &mut String,
) -> Result<(f64, f64, f64, f64), Box<dyn std::error::Error>> {
    let cr = PorousDruckerPrager::new(1.0, alpha, eta, morph)?;
    let b = IndentationProblem {
        symmetry: Symmetry::Axisymmetric,
        indenter: Indenter::berkovich_equivalent(),
        criterion: &cr,
        mesh,
    }
    .bracket()?;
    let secs = b.lower.seconds + b.upper.seconds;
    writeln!(
        csv,
        "{alpha},{eta},{:.6},{:.6},{:.5},{secs:.2},{},{}",
        b.lower.hardness,
        b.upper.hardness,
        b.gap(),
        b.lower.triangles,
        mesh.extent
    )?;
    println!(
        "alpha {alpha:.2} eta {eta:.2}: {:.4} <= H/c_s <= {:.4} (gap {:.2} %, {secs:.1} s, {} triangles)",
        b.lower.hardness,
        b.upper.hardness,
        100.0 * b.gap(),
        b.lower.triangles
    );
    Ok((alpha, eta, b.lower.hardness, b.upper.hardness))
}

/// Least squares min ‖Xβ − y‖ by Householder QR (columns of X as rows of `cols`).
fn least_squares(cols: &[Vec<f64>], y: &[f64]) -> Vec<f64> {
    let (m, n) = (y.len(), cols.len());
    let mut a: Vec<Vec<f64>> = cols.to_vec();
    let mut b = y.to_vec();
    for k in 0..n {
        let norm = (k..m).map(|i| a[k][i] * a[k][i]).sum::<f64>().sqrt();
        let alpha = if a[k][k] > 0.0 { -norm } else { norm };
        let mut v: Vec<f64> = (0..m).map(|i| if i < k { 0.0 } else { a[k][i] }).collect();
        v[k] -= alpha;
        let vv: f64 = v.iter().map(|x| x * x).sum();
        if vv == 0.0 {
            continue;
        }
        for col in a.iter_mut().skip(k) {
            let d: f64 = (k..m).map(|i| v[i] * col[i]).sum::<f64>() * 2.0 / vv;
            for i in k..m {
                col[i] -= d * v[i];
            }
        }
        let d: f64 = (k..m).map(|i| v[i] * b[i]).sum::<f64>() * 2.0 / vv;
        for i in k..m {
            b[i] -= d * v[i];
        }
    }
    let mut x = vec![0.0; n];
    for k in (0..n).rev() {
        let s: f64 = (k + 1..n).map(|j| a[j][k] * x[j]).sum();
        x[k] = (b[k] - s) / a[k][k];
    }
    x
}

/// Least squares on relative residuals: rows divided by `scale`.
fn weighted(cols: &[Vec<f64>], y: &[f64], scale: &[f64]) -> Vec<f64> {
    let c: Vec<Vec<f64>> = cols
        .iter()
        .map(|col| col.iter().zip(scale).map(|(a, s)| a / s).collect())
        .collect();
    let yy: Vec<f64> = y.iter().zip(scale).map(|(a, s)| a / s).collect();
    least_squares(&c, &yy)
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let morph = match args.first().map(String::as_str) {
        None | Some("scs") => Morphology::SelfConsistent,
        Some("mt") => Morphology::MoriTanaka,
        Some(o) => return Err(format!("unknown scheme {o} (scs|mt)").into()),
    };
    let tag = if morph == Morphology::SelfConsistent {
        "scs"
    } else {
        "mt"
    };
    let out = std::path::PathBuf::from(args.get(1).map_or("target/hardness_table", |s| s.as_str()));
    std::fs::create_dir_all(&out)?;
    let s_of = |eta: f64| match morph {
        Morphology::SelfConsistent => (2.0 * eta - 1.0).max(0.0).sqrt(),
        Morphology::MoriTanaka => eta,
    };
    let t0 = std::time::Instant::now();
    let mesh = table_mesh();
    let mut rows = Vec::new(); // (α, η, lower, upper)
    let mut csv =
        String::from("alpha,eta,lower_H_over_c,upper_H_over_c,gap,seconds,triangles,extent_a\n");
    let mut meshes = std::collections::BTreeSet::new(); // (triangles, extent) of the points
    if let Some(path) = args.get(2) {
        // refit the brackets of an earlier run (rows without mesh columns: the table mesh)
        for line in std::fs::read_to_string(path)?.lines().skip(1) {
            let v: Vec<f64> = line.split(',').map(str::parse).collect::<Result<_, _>>()?;
            rows.push((v[0], v[1], v[2], v[3]));
            let (tri, ext) = if v.len() >= 8 {
                (v[6] as usize, v[7])
            } else {
                (mesh_triangles(mesh), mesh.extent)
            };
            meshes.insert((tri, (ext * 10.0).round() as u64));
            writeln!(
                csv,
                "{},{},{},{},{},{},{tri},{ext}",
                v[0], v[1], v[2], v[3], v[4], v[5]
            )?;
        }
        if let Some(list) = args.get(3) {
            let ext = extension_mesh();
            for alpha in list.split(',').map(str::parse::<f64>) {
                let alpha = alpha?;
                for &eta in &ETAS {
                    rows.push(solve_point(morph, alpha, eta, ext, &mut csv)?);
                }
            }
            meshes.insert((mesh_triangles(ext), (ext.extent * 10.0).round() as u64));
        }
    } else {
        for &alpha in &ALPHAS {
            for &eta in &ETAS {
                rows.push(solve_point(morph, alpha, eta, mesh, &mut csv)?);
            }
        }
        meshes.insert((mesh_triangles(mesh), (mesh.extent * 10.0).round() as u64));
    }
    let alpha_max = rows.iter().map(|r| r.0).fold(0.0, f64::max);
    let seconds = t0.elapsed().as_secs_f64();
    let mid = |r: &(f64, f64, f64, f64)| 0.5 * (r.2 + r.3);
    let max_gap = rows
        .iter()
        .map(|r| 2.0 * (r.3 - r.2) / (r.3 + r.2))
        .fold(0.0, f64::max);

    // h_s/c_s = A(1 + Bα + Cα³ + Dα¹⁰): linear in (A, AB, AC, AD)
    let dense: Vec<&(f64, f64, f64, f64)> =
        rows.iter().filter(|r| (r.1 - 1.0).abs() < 1e-12).collect();
    let hs = |a: f64| {
        dense
            .iter()
            .find(|r| (r.0 - a).abs() < 1e-12)
            .map(|r| mid(r))
            .unwrap_or(f64::NAN)
    };
    let ys: Vec<f64> = dense.iter().map(|r| mid(r)).collect();
    let cols: Vec<Vec<f64>> = [0, 1, 3, 10]
        .iter()
        .map(|&p| dense.iter().map(|r| r.0.powi(p)).collect())
        .collect();
    let c = weighted(&cols, &ys, &ys);
    let (a, b, cc, d) = (c[0], c[1] / c[0], c[2] / c[0], c[3] / c[0]);
    let hs_fit = |x: f64| a * (1.0 + b * x + cc * x.powi(3) + d * x.powi(10));

    // Π_1(η) = S(η)(1 + Σ_{k=1}^{N1} a_k φ^k), φ = 1 − η, from α = 0
    let zero: Vec<&(f64, f64, f64, f64)> = rows
        .iter()
        .filter(|r| r.0.abs() < 1e-12 && r.1 < 1.0)
        .collect();
    let y1: Vec<f64> = zero
        .iter()
        .map(|r| mid(r) / hs(0.0) / s_of(r.1) - 1.0)
        .collect();
    let cols1: Vec<Vec<f64>> = (1..=N1 as i32)
        .map(|k| zero.iter().map(|r| (1.0 - r.1).powi(k)).collect())
        .collect();
    let w1: Vec<f64> = zero.iter().map(|r| 1.0 / s_of(r.1)).collect();
    let a1 = weighted(&cols1, &y1, &w1);
    let pi1 = |eta: f64| {
        let f = 1.0 - eta;
        s_of(eta) * (1.0 + (0..N1).map(|k| a1[k] * f.powi(k as i32 + 1)).sum::<f64>())
    };
    // Π_2(α, η) = S(η) Σ p_ij α^i φ^j from (Π_H − Π_1)/(α φ), α > 0, η < 1
    let fr: Vec<&(f64, f64, f64, f64)> = rows.iter().filter(|r| r.0 > 0.0 && r.1 < 1.0).collect();
    let (ni, nj): (usize, usize) = (N2A, N2E);
    let mut cols2 = Vec::new();
    for i in 0..ni {
        for j in 0..nj {
            cols2.push(
                fr.iter()
                    .map(|r| {
                        r.0 * (1.0 - r.1)
                            * s_of(r.1)
                            * r.0.powi(i as i32)
                            * (1.0 - r.1).powi(j as i32)
                    })
                    .collect::<Vec<f64>>(),
            );
        }
    }
    let y2: Vec<f64> = fr.iter().map(|r| mid(r) / hs(r.0) - pi1(r.1)).collect();
    let w2: Vec<f64> = fr.iter().map(|r| hs(r.0) / mid(r)).collect();
    let w2: Vec<f64> = w2.iter().map(|w| 1.0 / w).collect();
    let p2 = weighted(&cols2, &y2, &w2);
    let pi_h = |al: f64, eta: f64| {
        let f = 1.0 - eta;
        let mut s2 = 0.0;
        for i in 0..ni {
            for j in 0..nj {
                s2 += p2[i * nj + j] * al.powi(i as i32) * f.powi(j as i32);
            }
        }
        pi1(eta) + al * f * s_of(eta) * s2
    };
    // errors of the whole fit H/c_s against the computed midpoints
    let mut max_err: f64 = 0.0;
    let mut rms = 0.0;
    let mut outside = 0;
    let mut worst = (0.0, 0.0);
    for r in &rows {
        let fit = hs_fit(r.0) * pi_h(r.0, r.1);
        let e = (fit / mid(r) - 1.0).abs();
        if e > max_err {
            worst = (r.0, r.1);
        }
        max_err = max_err.max(e);
        rms += e * e;
        if fit < r.2 || fit > r.3 {
            outside += 1;
        }
    }
    rms = (rms / rows.len() as f64).sqrt();
    let hs_err = dense
        .iter()
        .map(|r| (hs_fit(r.0) / mid(r) - 1.0).abs())
        .fold(0.0, f64::max);
    println!(
        "h_s/c_s = {a:.5}(1 + {b:.5} a + {cc:.5} a^3 + {d:.5} a^10) (max error {:.2} %); Pi_1 a_k = 1, {a1:?}",
        100.0 * hs_err
    );
    println!(
        "fit vs computed midpoints: max {:.2} % (alpha {}, eta {}), rms {:.2} %, {outside} of {} fitted values outside their bracket",
        100.0 * max_err,
        worst.0,
        worst.1,
        100.0 * rms,
        rows.len()
    );
    println!(
        "largest bounds gap {:.2} %; whole table {seconds:.0} s",
        100.0 * max_gap
    );

    // the meshes of the points: the table mesh up to α = 0.6, the extension mesh above
    let mesh_text = meshes
        .iter()
        .map(|&(tri, ext)| {
            let ext = ext as f64 / 10.0;
            if tri == mesh_triangles(table_mesh()) {
                format!(
                    "alpha <= 0.6: mesh {tri} triangles (12+16 x 16 cells, {ext}a x 6a, grading 20)"
                )
            } else {
                format!(
                    "alpha > 0.6: mesh {tri} triangles (20+30 x 30 cells, {ext}a x 9a, grading 20)"
                )
            }
        })
        .collect::<Vec<_>>()
        .join("; ");
    let p2rows: Vec<String> = (0..ni)
        .map(|i| {
            let r: Vec<String> = (0..nj).map(|j| format!("{:.6e}", p2[i * nj + j])).collect();
            format!("[{}]", r.join(", "))
        })
        .collect();
    let toml = format!(
        "# Hardness scaling by limit analysis (mesodem-yield-design {ver}); regenerate with\n\
         # cargo run --release -p mesodem-yield-design --example hardness_table -- {tag} crates/indentation/data\n\
         # (alpha <= 0.6), then the same with the points file and {ext_list} appended (alpha > 0.6)\n\
         scheme = \"{scheme}\"\n\
         indenter = \"Berkovich (equivalent cone 70.32 deg)\"\n\
         source = \"computed by mesodem limit analysis (mesodem-yield-design {ver}, Clarabel 0.11): \
         porous Drucker-Prager ({scheme}, sqrt J2 + alpha sigma_m <= c_s), frictionless cone 70.32 deg, \
         axisymmetric, {mesh_text}, bounds gap <= {gap:.1} %, \
         fit to bracket midpoints max {err:.1} % (rms {rms:.1} %), alpha 0-{alpha_max}, eta 0.55-1\"\n\
         confirmed = false\n\
         alpha_max = {alpha_max}\n\
         pi_2 = [{p2}]\n\n\
         [h_s]\na = {a:.6}\nb = {b:.6}\nc = {cc:.6}\nd = {d:.6}\n\n\
         [pi_1]\nform = \"polynomial\"\ncoefficients = [1.0, {a1}]\n",
        ver = env!("CARGO_PKG_VERSION"),
        mesh_text = mesh_text,
        ext_list = args.get(3).map_or("no alpha list", |s| s.as_str()),
        scheme = if tag == "scs" {
            "SelfConsistent"
        } else {
            "MoriTanaka"
        },
        gap = 100.0 * max_gap,
        err = 100.0 * max_err,
        rms = 100.0 * rms,
        p2 = p2rows.join(", "),
        a1 = a1
            .iter()
            .map(|v| format!("{v:.6e}"))
            .collect::<Vec<_>>()
            .join(", "),
    );
    std::fs::write(
        out.join(format!("hardness_limit_analysis_{tag}.toml")),
        toml,
    )?;
    std::fs::write(
        out.join(format!("hardness_limit_analysis_{tag}_points.csv")),
        csv,
    )?;
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
