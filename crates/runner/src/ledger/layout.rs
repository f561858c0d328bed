//! The ledger's layout version and file names (the layout in the module doc of `ledger`).

/// Version of the ledger layout (manifest and entries) this build writes and reads. 2: run
/// records carry `RunRecord::confined` (the biaxial test), so format-1 entries do not decode.
pub const LEDGER_FORMAT: u32 = 2;
/// First eight bytes of every entry file.
pub const ENTRY_MAGIC: [u8; 8] = *b"MESOLEDG";
/// The ledger's folder inside the output folder.
pub const RESUME_DIR: &str = "resume";
/// The manifest's file name.
pub const MANIFEST: &str = "manifest.json";
/// Bytes of an entry file's header before its payload (signature, format, length, checksum).
pub(crate) const HEADER: usize = mesodem_protocols::checkpoint::FRAME_HEADER;
