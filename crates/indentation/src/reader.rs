//! Readers for delimited-text indentation exports.
//!
//! One reader (`docs/indentation.md §"Readers"`) covers the generic case and the vendor
//! layouts we know of: comma, tab, semicolon or whitespace separated columns; decimal comma
//! when the separator is not a comma; the header row found by its column names (`Pd`/depth/
//! displacement, `Fn`/load/force, optional time and segment label); units in `[…]`, `(…)`,
//! a `_unit` suffix or a separate unit row, converted to SI; preamble lines (sample, method,
//! `Number of Points = …`) skipped (a header is a row naming a depth and a load column, or
//! failing that either, that is followed by data, a unit row or nothing); rows whose depth and load cells are both blank
//! (a KLA `END` marker) skipped; `\n`, `\r\n` and CR-only line ends; UTF-8, UTF-16 (with
//! BOM) or Latin-1 text. Segments come from a label column when there is one (runs of equal
//! labels, a label on every row or on the first row of each segment), otherwise they are
//! detected from the data ([`crate::segmentation`]). Every failure is a typed [`IndentationError`].

use crate::curve::IndentationCurve;
use crate::error::{IndentationError, Result};
use crate::segment::{Segment, SegmentKind, SegmentSource};
use crate::segmentation::{SegmentationParams, detect_segments, kind_from_label};
use crate::units::{Dimension, parse_unit, split_name_unit};
use std::path::Path;

/// Settings of the reader.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReaderParams {
    /// Settings of segment detection, used when the file has no segment labels.
    pub segmentation: SegmentationParams,
}

