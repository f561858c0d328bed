//! A value as a pretty-printed JSON file, written whole or not at all
//! ([`mesodem_core::write_atomic`]).

use std::path::Path;

use serde::Serialize;

use crate::error::{OutputError, Result};

/// Writes `value` as pretty-printed JSON to `path`; a value with no JSON form or a file that
/// cannot be written is [`OutputError::Write`] naming `path`.
pub fn write_json(path: &Path, value: &impl Serialize) -> Result<()> {
    let json = serde_json::to_string_pretty(value).map_err(|e| OutputError::write(path, e))?;
    mesodem_core::write_atomic(path, json.as_bytes()).map_err(|e| OutputError::write(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_file_holds_the_pretty_json_and_an_unwritable_path_is_a_write_error() {
        let dir = std::env::temp_dir().join(format!("mesodem-write-json-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("value.json");
        write_json(&path, &[1.5, 2.0]).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(text, serde_json::to_string_pretty(&[1.5, 2.0]).unwrap());
        let bad = dir.join("missing").join("value.json");
        assert!(matches!(
            write_json(&bad, &1),
            Err(OutputError::Write { .. })
        ));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
