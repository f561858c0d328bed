//! Entry files: the signed, versioned, checksummed frame around a postcard payload, read
//! back behind its checks; and the temporaries a killed writer leaves (the layout in the
//! module doc of `ledger`).

use std::path::{Path, PathBuf};

use mesodem_protocols::checkpoint::{fnv1a64, frame};
use serde::Serialize;
use serde::de::DeserializeOwned;

use super::{ENTRY_MAGIC, HEADER, LEDGER_FORMAT, LedgerError, corrupt};
use crate::error::{Result, RunnerError};

/// Writes `value` as an entry file (header and postcard payload, module doc).
pub(crate) fn write_entry<T: Serialize>(path: &Path, value: &T) -> Result<()> {
    let payload = postcard::to_stdvec(value).map_err(|e| corrupt(path, e.to_string()))?;
    let bytes = frame(ENTRY_MAGIC, LEDGER_FORMAT, &payload);
    mesodem_core::write_atomic(path, &bytes).map_err(|e| RunnerError::output(path, e))
}

/// Decodes entry bytes: signature, format, length, checksum, then the payload.
pub fn decode_entry<T: DeserializeOwned>(bytes: &[u8], path: &Path) -> Result<T> {
    if bytes.len() < HEADER || bytes[..8] != ENTRY_MAGIC {
        return Err(corrupt(path, "not a ledger entry (no signature)"));
    }
    let word8 = |at: usize| {
        let mut w = [0u8; 8];
        w.copy_from_slice(&bytes[at..at + 8]);
        u64::from_le_bytes(w)
    };
    let mut f = [0u8; 4];
    f.copy_from_slice(&bytes[8..12]);
    let found = u32::from_le_bytes(f);
    if found != LEDGER_FORMAT {
        return Err(RunnerError::Ledger(LedgerError::Format {
            path: path.display().to_string(),
            found,
            supported: LEDGER_FORMAT,
        }));
    }
    let payload = &bytes[HEADER..];
    if payload.len() as u64 != word8(12) {
        return Err(corrupt(
            path,
            format!(
                "payload of {} bytes, the header announces {}",
                payload.len(),
                word8(12)
            ),
        ));
    }
    if fnv1a64(payload) != word8(20) {
        return Err(corrupt(path, "checksum mismatch"));
    }
    match postcard::take_from_bytes(payload) {
        Ok((v, [])) => Ok(v),
        Ok((_, rest)) => Err(corrupt(path, format!("{} trailing bytes", rest.len()))),
        Err(e) => Err(corrupt(path, e.to_string())),
    }
}

/// Reads an entry; `None` when the file does not exist.
pub(crate) fn read_entry<T: DeserializeOwned>(path: &Path) -> Result<Option<T>> {
    match std::fs::read(path) {
        Ok(bytes) => decode_entry(&bytes, path).map(Some),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(RunnerError::input(path.display(), e)),
    }
}

/// Removes `path` if it exists, and syncs its folder.
pub(crate) fn remove_if_present(path: &Path) -> Result<()> {
    match std::fs::remove_file(path) {
        Ok(()) => mesodem_core::sync_folder(path).map_err(|e| RunnerError::output(path, e)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(RunnerError::output(path, e)),
    }
}

/// Files under `dir` (recursively) whose name satisfies `pick`, sorted; empty when `dir`
/// does not exist.
fn files_where(dir: &Path, pick: &dyn Fn(&str) -> bool) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let Ok(rd) = std::fs::read_dir(dir) else {
        return out;
    };
    for e in rd.flatten() {
        let p = e.path();
        if p.is_dir() {
            out.extend(files_where(&p, pick));
        } else if p.file_name().is_some_and(|n| pick(&n.to_string_lossy())) {
            out.push(p);
        }
    }
    out.sort();
    out
}

/// A temporary of [`mesodem_core::write_atomic`] (`.<name>.tmp.<pid>.<n>`), left by a
/// process killed while writing.
fn is_temporary(name: &str) -> bool {
    name.starts_with('.') && name.contains(".tmp.")
}

/// Checkpoint files under `dir`, recursively: `*.ckpt` and the temporaries of one being
/// written (empty when `dir` does not exist).
#[must_use]
pub fn checkpoint_files(dir: &Path) -> Vec<PathBuf> {
    files_where(dir, &|n| {
        n.ends_with(".ckpt") || (is_temporary(n) && n.contains(".ckpt.tmp."))
    })
}

/// Removes the temporaries a killed writer left under `dir` (they are never read).
pub(crate) fn remove_temporaries(dir: &Path) -> Result<()> {
    for p in files_where(dir, &is_temporary) {
        remove_if_present(&p)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entries_round_trip_and_damage_is_a_typed_error() {
        let path = Path::new("x.entry");
        let dir = std::env::temp_dir().join(format!("mesodem-ledger-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("v.entry");
        let v = (1.0f64 / 3.0, vec![u64::MAX, 7], "text".to_string());
        write_entry(&file, &v).unwrap();
        let back: (f64, Vec<u64>, String) = read_entry(&file).unwrap().unwrap();
        assert_eq!(back.0.to_bits(), v.0.to_bits());
        assert_eq!((back.1, back.2), (v.1.clone(), v.2.clone()));
        let bytes = std::fs::read(&file).unwrap();
        // a flipped payload bit, a truncation, another format, not an entry
        let mut flipped = bytes.clone();
        *flipped.last_mut().unwrap() ^= 1;
        let mut other = bytes.clone();
        other[8] = 9;
        for (bad, want_format) in [
            (flipped, false),
            (bytes[..bytes.len() - 1].to_vec(), false),
            (other, true),
            (b"hello".to_vec(), false),
        ] {
            match decode_entry::<(f64, Vec<u64>, String)>(&bad, path) {
                Err(RunnerError::Ledger(LedgerError::Format { found: 9, .. })) => {
                    assert!(want_format);
                }
                Err(RunnerError::Ledger(LedgerError::Corrupt { .. })) => {
                    assert!(!want_format);
                }
                other => panic!("{other:?}"),
            }
        }
        assert!(
            read_entry::<u8>(&dir.join("missing.entry"))
                .unwrap()
                .is_none()
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
