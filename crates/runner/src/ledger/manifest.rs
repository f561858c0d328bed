//! The ledger's `manifest.json`: the inputs of a pipeline, in the order a resume checks
//! them, and the first field that changed when they differ (module doc of `ledger`).

use std::path::Path;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::{LEDGER_FORMAT, LedgerError, corrupt};
use crate::error::{Result, RunnerError};
use mesodem_calibration::MixturePreset;
use mesodem_calibration::PipelineConfig;

/// One named part of the inputs a resume must match.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InputPart {
    /// Name of the part.
    pub what: String,
    /// Its value.
    pub value: Value,
}

/// The ledger's `manifest.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// [`LEDGER_FORMAT`] of the writer.
    pub format: u32,
    /// Crate version of the writer.
    pub version: String,
    /// The inputs, in the order they are checked.
    pub inputs: Vec<InputPart>,
}

fn json<T: Serialize>(v: &T) -> Value {
    serde_json::to_value(v).unwrap_or(Value::Null)
}

impl Manifest {
    /// The manifest of a pipeline over `presets` with `config`.
    #[must_use]
    pub fn of(presets: &[MixturePreset], config: &PipelineConfig) -> Self {
        let laws: Vec<Value> = presets
            .iter()
            .map(|p| {
                let settings = config.rig(p);
                serde_json::json!({
                    "mixture": p.name,
                    "dem": json(&p.dem),
                    "support_friction": settings.support_friction,
                    "platen_friction": settings.platen_friction,
                    "joint_friction": settings.joint_friction,
                })
            })
            .collect();
        let part = |what: &str, value: Value| InputPart {
            what: what.to_string(),
            value,
        };
        Self {
            format: LEDGER_FORMAT,
            version: env!("CARGO_PKG_VERSION").to_string(),
            inputs: vec![
                part("contact laws", Value::Array(laws)),
                part("mixtures", json(&presets)),
                part("scale", json(&config.scale)),
                part(
                    "seeds",
                    serde_json::json!({ "seed": config.seed, "indentation": json(&config.indentation) }),
                ),
                part("pipeline settings", json(config)),
            ],
        }
    }
}

/// The first difference between two JSON values: (path, was, now).
fn first_difference(path: &str, a: &Value, b: &Value) -> Option<(String, String, String)> {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for (k, va) in x {
                let p = format!("{path}.{k}");
                match y.get(k) {
                    Some(vb) => {
                        if let Some(d) = first_difference(&p, va, vb) {
                            return Some(d);
                        }
                    }
                    None => return Some((p, va.to_string(), "absent".into())),
                }
            }
            y.iter()
                .find(|(k, _)| !x.contains_key(*k))
                .map(|(k, vb)| (format!("{path}.{k}"), "absent".into(), vb.to_string()))
        }
        (Value::Array(x), Value::Array(y)) => {
            for (k, (va, vb)) in x.iter().zip(y).enumerate() {
                if let Some(d) = first_difference(&format!("{path}[{k}]"), va, vb) {
                    return Some(d);
                }
            }
            (x.len() != y.len()).then(|| {
                (
                    format!("{path} (length)"),
                    x.len().to_string(),
                    y.len().to_string(),
                )
            })
        }
        _ => (a != b).then(|| (path.to_string(), a.to_string(), b.to_string())),
    }
}

/// Checks the manifest `text` against the inputs `now` (format first, then each part).
pub fn check_manifest(text: &str, now: &Manifest, path: &Path) -> Result<()> {
    let p = path.display().to_string();
    let value: Value = serde_json::from_str(text).map_err(|e| {
        corrupt(
            path,
            format!("line {}, column {}: {e}", e.line(), e.column()),
        )
    })?;
    let found = value.get("format").and_then(Value::as_u64).unwrap_or(0);
    if found != u64::from(LEDGER_FORMAT) {
        return Err(RunnerError::Ledger(LedgerError::Format {
            path: p,
            found: u32::try_from(found).unwrap_or(u32::MAX),
            supported: LEDGER_FORMAT,
        }));
    }
    let was: Manifest = serde_json::from_value(value).map_err(|e| corrupt(path, e.to_string()))?;
    for part in &now.inputs {
        let old = was.inputs.iter().find(|q| q.what == part.what);
        let diff = match old {
            Some(q) => first_difference("", &q.value, &part.value),
            None => Some(("".into(), "absent".into(), part.value.to_string())),
        };
        if let Some((field, was, now)) = diff {
            return Err(RunnerError::Ledger(LedgerError::Changed {
                path: p,
                what: part.what.clone(),
                field: if field.is_empty() {
                    "the value".into()
                } else {
                    field.trim_start_matches('.').to_string()
                },
                was,
                now,
            }));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_changed_field_is_named() {
        let a = serde_json::json!({"dem": {"k": 1.0, "m": [1, 2]}, "name": "x"});
        let b = serde_json::json!({"dem": {"k": 1.0, "m": [1, 3]}, "name": "x"});
        assert_eq!(
            first_difference("", &a, &b),
            Some((".dem.m[1]".into(), "2".into(), "3".into()))
        );
        assert_eq!(first_difference("", &a, &a), None);
        let c = serde_json::json!({"dem": {"k": 1.0}, "name": "x"});
        assert_eq!(
            first_difference("", &a, &c).map(|d| d.0),
            Some(".dem.m".into())
        );
    }
}
