//! Grid analysis: a folder (or list) of curves → one row per indent (Oliver–Pharr + quality
//! control), grid statistics, and the CSV/JSON outputs.

use crate::area_function::AreaFunction;
use crate::curve::IndentationCurve;
use crate::error::{Error, Result};
use crate::gaussian_mixture::{GaussianMixtureFit, GaussianMixtureParams, fit_gaussian_mixture};
use crate::grid_statistics::GridStatistics;
use crate::inversion::{IndentValue, InversionResult};
use crate::oliver_pharr::{OliverPharrParams, oliver_pharr};
use crate::quality::{QualityParams, check_curve};
use crate::reader::{ReaderParams, read_curve_bytes};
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
}

/// All rows and the statistics of the accepted ones.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridReport {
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
            if row.status == IndentStatus::Failed {
                row.status = IndentStatus::Accepted;
            }
        }
        Err(e) => {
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
    let io = |e: std::io::Error| Error::Io {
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
) -> Result<GridReport> {
    let mut rows = Vec::new();
    for f in curve_files(dir)? {
        let name = f
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        let curve = std::fs::read(&f)
            .map_err(|e| Error::Io {
                path: f.display().to_string(),
                message: e.to_string(),
            })
            .and_then(|b| read_curve_bytes(&b, &params.reader));
        rows.push(analyse_curve(&name, curve, area, params));
    }
    Ok(GridReport::from_rows(rows))
}

impl GridReport {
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

    /// The table as CSV (SI units): name, P_max, h_max, S, h_c, A_c, M, H, status, reason.
    pub fn to_csv(&self) -> String {
        let mut s = String::from(
            "name,p_max_N,h_max_m,stiffness_N_per_m,contact_depth_m,contact_area_m2,indentation_modulus_Pa,hardness_Pa,status,reason\n",
        );
        let f = |v: Option<f64>| v.map_or_else(String::new, |x| format!("{x:.6e}"));
        for r in &self.rows {
            s.push_str(&format!(
                "{},{},{},{},{},{},{},{},{:?},\"{}\"\n",
                r.name.replace(',', "_"),
                f(r.p_max),
                f(r.h_max),
                f(r.stiffness),
                f(r.contact_depth),
                f(r.contact_area),
                f(r.indentation_modulus),
                f(r.hardness),
                r.status,
                r.reason.clone().unwrap_or_default().replace('"', "'")
            ));
        }
        s
    }
}

/// The JSON summary: grid statistics, the inversion (if run) and its labelled provenance, and
/// the Gaussian-mixture phases (if run; `null` otherwise).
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
}

impl GridSummary {
    /// From a report and an optional inversion.
    pub fn new(report: &GridReport, inversion: Option<InversionResult>) -> Self {
        Self {
            statistics: report.statistics,
            discarded_fraction: report.statistics.discarded_fraction(),
            coefficients_source: inversion.as_ref().map(|i| i.coefficients_source.clone()),
            inversion,
            phases: None,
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
        serde_json::to_string_pretty(self).map_err(|e| Error::Output {
            message: e.to_string(),
        })
    }
}

/// Writes `text` to `path` atomically (a temporary file in the same folder, synced, then
/// renamed over `path`: an interrupted write never leaves a truncated file, a failed one
/// leaves the old file and no temporary), mapping I/O errors.
pub fn write_text(path: &Path, text: &str) -> Result<()> {
    mesodem_core::write_atomic(path, text.as_bytes()).map_err(|e| Error::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}
