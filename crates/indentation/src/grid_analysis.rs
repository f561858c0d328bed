//! Grid analysis: a folder (or list) of curves → one row per indent (Oliver–Pharr + quality
//! control), grid statistics, and the CSV/JSON outputs.

use crate::area_function::AreaFunction;
use crate::curve::IndentationCurve;
use crate::error::{IndentationError, Result};
use crate::gaussian_mixture::{
    ComponentCount, GaussianMixtureFit, GaussianMixtureParams, fit_gaussian_mixture,
    free_parameters,
};
use crate::grid_statistics::GridStatistics;
use crate::inversion::{IndentValue, InversionResult};
use crate::oliver_pharr::{OliverPharrParams, OliverPharrResult, Uncertainty, oliver_pharr};
use crate::quality::{QualityParams, check_curve};
use crate::reader::{ReaderParams, read_curve_bytes};
use crate::segment::SegmentSource;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Settings of a grid analysis.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GridParams {
    /// Reader settings.
    pub reader: ReaderParams,
    /// Oliver–Pharr settings.
    pub oliver_pharr: OliverPharrParams,
    /// Quality-control settings.
    pub quality: QualityParams,
}

/// Outcome of one indent.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum IndentStatus {
    /// Analysed and kept.
    Accepted,
    /// Excluded by quality control (a jump).
    Rejected,
    /// The file could not be read or the curve not analysed.
    Failed,
}

/// One row of the grid table (SI units).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IndentRow {
    /// File name (or label).
    pub name: String,
    /// Outcome.
    pub status: IndentStatus,
    /// Why it was rejected or failed.
    pub reason: Option<String>,
    /// P_max (N).
    pub p_max: Option<f64>,
    /// h_max (m).
    pub h_max: Option<f64>,
    /// S (N/m).
    pub stiffness: Option<f64>,
    /// h_c (m).
    pub contact_depth: Option<f64>,
    /// A_c (m²).
    pub contact_area: Option<f64>,
    /// M (Pa).
    pub indentation_modulus: Option<f64>,
    /// H (Pa).
    pub hardness: Option<f64>,
    /// E = (1 − ν²) M (Pa), when a sample Poisson ratio is set.
    #[serde(default)]
    pub youngs_modulus: Option<f64>,
    /// Quality numbers of the unloading fit and the segments; `None` when not analysed.
    #[serde(default)]
    pub fit: Option<FitQuality>,
}

/// Per-indent quality numbers, reported beside M and H (the grid statistics weight nothing by
/// them).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FitQuality {
    /// Lowest and highest load of the fitted points, as fractions of P_max.
    pub window: (f64, f64),
    /// Number of points fitted.
    pub points: usize,
    /// Unloading exponent m.
    pub m: f64,
    /// Coefficient of determination of the unloading fit.
    pub r_squared: f64,
    /// Standard uncertainties of S, M, H, E from the fit's covariance.
    pub uncertainty: Uncertainty,
    /// Where the segments came from.
    pub segment_source: SegmentSource,
    /// Load–unload cycles in the curve (the last unloading from the peak was analysed).
    pub cycles: usize,
}

impl FitQuality {
    /// The quality numbers of an Oliver–Pharr result.
    pub fn of(r: &OliverPharrResult) -> Self {
        Self {
            window: r.fit_window_used,
            points: r.fit.points,
            m: r.fit.m,
            r_squared: r.fit.r_squared,
            uncertainty: r.uncertainty,
            segment_source: r.segment_source,
            cycles: r.cycles,
        }
    }
}

/// All rows and the statistics of the accepted ones.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridAnalysis {
    /// One row per indent, in name order.
    pub rows: Vec<IndentRow>,
    /// Mean ± std of M and H over accepted indents.
    pub statistics: GridStatistics,
}

/// Analyses one curve into a row.
pub fn analyse_curve<A: AreaFunction + ?Sized>(
    name: &str,
    curve: Result<IndentationCurve>,
    area: &A,
    params: &GridParams,
) -> IndentRow {
    let mut row = IndentRow {
        name: name.to_string(),
        status: IndentStatus::Failed,
        reason: None,
        p_max: None,
        h_max: None,
        stiffness: None,
        contact_depth: None,
        contact_area: None,
        indentation_modulus: None,
        hardness: None,
        youngs_modulus: None,
        fit: None,
    };
    let curve = match curve {
        Ok(c) => c,
        Err(e) => {
            row.reason = Some(e.to_string());
            return row;
        }
    };
    match check_curve(&curve, &params.quality) {
        Err(e) => {
            row.reason = Some(e.to_string());
            return row;
        }
        Ok(j) if !j.is_empty() => {
            row.status = IndentStatus::Rejected;
            row.reason = Some(j.iter().map(|j| j.reason()).collect::<Vec<_>>().join("; "));
        }
        Ok(_) => {}
    }
    match oliver_pharr(&curve, area, &params.oliver_pharr) {
        Ok(r) => {
            row.p_max = Some(r.p_max);
            row.h_max = Some(r.h_max);
            row.stiffness = Some(r.stiffness);
            row.contact_depth = Some(r.contact_depth);
            row.contact_area = Some(r.contact_area);
            row.indentation_modulus = Some(r.indentation_modulus);
            row.hardness = Some(r.hardness);
            row.youngs_modulus = r.youngs_modulus;
            row.fit = Some(FitQuality::of(&r));
            if row.status == IndentStatus::Failed {
                row.status = IndentStatus::Accepted;
            }
        }
        Err(e) => {
            let e = e.in_file(name);
            row.status = IndentStatus::Failed;
            row.reason = Some(match row.reason {
                Some(r) => format!("{r}; {e}"),
                None => e.to_string(),
            });
        }
    }
    row
}

