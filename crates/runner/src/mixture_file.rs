//! Mixture presets from files: a preset's JSON or TOML text, parsed and validated
//! (`paper --mixture FILE`, a run description's `mixture = "path"`).

use std::path::Path;

use mesodem_calibration::MixturePreset;

use crate::error::{Result, RunnerError, read_input};

/// Parses and validates a preset from JSON or TOML text (`json` selects the format);
/// `origin` names where the text came from in the error.
pub fn parse_mixture(text: &str, json: bool, origin: &str) -> Result<MixturePreset> {
    let p: MixturePreset = if json {
        serde_json::from_str(text).map_err(|e| RunnerError::input(origin, e))?
    } else {
        toml::from_str(text).map_err(|e| RunnerError::input(origin, e))?
    };
    p.validate()?;
    Ok(p)
}

/// Reads a `.json` or `.toml` preset file.
pub fn read_mixture(path: &Path) -> Result<MixturePreset> {
    let text = read_input(path)?;
    let json = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    parse_mixture(&text, json, &path.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesodem_calibration::CalibrationError;

    #[test]
    fn presets_round_trip_through_json_and_toml_and_refuse_bad_values() {
        let p = MixturePreset::m20l30();
        let j = serde_json::to_string(&p).unwrap();
        assert_eq!(parse_mixture(&j, true, "j").unwrap(), p);
        let t = toml::to_string(&p).unwrap();
        assert_eq!(parse_mixture(&t, false, "t").unwrap(), p);
        let mut bad = p.clone();
        bad.targets.flexural_strength = 200e6;
        let j = serde_json::to_string(&bad).unwrap();
        assert!(matches!(
            parse_mixture(&j, true, "j"),
            Err(RunnerError::Calibration(
                CalibrationError::InconsistentTargets { .. }
            ))
        ));
        assert!(matches!(
            parse_mixture("name = 3", false, "t"),
            Err(RunnerError::Input { .. })
        ));
    }
}
