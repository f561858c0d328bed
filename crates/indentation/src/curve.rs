//! One indentation curve in SI units, with its segments.

use crate::error::{Error, Result};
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

/// Where the segments of a curve came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SegmentSource {
    /// From segment labels in the file.
    FileLabels,
    /// Detected from the data ([`crate::segmentation`]).
    Detected,
}

/// A force–depth curve: depth h (m), load P (N), optional time t (s), and its segments.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IndentationCurve {
    /// Penetration depth (m).
    pub depth: Vec<f64>,
    /// Load on sample (N).
    pub load: Vec<f64>,
    /// Time (s), if the file has a time channel.
    pub time: Option<Vec<f64>>,
    /// Segments in sample order.
    pub segments: Vec<Segment>,
    /// Where the segments came from.
    pub segment_source: SegmentSource,
}

impl IndentationCurve {
    /// Builds a curve and detects its segments from the data with default settings.
    ///
    /// Fails on unequal channel lengths, non-finite samples, fewer than 8 points or a
    /// non-positive peak load.
    pub fn new(depth: Vec<f64>, load: Vec<f64>, time: Option<Vec<f64>>) -> Result<Self> {
        check_channels(&depth, &load, time.as_deref())?;
        let segments = crate::segmentation::detect_segments(
            &depth,
            &load,
            &crate::segmentation::SegmentationParams::default(),
        )?;
        Ok(Self {
            depth,
            load,
            time,
            segments,
            segment_source: SegmentSource::Detected,
        })
    }

    /// Builds a curve with segments given by the caller (for example from file labels).
    pub fn with_segments(
        depth: Vec<f64>,
        load: Vec<f64>,
        time: Option<Vec<f64>>,
        segments: Vec<Segment>,
        segment_source: SegmentSource,
    ) -> Result<Self> {
        check_channels(&depth, &load, time.as_deref())?;
        let n = depth.len();
        let mut last = 0;
        for s in &segments {
            if s.start >= s.end || s.end > n || s.start < last {
                return Err(Error::InvalidParameter {
                    name: "segment bounds",
                    value: s.start as f64,
                    expected: "ordered, non-empty and inside the curve",
                });
            }
            last = s.end;
        }
        Ok(Self {
            depth,
            load,
            time,
            segments,
            segment_source,
        })
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.depth.len()
    }

    /// True when the curve has no samples (never true for a constructed curve).
    pub fn is_empty(&self) -> bool {
        self.depth.is_empty()
    }

    /// The first segment of `kind`, if any.
    pub fn segment(&self, kind: SegmentKind) -> Option<Segment> {
        self.segments.iter().copied().find(|s| s.kind == kind)
    }
}

fn check_channels(depth: &[f64], load: &[f64], time: Option<&[f64]>) -> Result<()> {
    let t_len = time.map_or(depth.len(), <[f64]>::len);
    if depth.len() != load.len() || t_len != depth.len() {
        return Err(Error::ChannelLengthMismatch {
            depth: depth.len(),
            load: load.len(),
            time: time.map_or(0, <[f64]>::len),
        });
    }
    if depth.len() < 8 {
        return Err(Error::TooFewPoints {
            what: "indentation curve",
            found: depth.len(),
            required: 8,
        });
    }
    let channels = [Some(depth), Some(load), time];
    for (column, ch) in channels.iter().enumerate() {
        if let Some(ch) = ch {
            if let Some(i) = ch.iter().position(|v| !v.is_finite()) {
                return Err(Error::NonFinite {
                    line: i + 1,
                    column: column + 1,
                });
            }
        }
    }
    Ok(())
}
