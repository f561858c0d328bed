//! The segments of an indentation curve: loading, hold, unloading, thermal-drift hold, and
//! where they came from (the file's labels or detection from the data).

use serde::{Deserialize, Serialize};

/// The part of the test a sample belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SegmentKind {
    /// Load increasing to the peak.
    Loading,
    /// Dwell at peak load (creep).
    Hold,
    /// Unloading from the peak.
    Unloading,
    /// Hold at low load after unloading, used to measure thermal drift.
    ThermalDriftHold,
}

impl SegmentKind {
    /// Lower-case name used in messages and outputs.
    pub fn name(self) -> &'static str {
        match self {
            SegmentKind::Loading => "loading",
            SegmentKind::Hold => "hold",
            SegmentKind::Unloading => "unloading",
            SegmentKind::ThermalDriftHold => "thermal drift hold",
        }
    }
}

/// A contiguous run of samples `start..end` (end exclusive) of one kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Segment {
    /// What the segment is.
    pub kind: SegmentKind,
    /// First sample index.
    pub start: usize,
    /// One past the last sample index.
    pub end: usize,
}

impl Segment {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.end.saturating_sub(self.start)
    }

    /// True when the segment holds no sample (never true in a constructed curve).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl std::fmt::Display for Segment {
    /// `unloading (samples 445..745, 300 points)`: 0-based sample indices, end exclusive.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} (samples {}..{}, {} points)",
            self.kind.name(),
            self.start,
            self.end,
            self.len()
        )
    }
}

/// Where the segments of a curve came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SegmentSource {
    /// From segment labels in the file.
    FileLabels,
    /// Detected from the data ([`crate::segmentation`]).
    Detected,
}

impl SegmentSource {
    /// `labels` or `detected`, as written in the grid table.
    pub fn name(self) -> &'static str {
        match self {
            SegmentSource::FileLabels => "labels",
            SegmentSource::Detected => "detected",
        }
    }
}
