//! Checks made before the first DEM run, so that a pipeline that cannot finish fails in
//! under a second instead of after its genesis and flexure runs (minutes to hours): the
//! output folder (created, writable, not a file), the thread count, every mixture and the
//! pipeline settings, and stage (a)'s input: every indentation curve of a folder read and
//! parsed (a reader error names the file, line and column). Stage (a) itself (too few
//! indents, an empty family) runs for every mixture before any genesis in
//! [`crate::resumable::run_mixtures_in`].

use std::path::Path;

use mesodem_indentation::grid_analysis::curve_files;
use mesodem_indentation::reader::{ReaderParams, read_curve_bytes};
use mesodem_protocols::ProtocolConfig;

use mesodem_calibration::{
    CalibrationError, IndentationSource, MixturePreset, PipelineConfig, RigConfigs,
};

use crate::error::{Result, RunnerError};

/// Name of the probe file written into (and removed from) the output folder.
pub const PROBE: &str = ".mesodem-write-probe";

/// Creates `dir` if needed and proves it writable: a probe file is written atomically
/// ([`mesodem_core::write_atomic`], so synced) and removed. A path that is a file is refused.
pub fn check_output_folder(dir: &Path) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        return Err(RunnerError::output(
            dir,
            "the output path is a file, not a folder (give a folder name)",
        ));
    }
    std::fs::create_dir_all(dir)
        .map_err(|e| RunnerError::output(dir, format!("cannot create the output folder: {e}")))?;
    let probe = dir.join(PROBE);
    mesodem_core::write_atomic(&probe, b"mesodem write probe\n")
        .map_err(|e| RunnerError::output(dir, format!("the output folder is not writable: {e}")))?;
    std::fs::remove_file(&probe)
        .map_err(|e| RunnerError::output(&probe, format!("cannot remove the write probe: {e}")))
}

/// The thread count: `None` gives the machine's cores; 0 is refused.
pub fn thread_count(requested: Option<usize>) -> Result<usize> {
    match requested {
        Some(0) => Err(RunnerError::Threads { value: 0 }),
        Some(n) => Ok(n),
        None => Ok(std::thread::available_parallelism().map_or(1, usize::from)),
    }
}

/// Reads and parses every curve file of `dir` (the pipeline's reader settings); the first
/// that fails is an [`RunnerError::Input`] naming the file and, for a parse error, the
/// line and column.
pub fn check_indentation_folder(dir: &Path) -> Result<usize> {
    let files = curve_files(dir)?;
    let reader = ReaderParams::default();
    for f in &files {
        let bytes = std::fs::read(f).map_err(|e| RunnerError::input(f.display(), e))?;
        read_curve_bytes(&bytes, &reader).map_err(|e| RunnerError::input(f.display(), e))?;
    }
    Ok(files.len())
}

/// Every check of the module doc, in that order, for a pipeline over `presets` with `config`
/// writing to `out`. Runs no DEM step.
pub fn preflight(presets: &[MixturePreset], config: &PipelineConfig, out: &Path) -> Result<()> {
    check_output_folder(out)?;
    if presets.is_empty() {
        return Err(CalibrationError::MissingInput {
            stage: "pipeline",
            what: "at least one mixture",
        }
        .into());
    }
    config.flexure.validate()?;
    if let Some(p) = &config.protocols {
        check_settings(p)?;
    }
    if let Some(IndentationSource::Folder(dir)) = &config.indentation {
        check_indentation_folder(dir)?;
    }
    for preset in presets {
        preset.validate()?;
        let settings = config.rig(preset);
        check_settings(&settings)?;
    }
    Ok(())
}

fn check_settings(s: &RigConfigs) -> Result<()> {
    mesodem_core::checks::non_negative("support_friction", s.support_friction)?;
    s.flexure.validate()?;
    s.compression.validate()?;
    s.tension.validate()?;
    Ok(())
}