/// Reads a curve from a file (see the module doc for the formats).
pub fn read_curve_file(path: &Path) -> Result<IndentationCurve> {
    let bytes = std::fs::read(path).map_err(|e| IndentationError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    read_curve_bytes(&bytes, &ReaderParams::default())
}

/// Reads a curve from raw bytes, decoding UTF-8, UTF-16 (BOM) or Latin-1.
pub fn read_curve_bytes(bytes: &[u8], params: &ReaderParams) -> Result<IndentationCurve> {
    read_curve_str(&decode(bytes), params)
}

/// Decodes instrument text: UTF-16 with a byte-order mark, UTF-8 (BOM stripped), else Latin-1.
pub fn decode(bytes: &[u8]) -> String {
    let utf16 = |le: bool| {
        let units = bytes[2..].chunks_exact(2).map(|c| {
            if le {
                u16::from_le_bytes([c[0], c[1]])
            } else {
                u16::from_be_bytes([c[0], c[1]])
            }
        });
        char::decode_utf16(units)
            .map(|c| c.unwrap_or('\u{FFFD}'))
            .collect::<String>()
    };
    match bytes {
        [0xFF, 0xFE, ..] => utf16(true),
        [0xFE, 0xFF, ..] => utf16(false),
        [0xEF, 0xBB, 0xBF, rest @ ..] => decode(rest),
        _ => match std::str::from_utf8(bytes) {
            Ok(s) => s.to_string(),
            Err(_) => bytes.iter().map(|&b| char::from(b)).collect(),
        },
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Delimiter {
    Tab,
    Semicolon,
    Comma,
    Whitespace,
}

impl Delimiter {
    const ALL: [Delimiter; 4] = [
        Delimiter::Tab,
        Delimiter::Semicolon,
        Delimiter::Comma,
        Delimiter::Whitespace,
    ];

    fn split_data(self, line: &str) -> Vec<&str> {
        match self {
            Delimiter::Tab => line.split('\t').map(str::trim).collect(),
            Delimiter::Semicolon => line.split(';').map(str::trim).collect(),
            Delimiter::Comma => line.split(',').map(str::trim).collect(),
            Delimiter::Whitespace => line.split_whitespace().collect(),
        }
    }

    /// Header cells: as data, except that whitespace headers are cut after each closing
    /// bracket so that `Depth (nm) Load (µN)` gives two cells.
    fn split_header(self, line: &str) -> Vec<String> {
        if self != Delimiter::Whitespace || !(line.contains(')') || line.contains(']')) {
            return self
                .split_data(line)
                .into_iter()
                .map(str::to_string)
                .collect();
        }
        let mut cells = Vec::new();
        let mut cur = String::new();
        for ch in line.chars() {
            cur.push(ch);
            if ch == ')' || ch == ']' {
                cells.push(cur.trim().to_string());
                cur.clear();
            }
        }
        cells.extend(cur.split_whitespace().map(str::to_string));
        cells.retain(|c| !c.is_empty());
        cells
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Quantity {
    Depth,
    Load,
    Time,
}

impl Quantity {
    fn name(self) -> &'static str {
        match self {
            Quantity::Depth => "depth",
            Quantity::Load => "load",
            Quantity::Time => "time",
        }
    }
    fn dimension(self) -> Dimension {
        match self {
            Quantity::Depth => Dimension::Length,
            Quantity::Load => Dimension::Force,
            Quantity::Time => Dimension::Time,
        }
    }
    /// 0: exact name, 1: fuzzy name, None: no match.
    fn rank(self, name: &str) -> Option<u8> {
        let n = name.trim().to_lowercase();
        let (exact, fuzzy): (&[&str], &[&str]) = match self {
            Quantity::Depth => (
                &[
                    "pd",
                    "depth",
                    "displacement",
                    "h",
                    "disp",
                    "penetration depth",
                    "displacement into surface",
                    "penetration",
                ],
                &["depth", "displacement", "penetration", "disp"],
            ),
            Quantity::Load => (
                &["fn", "load", "force", "p", "normal force", "load on sample"],
                &["load", "force"],
            ),
            Quantity::Time => (&["time", "t", "time on sample"], &["time"]),
        };
        if exact.contains(&n.as_str()) {
            Some(0)
        } else if fuzzy.iter().any(|f| n.starts_with(f)) {
            Some(1)
        } else {
            None
        }
    }
}

struct Column {
    index: usize,
    to_si: f64,
}

/// Picks the column for `q`: best-ranked name with a unit of the right dimension.
fn choose(q: Quantity, cells: &[(String, Option<String>, String)]) -> Result<Option<Column>> {
    let mut cands: Vec<(u8, usize)> = cells
        .iter()
        .enumerate()
        .filter_map(|(i, c)| q.rank(&c.0).map(|r| (r, i)))
        .collect();
    cands.sort_unstable();
    for &(_, i) in &cands {
        if let Some(u) = cells[i].1.as_deref().and_then(parse_unit)
            && u.dimension == q.dimension()
        {
            return Ok(Some(Column {
                index: i,
                to_si: u.to_si,
            }));
        }
    }
    let Some(&(_, i)) = cands.first() else {
        return Ok(None);
    };
    let (_, unit, raw) = &cells[i];
    Err(match unit {
        None => IndentationError::MissingUnit {
            column: raw.clone(),
        },
        Some(u) => match parse_unit(u) {
            None => IndentationError::UnknownUnit {
                column: raw.clone(),
                unit: u.clone(),
            },
            Some(_) => IndentationError::WrongUnit {
                column: raw.clone(),
                unit: u.clone(),
                expected: q.dimension().name(),
            },
        },
    })
}

fn lines_of(text: &str) -> Vec<&str> {
    if text.contains('\n') {
        text.split('\n')
            .map(|l| l.strip_suffix('\r').unwrap_or(l))
            .collect()
    } else {
        text.split('\r').collect()
    }
}

fn parse_number(cell: &str, decimal_comma: bool, line: usize, column: usize) -> Result<f64> {
    let c = cell.trim().trim_matches('"').trim();
    let owned;
    let c = if decimal_comma && c.contains(',') {
        owned = c.replace(',', ".");
        owned.as_str()
    } else {
        c
    };
    let v: f64 = c.parse().map_err(|_| IndentationError::BadNumber {
        line,
        column,
        text: c.chars().take(40).collect(),
    })?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(IndentationError::NonFinite { line, column })
    }
}

struct Header {
    line: usize,
    delimiter: Delimiter,
    cells: Vec<(String, Option<String>, String)>,
    data_start: usize,
}

fn is_unit_row(cells: &[&str]) -> bool {
    !cells.is_empty()
        && cells.iter().all(|c| {
            let c = c
                .trim()
                .trim_start_matches(['[', '('])
                .trim_end_matches([']', ')']);
            c.is_empty() || parse_unit(c).is_some()
        })
}

/// The header row: the first row naming both a depth and a load column that is followed by a
/// unit row, data or nothing; failing that, the first such row naming either (so that a file
/// lacking one column gets [`IndentationError::MissingColumn`]). Preferring both keeps a preamble line
/// such as `Load Rate\t0.5` from being taken for the header.
fn find_header(lines: &[&str]) -> Result<Header> {
    match find_header_naming(lines, true) {
        Ok(h) => Ok(h),
        Err(_) => find_header_naming(lines, false),
    }
}

fn find_header_naming(lines: &[&str], both: bool) -> Result<Header> {
    let mut scanned = 0;
    for (i, line) in lines.iter().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        scanned += 1;
        if scanned > 500 {
            break;
        }
        for d in Delimiter::ALL {
            let raw = d.split_header(line);
            if raw.len() < 2 {
                continue;
            }
            let mut cells: Vec<(String, Option<String>, String)> = raw
                .iter()
                .map(|c| {
                    let (n, u) = split_name_unit(c);
                    (n, u, c.trim().to_string())
                })
                .collect();
            let has = |q: Quantity| cells.iter().any(|c| q.rank(&c.0).is_some());
            let named = if both {
                has(Quantity::Depth) && has(Quantity::Load)
            } else {
                has(Quantity::Depth) || has(Quantity::Load)
            };
            if !named {
                continue;
            }
            // The next non-blank line must be a unit row, data, or absent.
            let mut j = i + 1;
            while j < lines.len() && lines[j].trim().is_empty() {
                j += 1;
            }
            if j < lines.len() {
                let next = d.split_data(lines[j]);
                if is_unit_row(&next) && next.len() == cells.len() {
                    for (c, u) in cells.iter_mut().zip(&next) {
                        let u = u
                            .trim()
                            .trim_start_matches(['[', '('])
                            .trim_end_matches([']', ')']);
                        if c.1.is_none() && !u.is_empty() {
                            c.1 = Some(u.to_string());
                        }
                    }
                    j += 1;
                } else if !next
                    .iter()
                    .any(|c| parse_number(c, d != Delimiter::Comma, 0, 0).is_ok())
                {
                    continue;
                }
            }
            return Ok(Header {
                line: i,
                delimiter: d,
                cells,
                data_start: j,
            });
        }
    }
    Err(IndentationError::NoHeader {
        lines_scanned: scanned,
    })
}

/// Reads a curve from text (see the module doc).
pub fn read_curve_str(text: &str, params: &ReaderParams) -> Result<IndentationCurve> {
    let lines = lines_of(text);
    if lines.iter().all(|l| l.trim().is_empty()) {
        return Err(IndentationError::Empty);
    }
    let header = find_header(&lines)?;
    let _ = header.line;
    let depth_col =
        choose(Quantity::Depth, &header.cells)?.ok_or(IndentationError::MissingColumn {
            quantity: Quantity::Depth.name(),
        })?;
    let load_col =
        choose(Quantity::Load, &header.cells)?.ok_or(IndentationError::MissingColumn {
            quantity: Quantity::Load.name(),
        })?;
    let time_col = choose(Quantity::Time, &header.cells)?;
    let label_col = header.cells.iter().position(|c| {
        let n = c.0.to_lowercase();
        ["segment", "segment type", "segment name", "segment label"].contains(&n.as_str())
    });
    let decimal_comma = header.delimiter != Delimiter::Comma;
    let needed = [
        Some(depth_col.index),
        Some(load_col.index),
        time_col.as_ref().map(|c| c.index),
        label_col,
    ]
    .into_iter()
    .flatten()
    .max()
    .map_or(0, |m| m + 1);
    let (mut depth, mut load, mut time) = (Vec::new(), Vec::new(), Vec::new());
    let mut labels: Vec<(usize, String)> = Vec::new();
    for (k, line) in lines.iter().enumerate().skip(header.data_start) {
        if line.trim().is_empty() {
            continue;
        }
        let line_no = k + 1;
        let cells = header.delimiter.split_data(line);
        if cells.len() < needed {
            return Err(IndentationError::MissingField {
                line: line_no,
                expected: needed,
                found: cells.len(),
            });
        }
        let blank = |c: &Column| cells[c.index].trim().trim_matches('"').trim().is_empty();
        if blank(&depth_col) && blank(&load_col) {
            // A row without data, such as KLA's `END` marker after the last segment.
            continue;
        }
        let num = |c: &Column| -> Result<f64> {
            Ok(parse_number(cells[c.index], decimal_comma, line_no, c.index + 1)? * c.to_si)
        };
        depth.push(num(&depth_col)?);
        load.push(num(&load_col)?);
        if let Some(tc) = &time_col {
            time.push(num(tc)?);
        }
        if let Some(lc) = label_col {
            let l = cells[lc].trim().trim_matches('"');
            if !l.is_empty() {
                labels.push((depth.len() - 1, l.to_string()));
            }
        }
    }
    let time = time_col.map(|_| time);
    let n = depth.len();
    if n < 8 {
        return Err(IndentationError::TooFewPoints {
            what: "indentation curve",
            found: n,
            required: 8,
        });
    }
    if let Some(segs) = segments_from_labels(&labels, n) {
        return IndentationCurve::with_segments(depth, load, time, segs, SegmentSource::FileLabels);
    }
    let segments = detect_segments(&depth, &load, &params.segmentation)?;
    IndentationCurve::with_segments(depth, load, time, segments, SegmentSource::Detected)
}

/// Turns the label column into segments.
///
/// `labels` holds (row, text) for the rows whose label cell is not blank. A blank cell carries
/// the label above it on (KLA writes the label on every row of a segment, or only on its first
/// row; both read the same). Consecutive rows with the same text form one segment; a text that
/// comes back later (a second loading cycle) starts a new segment of its kind. Runs whose text
/// names no kind (`END`) and rows before the first label belong to no segment. Each unloading
/// segment is made to start at the last sample before it (the end of the hold), the convention
/// of [`crate::segmentation`]. `None` when no label names an unloading.
fn segments_from_labels(labels: &[(usize, String)], n: usize) -> Option<Vec<Segment>> {
    let mut segs: Vec<Segment> = Vec::new();
    let mut w = 0;
    while w < labels.len() {
        let (start, text) = (&labels[w].0, &labels[w].1);
        let mut next = w + 1;
        while next < labels.len() && labels[next].1 == *text {
            next += 1;
        }
        let end = labels.get(next).map_or(n, |l| l.0);
        if let Some(kind) = kind_from_label(text)
            && end > *start
        {
            segs.push(Segment {
                kind,
                start: *start,
                end,
            });
        }
        w = next;
    }
    if !segs.iter().any(|s| s.kind == SegmentKind::Unloading) {
        return None;
    }
    for i in 0..segs.len() {
        if segs[i].kind == SegmentKind::Unloading && segs[i].start > 0 {
            let s = segs[i].start;
            if i > 0 && segs[i - 1].end == s {
                segs[i - 1].end = s - 1;
            }
            segs[i].start = s - 1;
        }
    }
    segs.retain(|s| s.end > s.start);
    Some(segs)
}
