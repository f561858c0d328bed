//! XML VTK for ParaView: one `.vtu` (UnstructuredGrid, inline base64 binary) per frame and a
//! `.pvd` collection that plays the frames as a time series.
//!
//! A frame holds the particles as points with vertex cells and the contacts (joints) as line
//! cells between particle centres, so ParaView's Glyph filter (scale by `radius`) and the
//! lines share one file. Point data: `id` (index in the particle store), `radius` (m),
//! `phase` (0 paste, 1 aggregate), `displacement` (m, since the first frame of the series),
//! `velocity` (m/s), `broken_elements` (broken elements touching the particle) and `damage`
//! (that count over the frame's largest, 0 when nothing broke). Cell data: `kind` (0
//! particle, 1 joint), `normal_force` (N, tension positive), `shear_force` (N),
//! `broken_elements` (of the joint); particle cells hold 0 in the joint arrays. Positions are
//! Float64, the other real arrays Float32 (7 digits).

use std::fmt::Write as _;

use mesodem_core::Vec2;

/// One contact of a frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Joint {
    /// Body 1 (particle index).
    pub i: u32,
    /// Body 2 (particle index).
    pub j: u32,
    /// Normal force (N, tension positive).
    pub normal_force: f64,
    /// Shear force (N).
    pub shear_force: f64,
    /// Broken elements of the joint so far.
    pub broken_elements: u32,
}

/// One frame of a series (SI units).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Frame {
    /// Particle centres (m).
    pub position: Vec<Vec2>,
    /// Radii (m).
    pub radius: Vec<f64>,
    /// 0 paste, 1 aggregate.
    pub phase: Vec<u8>,
    /// Displacement since the series' first frame (m).
    pub displacement: Vec<Vec2>,
    /// Velocities (m/s).
    pub velocity: Vec<Vec2>,
    /// Broken elements touching each particle.
    pub broken: Vec<u32>,
    /// The contacts.
    pub joints: Vec<Joint>,
}

const B64: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/// Standard base64 with padding (RFC 4648 §4).
#[must_use]
pub fn base64(bytes: &[u8]) -> String {
    let mut s = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let v = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                s.push(char::from(B64[((v >> (18 - 6 * k)) & 63) as usize]));
            } else {
                s.push('=');
            }
        }
    }
    s
}

/// Values a `DataArray` can hold, with their VTK type name.
trait Scalar: Copy {
    const TYPE: &'static str;
    fn put(self, out: &mut Vec<u8>);
}

macro_rules! scalar {
    ($t:ty, $name:literal) => {
        impl Scalar for $t {
            const TYPE: &'static str = $name;
            fn put(self, out: &mut Vec<u8>) {
                out.extend_from_slice(&self.to_le_bytes());
            }
        }
    };
}
scalar!(f64, "Float64");
scalar!(f32, "Float32");
scalar!(i32, "Int32");
scalar!(u32, "UInt32");
scalar!(u8, "UInt8");

/// Appends one inline binary `DataArray`: base64 of the byte count (UInt64) and the values.
fn array<T: Scalar>(s: &mut String, name: &str, components: usize, values: &[T]) {
    let bytes = std::mem::size_of_val(values);
    let mut raw = Vec::with_capacity(8 + bytes);
    raw.extend_from_slice(&(bytes as u64).to_le_bytes());
    for v in values {
        v.put(&mut raw);
    }
    let _ = writeln!(
        s,
        "<DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{components}\" format=\"binary\">\n{}\n</DataArray>",
        T::TYPE,
        xml_escape(name),
        base64(&raw)
    );
}

/// `text` for an XML attribute value.
#[must_use]
pub fn xml_escape(text: &str) -> String {
    let mut s = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => s.push_str("&amp;"),
            '<' => s.push_str("&lt;"),
            '>' => s.push_str("&gt;"),
            '"' => s.push_str("&quot;"),
            '\'' => s.push_str("&apos;"),
            c if c.is_control() => s.push(' '),
            c => s.push(c),
        }
    }
    s
}

fn xyz32(v: &[Vec2]) -> Vec<f32> {
    v.iter()
        .flat_map(|x| [x.x as f32, x.y as f32, 0.0])
        .collect()
}