/// Files of a folder with extension txt, csv, tsv or dat, sorted by name.
pub fn curve_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let io = |e: std::io::Error| IndentationError::Io {
        path: dir.display().to_string(),
        message: e.to_string(),
    };
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io)? {
        let p = entry.map_err(io)?.path();
        let ok = p.extension().and_then(|e| e.to_str()).is_some_and(|e| {
            ["txt", "csv", "tsv", "dat"]
                .iter()
                .any(|x| x.eq_ignore_ascii_case(e))
        });
        if p.is_file() && ok {
            files.push(p);
        }
    }
    files.sort();
    Ok(files)
}

/// Reads and analyses every curve file of `dir` (unreadable files become failed rows).
pub fn analyse_folder<A: AreaFunction + ?Sized>(
    dir: &Path,
    area: &A,
    params: &GridParams,
) -> Result<GridAnalysis> {
    let mut rows = Vec::new();
    for f in curve_files(dir)? {
        let name = f
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        let curve = std::fs::read(&f)
            .map_err(|e| IndentationError::Io {
                path: f.display().to_string(),
                message: e.to_string(),
            })
            .and_then(|b| read_curve_bytes(&b, &params.reader));
        rows.push(analyse_curve(&name, curve, area, params));
    }
    Ok(GridAnalysis::from_rows(rows))
}

impl GridAnalysis {
    /// Builds the statistics from rows.
    pub fn from_rows(rows: Vec<IndentRow>) -> Self {
        let acc: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r.status == IndentStatus::Accepted)
            .filter_map(|r| Some((r.indentation_modulus?, r.hardness?)))
            .collect();
        let rejected = rows.len() - acc.len();
        Self {
            statistics: GridStatistics::new(&acc, rejected),
            rows,
        }
    }

    /// (M, H) of the accepted indents, for [`crate::inversion::invert`].
    pub fn accepted_values(&self) -> Vec<IndentValue> {
        self.rows
            .iter()
            .filter(|r| r.status == IndentStatus::Accepted)
            .filter_map(|r| {
                Some(IndentValue {
                    modulus: r.indentation_modulus?,
                    hardness: r.hardness?,
                })
            })
            .collect()
    }

    /// Gaussian-mixture deconvolution of the accepted (M, H) cloud into phases
    /// ([`crate::gaussian_mixture`]).
    pub fn deconvolve_phases(&self, params: &GaussianMixtureParams) -> Result<GaussianMixtureFit> {
        fit_gaussian_mixture(&self.accepted_values(), params)
    }

    /// A few lines for a terminal: counts, grid mean ± standard deviation of M and H (GPa),
    /// the median standard uncertainty of M and H from the fits, and one line per rejected or
    /// failed indent with its reason.
    pub fn text_summary(&self) -> String {
        let s = self.statistics;
        let mut t = format!(
            "{} accepted, {} rejected ({:.1} % discarded)\n",
            s.accepted,
            s.rejected,
            100.0 * s.discarded_fraction()
        );
        if let (Some(m), Some(h)) = (s.indentation_modulus, s.hardness) {
            let median_u = |f: fn(&Uncertainty) -> Option<f64>| {
                let mut u: Vec<f64> = self
                    .rows
                    .iter()
                    .filter(|r| r.status == IndentStatus::Accepted)
                    .filter_map(|r| r.fit.as_ref().and_then(|q| f(&q.uncertainty)))
                    .collect();
                u.sort_unstable_by(f64::total_cmp);
                u.get(u.len() / 2).copied().unwrap_or(f64::NAN)
            };
            t.push_str(&format!(
                "M = {:.2} ± {:.3} GPa, H = {:.3} ± {:.3} GPa (grid mean ± std; median fit \
                 uncertainty u(M) {:.2e} Pa, u(H) {:.2e} Pa)\n",
                m.mean / 1e9,
                m.std / 1e9,
                h.mean / 1e9,
                h.std / 1e9,
                median_u(|u| u.indentation_modulus),
                median_u(|u| u.hardness)
            ));
        }
        for r in self.rows.iter().filter(|r| r.reason.is_some()) {
            let reason = r.reason.as_deref().unwrap_or("");
            t.push_str(&format!("  {}: {:?} ({reason})\n", r.name, r.status));
        }
        t
    }

    /// Phases by least BIC (Schwarz 1978) over k = 1..=`k_max`, limited to the k that have more
    /// accepted indents than free parameters ([`crate::gaussian_mixture::free_parameters`]); `None`
    /// when not even one phase can be fitted.
    pub fn phases_by_bic(&self, k_max: usize) -> Result<Option<GaussianMixtureFit>> {
        let n = self.accepted_values().len();
        let Some(max) = (1..=k_max).rev().find(|&k| n > free_parameters(k)) else {
            return Ok(None);
        };
        self.deconvolve_phases(&GaussianMixtureParams {
            components: ComponentCount::ByBic { max },
            ..Default::default()
        })
        .map(Some)
    }

    /// The table as CSV (SI units): name, P_max, h_max, S, h_c, A_c, M, H, E; the fit quality
    /// (window lower and upper load fraction, points, m, R²), the standard uncertainties u(M),
    /// u(H), u(E), the segment source (`labels`/`detected`) and the cycle count; status,
    /// reason. Empty fields where a value does not exist.
    pub fn to_csv(&self) -> String {
        let mut s = String::from(CSV_HEADER);
        s.push('\n');
        let f = |v: Option<f64>| v.map_or_else(String::new, |x| format!("{x:.6e}"));
        for r in &self.rows {
            let q = r.fit.as_ref();
            let u = q.map(|q| q.uncertainty).unwrap_or_default();
            let fields = [
                r.name.replace(',', "_"),
                f(r.p_max),
                f(r.h_max),
                f(r.stiffness),
                f(r.contact_depth),
                f(r.contact_area),
                f(r.indentation_modulus),
                f(r.hardness),
                f(r.youngs_modulus),
                q.map_or_else(String::new, |q| format!("{:.4}", q.window.0)),
                q.map_or_else(String::new, |q| format!("{:.4}", q.window.1)),
                q.map_or_else(String::new, |q| q.points.to_string()),
                q.map_or_else(String::new, |q| format!("{:.5}", q.m)),
                q.map_or_else(String::new, |q| format!("{:.8}", q.r_squared)),
                f(u.indentation_modulus),
                f(u.hardness),
                f(u.youngs_modulus),
                q.map_or_else(String::new, |q| q.segment_source.name().to_string()),
                q.map_or_else(String::new, |q| q.cycles.to_string()),
                format!("{:?}", r.status),
                format!(
                    "\"{}\"",
                    r.reason.clone().unwrap_or_default().replace('"', "'")
                ),
            ];
            s.push_str(&fields.join(","));
            s.push('\n');
        }
        s
    }
}

