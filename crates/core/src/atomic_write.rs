//! Crash-safe file output: write to a temporary file next to the target, flush it to disk, then
//! rename it over the target and flush the folder. A reader (or a run killed mid-write) sees
//! either the old file or the complete new one, never a truncated mix; after a power loss the
//! rename itself survives too, because the folder entry that names the new file was synced
//! (POSIX `rename(2)` is atomic but not durable until the directory is `fsync`ed; see the
//! `fsync(2)` man page: "Calling fsync() does not necessarily ensure that the entry in the
//! directory containing the file has also reached disk").

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Temporary files made by this process so far (keeps concurrent writers to one target apart).
static COUNTER: AtomicU64 = AtomicU64::new(0);

/// The temporary name used for one write of `path`: `.<file name>.tmp.<pid>.<n>` in the same
/// folder, so the rename stays on one file system (and is atomic on POSIX).
fn temporary_name(path: &Path) -> PathBuf {
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = path
        .file_name()
        .map_or_else(|| "output".into(), |f| f.to_string_lossy().into_owned());
    let tmp = format!(".{name}.tmp.{}.{n}", std::process::id());
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir.join(tmp),
        _ => PathBuf::from(tmp),
    }
}

/// Writes `bytes` to `path` atomically and durably: a new temporary file in the same folder is
/// written, synced (`fsync`), renamed over `path`, and the folder is synced
/// ([`sync_folder`]). On any error before the rename the temporary file is removed and the old
/// `path`, if any, is left untouched. A process killed during the write can leave only a
/// hidden `.<name>.tmp.*` file behind, never a truncated `path`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_atomic_with(path, |f| f.write_all(bytes))
}

/// [`write_atomic`] with the content produced by `fill` on the temporary file (a writer
/// trait object, so a caller can stream large outputs, and a test can inject a write error
/// such as a full disk: the error comes back and the old `path` stays).
pub fn write_atomic_with<F>(path: &Path, fill: F) -> std::io::Result<()>
where
    F: FnOnce(&mut dyn Write) -> std::io::Result<()>,
{
    let tmp = temporary_name(path);
    let result = (|| {
        let mut f = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)?;
        fill(&mut f)?;
        f.flush()?;
        f.sync_all()?;
        drop(f);
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        // best effort: the temporary may not exist (open failed) or be gone already
        let _ = std::fs::remove_file(&tmp);
        return result;
    }
    sync_folder(path)
}

/// Syncs the folder holding `path` (its directory entries: a rename or a removal in it), so
/// the change survives a power loss. A no-op where folders cannot be opened for syncing
/// (non-Unix platforms).
pub fn sync_folder(path: &Path) -> std::io::Result<()> {
    #[cfg(unix)]
    {
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        std::fs::File::open(dir)?.sync_all()
    }
    #[cfg(not(unix))]
    {
        let _ = path;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("mesodem-core-atomic-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn entries(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn replaces_the_file_and_leaves_no_temporary() {
        let dir = scratch("ok");
        let path = dir.join("out.txt");
        write_atomic(&path, b"first").unwrap();
        write_atomic(&path, b"second, longer").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"second, longer");
        assert_eq!(entries(&dir), vec!["out.txt".to_string()]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_write_error_keeps_the_old_target_and_removes_the_temporary() {
        // a full disk, injected through the writer: half the bytes, then ENOSPC
        let dir = scratch("full");
        let path = dir.join("out.txt");
        write_atomic(&path, b"old").unwrap();
        let err = write_atomic_with(&path, |w| {
            w.write_all(b"partial")?;
            Err(std::io::Error::from_raw_os_error(28))
        })
        .unwrap_err();
        assert_eq!(err.raw_os_error(), Some(28));
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        assert_eq!(entries(&dir), vec!["out.txt".to_string()]);
        // the folder of a bare file name is the current one
        assert!(sync_folder(Path::new("plain-name")).is_ok());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_failed_rename_keeps_the_old_target_and_removes_the_temporary() {
        // the target is a non-empty directory: the temporary is written, the rename fails
        let dir = scratch("fail");
        let target = dir.join("taken");
        std::fs::create_dir_all(target.join("inside")).unwrap();
        let err = write_atomic(&target, b"data");
        assert!(err.is_err());
        assert!(target.join("inside").is_dir());
        assert_eq!(entries(&dir), vec!["taken".to_string()]);
        // a missing folder fails before anything is written
        assert!(write_atomic(&dir.join("no/such/folder/x"), b"data").is_err());
        assert_eq!(entries(&dir), vec!["taken".to_string()]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