/// The frame as a `.vtu` file (module doc for the arrays).
#[must_use]
pub fn frame_vtu(frame: &Frame) -> String {
    let n = frame.position.len();
    let m = frame.joints.len();
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<UnstructuredGrid>\n",
    );
    let _ = writeln!(
        s,
        "<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{}\">",
        n + m
    );
    s.push_str("<Points>\n");
    let pos: Vec<f64> = frame
        .position
        .iter()
        .flat_map(|x| [x.x, x.y, 0.0])
        .collect();
    array(&mut s, "Points", 3, &pos);
    s.push_str("</Points>\n<Cells>\n");
    let mut connectivity: Vec<i32> = (0..n as i32).collect();
    connectivity.extend(frame.joints.iter().flat_map(|j| [j.i as i32, j.j as i32]));
    let mut offsets: Vec<i32> = (1..=n as i32).collect();
    offsets.extend((1..=m as i32).map(|k| n as i32 + 2 * k));
    let mut types = vec![1u8; n]; // VTK_VERTEX
    types.extend(std::iter::repeat_n(3u8, m)); // VTK_LINE
    array(&mut s, "connectivity", 1, &connectivity);
    array(&mut s, "offsets", 1, &offsets);
    array(&mut s, "types", 1, &types);
    s.push_str("</Cells>\n<PointData Scalars=\"radius\" Vectors=\"displacement\">\n");
    let ids: Vec<u32> = (0..n as u32).collect();
    array(&mut s, "id", 1, &ids);
    let mut radius = frame.radius.clone();
    radius.resize(n, 0.0);
    array(&mut s, "radius", 1, &radius);
    let phase: Vec<u8> = (0..n)
        .map(|k| frame.phase.get(k).copied().unwrap_or(0))
        .collect();
    array(&mut s, "phase", 1, &phase);
    let mut disp = frame.displacement.clone();
    disp.resize(n, Vec2::ZERO);
    array(&mut s, "displacement", 3, &xyz32(&disp));
    let mut vel = frame.velocity.clone();
    vel.resize(n, Vec2::ZERO);
    array(&mut s, "velocity", 3, &xyz32(&vel));
    let mut broken = frame.broken.clone();
    broken.resize(n, 0);
    array(&mut s, "broken_elements", 1, &broken);
    let most = broken.iter().copied().max().unwrap_or(0).max(1);
    let damage: Vec<f32> = broken
        .iter()
        .map(|&b| (f64::from(b) / f64::from(most)) as f32)
        .collect();
    array(&mut s, "damage", 1, &damage);
    s.push_str("</PointData>\n<CellData Scalars=\"normal_force\">\n");
    let mut kind = vec![0u8; n];
    kind.extend(std::iter::repeat_n(1u8, m));
    array(&mut s, "kind", 1, &kind);
    let per_cell = |f: &dyn Fn(&Joint) -> f64| -> Vec<f32> {
        std::iter::repeat_n(0.0, n)
            .chain(frame.joints.iter().map(|j| f(j) as f32))
            .collect()
    };
    array(&mut s, "normal_force", 1, &per_cell(&|j| j.normal_force));
    array(&mut s, "shear_force", 1, &per_cell(&|j| j.shear_force));
    let joint_broken: Vec<u32> = std::iter::repeat_n(0, n)
        .chain(frame.joints.iter().map(|j| j.broken_elements))
        .collect();
    array(&mut s, "broken_elements", 1, &joint_broken);
    s.push_str("</CellData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    s
}

/// A `.pvd` collection: one `DataSet` per `(time in s, file relative to the .pvd)`.
#[must_use]
pub fn collection_pvd(frames: &[(f64, String)]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n<Collection>\n",
    );
    for (t, file) in frames {
        let _ = writeln!(
            s,
            "<DataSet timestep=\"{t:.9e}\" group=\"\" part=\"0\" file=\"{}\"/>",
            xml_escape(file)
        );
    }
    s.push_str("</Collection>\n</VTKFile>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc_4648_vectors() {
        let cases = [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ];
        for (raw, encoded) in cases {
            assert_eq!(base64(raw.as_bytes()), encoded);
        }
    }

    #[test]
    fn a_frame_without_joints_has_only_vertex_cells() {
        let frame = Frame {
            position: vec![Vec2::ZERO, Vec2::X],
            radius: vec![0.5, 0.5],
            phase: vec![0, 1],
            ..Frame::default()
        };
        let s = frame_vtu(&frame);
        assert!(s.contains("NumberOfPoints=\"2\" NumberOfCells=\"2\""));
        // UInt64 byte count (8) then the two Int32 offsets 1, 2
        assert!(s.contains("Name=\"offsets\" NumberOfComponents=\"1\" format=\"binary\">\nCAAAAAAAAAABAAAAAgAAAA==\n"));
    }

    #[test]
    fn names_are_escaped() {
        let s = collection_pvd(&[(0.0, "a\"<b>&.vtu".into())]);
        assert!(s.contains("file=\"a&quot;&lt;b&gt;&amp;.vtu\""));
    }
}
