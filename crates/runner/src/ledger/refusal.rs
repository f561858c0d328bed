//! Why a ledger folder cannot be used ([`LedgerError`]).

use super::layout::{MANIFEST, RESUME_DIR};

/// Why a ledger folder cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LedgerError {
    /// The folder holds no ledger.
    #[error(
        "{path}: nothing to resume (no {RESUME_DIR}/{MANIFEST}); start the run without --resume"
    )]
    NoLedger {
        /// The output folder.
        path: String,
    },
    /// The ledger was written in another layout version.
    #[error(
        "{path}: resume format {found} is not the supported format {supported}; start the run again in a new folder"
    )]
    Format {
        /// The manifest.
        path: String,
        /// Version in the manifest.
        found: u32,
        /// Version this build reads ([`super::LEDGER_FORMAT`]).
        supported: u32,
    },
    /// The inputs differ from those of the run being resumed.
    #[error("{path}: the {what} changed since this run started: {field} was {was}, now {now}")]
    Changed {
        /// The manifest.
        path: String,
        /// Which part of the inputs: `"contact laws"`, `"mixtures"`, `"scale"`, `"seeds"`
        /// or `"pipeline settings"`.
        what: String,
        /// The first field that differs (a JSON path).
        field: String,
        /// Its value in the ledger.
        was: String,
        /// Its value now.
        now: String,
    },
    /// A specimen regenerated from its seed (its entry absent: a ledger carried without its
    /// specimen files) is not the one the ledger's runs were made on.
    #[error(
        "{path}: the regenerated {specimen} specimen has fingerprint {now}, the runs of this ledger were made on {recorded}; carry the specimen entries with the ledger or start afresh"
    )]
    SpecimenMismatch {
        /// The specimen record.
        path: String,
        /// Which specimen (`beam`, `prism`, `deformed beam`, `deformed prism`).
        specimen: String,
        /// The recorded fingerprint.
        recorded: String,
        /// The regenerated specimen's.
        now: String,
    },
    /// A ledger file is damaged or inconsistent.
    #[error("{path}: {message}")]
    Corrupt {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
}
