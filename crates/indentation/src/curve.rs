//! One indentation curve in SI units, with its segments.

use crate::error::{IndentationError, Result};
use crate::segment::{Segment, SegmentKind, SegmentSource};
use serde::{Deserialize, Serialize};

/// Relative tolerance on the starting load within which an unloading segment counts as
/// "from the peak" ([`IndentationCurve::unloading_from_peak`]); the hold tolerance of
/// [`crate::segmentation`] (0.5 %).
pub const PEAK_TOLERANCE: f64 = 0.005;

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
                return Err(IndentationError::SegmentBounds {
                    start: s.start,
                    end: s.end,
                    previous_end: last,
                    points: n,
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

    /// Every segment of `kind`, in sample order.
    pub fn segments_of(&self, kind: SegmentKind) -> impl Iterator<Item = Segment> + '_ {
        self.segments
            .iter()
            .copied()
            .filter(move |s| s.kind == kind)
    }

    /// Number of load–unload cycles: the number of unloading segments (0 when there is none).
    pub fn cycles(&self) -> usize {
        self.segments_of(SegmentKind::Unloading).count()
    }

    /// The unloading segment the Oliver–Pharr analysis uses: the last one that starts from the
    /// peak, i.e. whose first load is within [`PEAK_TOLERANCE`] of the largest first load of
    /// all unloading segments (a multi-cycle test with rising peaks gives its final unloading;
    /// repeated cycles to one peak give the last of them). `None` without unloading.
    pub fn unloading_from_peak(&self) -> Option<Segment> {
        let start_load = |s: &Segment| self.load[s.start];
        let peak = self
            .segments_of(SegmentKind::Unloading)
            .map(|s| start_load(&s))
            .fold(f64::NEG_INFINITY, f64::max);
        self.segments_of(SegmentKind::Unloading)
            .filter(|s| start_load(s) >= peak - PEAK_TOLERANCE * peak.abs())
            .last()
    }
}

fn check_channels(depth: &[f64], load: &[f64], time: Option<&[f64]>) -> Result<()> {
    let t_len = time.map_or(depth.len(), <[f64]>::len);
    if depth.len() != load.len() || t_len != depth.len() {
        return Err(IndentationError::ChannelLengthMismatch {
            depth: depth.len(),
            load: load.len(),
            time: time.map_or(0, <[f64]>::len),
        });
    }
    if depth.len() < 8 {
        return Err(IndentationError::TooFewPoints {
            what: "indentation curve",
            found: depth.len(),
            required: 8,
        });
    }
    let channels = [Some(depth), Some(load), time];
    for (column, ch) in channels.iter().enumerate() {
        if let Some(ch) = ch
            && let Some(i) = ch.iter().position(|v| !v.is_finite())
        {
            return Err(IndentationError::NonFinite {
                line: i + 1,
                column: column + 1,
            });
        }
    }
    Ok(())
}
