//! The specimens' fingerprints: `specimens.json` in a mixture's folder, one 64-bit FNV-1a
//! fingerprint per specimen the ledger's runs were made on, so that run entries carried to
//! another machine without the (large) specimen entries stay checkable. A specimen whose
//! entry is absent is regenerated from its seed (genesis is deterministic) and must have the
//! recorded fingerprint; a different one is refused ([`LedgerError::SpecimenMismatch`]).
//!
//! The fingerprint covers what a run depends on: the particles, the contacts with their
//! states, the outline and the genesis parameters and contact law of the provenance, not the
//! genesis outcome (whose wall times differ from one genesis to the next).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use mesodem_packing::GeneratedSpecimen;
use mesodem_protocols::checkpoint::fnv1a64;

use super::{LedgerError, corrupt};
use crate::error::{Result, RunnerError};

/// The record's file name in a mixture's folder.
pub const SPECIMEN_RECORD: &str = "specimens.json";

/// The fingerprint of `s` (module doc), as 16 hex digits.
pub fn specimen_fingerprint(s: &GeneratedSpecimen, path: &Path) -> Result<String> {
    let identity = (
        &s.particles,
        &s.contacts,
        s.min,
        s.max,
        &s.provenance.params,
        &s.provenance.law,
    );
    let bytes = postcard::to_stdvec(&identity).map_err(|e| corrupt(path, e.to_string()))?;
    Ok(format!("{:016x}", fnv1a64(&bytes)))
}

/// Records the fingerprint of specimen `name` in `dir`'s record, or, when the record already
/// has one, checks that it is this one.
pub(crate) fn check_or_record(dir: &Path, name: &str, s: &GeneratedSpecimen) -> Result<()> {
    let path: PathBuf = dir.join(SPECIMEN_RECORD);
    let now = specimen_fingerprint(s, &path)?;
    let mut record: BTreeMap<String, String> = match std::fs::read_to_string(&path) {
        Ok(text) => serde_json::from_str(&text).map_err(|e| corrupt(&path, e.to_string()))?,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => BTreeMap::new(),
        Err(e) => return Err(RunnerError::input(path.display(), e)),
    };
    match record.get(name) {
        Some(was) if *was == now => Ok(()),
        Some(was) => Err(RunnerError::Ledger(LedgerError::SpecimenMismatch {
            path: path.display().to_string(),
            specimen: name.to_string(),
            recorded: was.clone(),
            now,
        })),
        None => {
            record.insert(name.to_string(), now);
            let text =
                serde_json::to_string_pretty(&record).map_err(|e| corrupt(&path, e.to_string()))?;
            mesodem_core::write_atomic(&path, text.as_bytes())
                .map_err(|e| RunnerError::output(&path, e))
        }
    }
}