/// The header of [`GridAnalysis::to_csv`].
pub const CSV_HEADER: &str = "name,p_max_N,h_max_m,stiffness_N_per_m,contact_depth_m,\
contact_area_m2,indentation_modulus_Pa,hardness_Pa,youngs_modulus_Pa,fit_window_lower,\
fit_window_upper,fit_points,m,r_squared,u_indentation_modulus_Pa,u_hardness_Pa,\
u_youngs_modulus_Pa,segment_source,cycles,status,reason";

/// The JSON summary: grid statistics, the inversion (if run) and its labelled provenance, the
/// Gaussian-mixture phases (if run; `null` otherwise) and every indent's row (`indents`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridSummary {
    /// Statistics of the accepted indents.
    pub statistics: GridStatistics,
    /// Fraction of indents discarded.
    pub discarded_fraction: f64,
    /// Provenance of the hardness-scaling coefficients (copied from the inversion).
    pub coefficients_source: Option<String>,
    /// The inversion result.
    pub inversion: Option<InversionResult>,
    /// The Gaussian-mixture deconvolution of the accepted (M, H) cloud.
    #[serde(default)]
    pub phases: Option<GaussianMixtureFit>,
    /// Every indent's row, with its fit quality and uncertainties (the same as the CSV).
    #[serde(default)]
    pub indents: Vec<IndentRow>,
}

impl GridSummary {
    /// From an analysis and an optional inversion.
    pub fn new(analysis: &GridAnalysis, inversion: Option<InversionResult>) -> Self {
        Self {
            statistics: analysis.statistics,
            discarded_fraction: analysis.statistics.discarded_fraction(),
            coefficients_source: inversion.as_ref().map(|i| i.coefficients_source.clone()),
            inversion,
            phases: None,
            indents: analysis.rows.clone(),
        }
    }

    /// Adds the Gaussian-mixture phases.
    #[must_use]
    pub fn with_phases(mut self, phases: GaussianMixtureFit) -> Self {
        self.phases = Some(phases);
        self
    }

    /// Pretty JSON.
    pub fn to_json(&self) -> Result<String> {
        serde_json::to_string_pretty(self).map_err(|e| IndentationError::Output {
            message: e.to_string(),
        })
    }
}

/// Writes `text` to `path` atomically (a temporary file in the same folder, synced, then
/// renamed over `path`: an interrupted write never leaves a truncated file, a failed one
/// leaves the old file and no temporary), mapping I/O errors.
pub fn write_text(path: &Path, text: &str) -> Result<()> {
    mesodem_core::write_atomic(path, text.as_bytes()).map_err(|e| IndentationError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}
