//! Units found in instrument headers and their factors to SI (m, N, s).

use serde::{Deserialize, Serialize};

/// Physical dimension of a channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Dimension {
    /// Length (SI: m).
    Length,
    /// Force (SI: N).
    Force,
    /// Time (SI: s).
    Time,
    /// Anything else the reader recognises but cannot use as a curve channel (V, %, ...).
    Other,
}

impl Dimension {
    /// The word used in error messages.
    pub fn name(self) -> &'static str {
        match self {
            Dimension::Length => "length",
            Dimension::Force => "force",
            Dimension::Time => "time",
            Dimension::Other => "other",
        }
    }
}

/// A parsed unit: its dimension and the factor that converts a value to SI.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Unit {
    /// The dimension.
    pub dimension: Dimension,
    /// Multiply a value in this unit by `to_si` to get SI.
    pub to_si: f64,
}

/// Parses a unit symbol (`nm`, `µm`, `um`, `mm`, `m`, `nN`, `µN`, `mN`, `N`, `ms`, `s`, `min`,
/// and `V`, `mV`, `%`, rates, stiffnesses, moduli and `Hz` as [`Dimension::Other`]). Both micro signs (U+00B5, U+03BC) and `u` are
/// accepted. Returns `None` for anything else.
pub fn parse_unit(symbol: &str) -> Option<Unit> {
    let s = symbol.trim();
    let (dimension, to_si) = match s {
        "nm" => (Dimension::Length, 1e-9),
        "µm" | "μm" | "um" | "micron" | "microns" => (Dimension::Length, 1e-6),
        "mm" => (Dimension::Length, 1e-3),
        "m" => (Dimension::Length, 1.0),
        "nN" => (Dimension::Force, 1e-9),
        "µN" | "μN" | "uN" => (Dimension::Force, 1e-6),
        "mN" => (Dimension::Force, 1e-3),
        "N" => (Dimension::Force, 1.0),
        "ms" => (Dimension::Time, 1e-3),
        "s" | "sec" => (Dimension::Time, 1.0),
        "min" => (Dimension::Time, 60.0),
        "V" | "mV" | "%" | "nm/s" | "µN/nm" | "mN/nm" | "N/m" | "GPa" | "MPa" | "Pa" | "Hz" => {
            (Dimension::Other, 1.0)
        }
        _ => return None,
    };
    Some(Unit { dimension, to_si })
}

/// Splits a header cell into name and unit text: `Pd [µm]`, `Depth (nm)`, `Disp_nm`.
/// The unit is `None` when the cell carries none. The name is trimmed.
pub fn split_name_unit(cell: &str) -> (String, Option<String>) {
    let cell = cell.trim().trim_matches('"').trim();
    for (open, close) in [('[', ']'), ('(', ')')] {
        if let (Some(a), Some(b)) = (cell.rfind(open), cell.rfind(close))
            && a < b
        {
            let name = cell[..a].trim().to_string();
            let unit = cell[a + open.len_utf8()..b].trim().to_string();
            return (name, Some(unit));
        }
    }
    if let Some(i) = cell.rfind('_') {
        let suffix = &cell[i + 1..];
        if parse_unit(suffix).is_some() {
            return (cell[..i].trim().to_string(), Some(suffix.to_string()));
        }
    }
    (cell.to_string(), None)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_convert_to_si() {
        let u = parse_unit("µm").map(|u| u.to_si);
        assert_eq!(u, Some(1e-6));
        assert_eq!(
            parse_unit("μN").map(|u| u.dimension),
            Some(Dimension::Force)
        );
        assert!(parse_unit("kg").is_none());
    }

    #[test]
    fn name_unit_split() {
        assert_eq!(split_name_unit("Pd [µm]"), ("Pd".into(), Some("µm".into())));
        assert_eq!(
            split_name_unit(" Depth (nm) "),
            ("Depth".into(), Some("nm".into()))
        );
        assert_eq!(
            split_name_unit("Force_uN"),
            ("Force".into(), Some("uN".into()))
        );
        assert_eq!(split_name_unit("Segment"), ("Segment".into(), None));
    }
}
