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

    /// The paper's calibrated strengths are one `Strengths` value flattened into `paper`: a
    /// preset file keeps the keys `tensile_strength`, `cohesion`, `friction_angle` there, in
    /// that order, and an unknown or missing key in `paper` is still refused.
    #[test]
    fn paper_strengths_keep_their_file_keys() {
        let file = include_str!("../../../.ci/m20l30.json");
        let p = parse_mixture(file, true, "m20l30.json").unwrap();
        assert_eq!(p, MixturePreset::m20l30());
        let j = serde_json::to_string(&p).unwrap();
        assert!(j.contains(
            "\"paper\":{\"tensile_strength\":15000000.0,\"cohesion\":180000000.0,\
             \"friction_angle\":0.1980948701013564,\"cohesion_range\":"
        ));
        let t = toml::to_string(&p).unwrap();
        assert!(t.contains("[paper]\ntensile_strength = 15000000.0\ncohesion = 180000000.0\n"));
        assert_eq!(parse_mixture(&t, false, "t").unwrap(), p);
        let unknown = file.replace("\"tensile_prediction\":", "\"tensile_predicted\":");
        assert!(matches!(
            parse_mixture(&unknown, true, "j"),
            Err(RunnerError::Input { .. })
        ));
        let missing = t.replace("cohesion = 180000000.0\n", "");
        assert!(matches!(
            parse_mixture(&missing, false, "t"),
            Err(RunnerError::Input { .. })
        ));
    }
}
