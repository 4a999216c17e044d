//! VTK XML unstructured grids (`.vtu`) of the particles and of the drops, one vertex cell per point,
//! and a ParaView collection (`.pvd`) that lists the frames with their times. Format: "VTK File
//! Formats", Kitware, VTK User's Guide 11th ed., the XML `UnstructuredGrid` and `Collection` types.
//!
//! Arrays are binary by default: appended raw data (`<AppendedData encoding="raw">`, each array a
//! `UInt64` byte count then its little-endian values), which ParaView and every VTK reader open;
//! ASCII stays available. Real fields are written in f64 or f32, and a scene's `[output]` table
//! chooses which particle fields a frame carries.

use std::fmt::Write;

use serde::Deserialize;

use crate::particles::Particles;

/// How a frame's arrays are stored.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Encoding {
    /// Appended raw binary: 113 bytes a particle with every field in f64 (`tests/vtk.rs`).
    #[default]
    Binary,
    /// Text, one value after another (shortest round-trip form): readable; its size depends on
    /// the values (`tests/vtk.rs` prints it).
    Ascii,
}

/// The precision of a frame's real fields (positions included).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Real {
    /// Single precision: half the bytes.
    F32,
    /// Double precision: the state as computed.
    #[default]
    F64,
}

/// A particle field a frame can carry.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Field {
    /// Velocity, m/s (3 components).
    Velocity,
    /// Density, kg/m³.
    Density,
    /// Pressure, Pa.
    Pressure,
    /// Temperature, °C.
    Temperature,
    /// Relative humidity, %.
    Humidity,
    /// Vapour carried, kg.
    Vapour,
    /// 0 air, 1 solid.
    Kind,
    /// The particle's id.
    Id,
}

impl Field {
    /// Every field, the default of a scene without an `[output]` table.
    pub const ALL: [Field; 8] = [
        Field::Velocity,
        Field::Density,
        Field::Pressure,
        Field::Temperature,
        Field::Humidity,
        Field::Vapour,
        Field::Kind,
        Field::Id,
    ];

    /// The array's name in the frame (the key's value in `[output]`).
    pub fn name(self) -> &'static str {
        match self {
            Field::Velocity => "velocity",
            Field::Density => "density",
            Field::Pressure => "pressure",
            Field::Temperature => "temperature",
            Field::Humidity => "humidity",
            Field::Vapour => "vapour",
            Field::Kind => "kind",
            Field::Id => "id",
        }
    }
}

/// What a frame holds and how.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameFormat {
    /// Binary or ASCII.
    pub encoding: Encoding,
    /// f64 or f32 reals.
    pub real: Real,
    /// The particle fields, in this order.
    pub fields: Vec<Field>,
}

impl Default for FrameFormat {
    fn default() -> Self {
        FrameFormat {
            encoding: Encoding::Binary,
            real: Real::F64,
            fields: Field::ALL.to_vec(),
        }
    }
}

/// The values of one data array.
pub enum Values {
    /// Reals, written in the frame's precision.
    Real(Vec<f64>),
    /// Signed integers (`Int32`).
    Int(Vec<i32>),
    /// Unsigned integers (`UInt32`).
    UInt(Vec<u32>),
}

/// One named data array with `components` values per point.
pub struct Array {
    /// Its name.
    pub name: String,
    /// Values per point.
    pub components: usize,
    /// The values, point after point.
    pub values: Values,
}

impl Array {
    /// A real array.
    pub fn real(name: &str, components: usize, values: Vec<f64>) -> Array {
        Array {
            name: name.into(),
            components,
            values: Values::Real(values),
        }
    }
}

/// One array ready to write: its VTK type, name, components, little-endian bytes and ASCII text.
struct Encoded {
    ty: &'static str,
    name: String,
    components: usize,
    bytes: Vec<u8>,
    text: String,
}

fn encode_reals(name: &str, components: usize, v: &[f64], format: &FrameFormat) -> Encoded {
    let mut bytes = Vec::with_capacity(v.len() * 8);
    let mut text = String::new();
    for &x in v {
        match format.real {
            Real::F32 => bytes.extend_from_slice(&(x as f32).to_le_bytes()),
            Real::F64 => bytes.extend_from_slice(&x.to_le_bytes()),
        }
        if format.encoding == Encoding::Ascii {
            match format.real {
                Real::F32 => write!(text, "{:e} ", x as f32),
                Real::F64 => write!(text, "{x:e} "),
            }
            .expect("writing to a string");
        }
    }
    let ty = match format.real {
        Real::F32 => "Float32",
        Real::F64 => "Float64",
    };
    Encoded {
        ty,
        name: name.into(),
        components,
        bytes,
        text,
    }
}

/// Integers of `width` bytes (1, 4 or 8) as VTK type `ty`.
fn encode_ints(
    name: &str,
    ty: &'static str,
    width: usize,
    v: impl Iterator<Item = i64>,
    format: &FrameFormat,
) -> Encoded {
    let (mut bytes, mut text) = (Vec::new(), String::new());
    for x in v {
        bytes.extend_from_slice(&x.to_le_bytes()[..width]);
        if format.encoding == Encoding::Ascii {
            write!(text, "{x} ").expect("writing to a string");
        }
    }
    Encoded {
        ty,
        name: name.into(),
        components: 1,
        bytes,
        text,
    }
}

fn encode(a: &Array, format: &FrameFormat) -> Encoded {
    let mut e = match &a.values {
        Values::Real(v) => encode_reals(&a.name, a.components, v, format),
        Values::Int(v) => encode_ints(&a.name, "Int32", 4, v.iter().map(|&x| x as i64), format),
        Values::UInt(v) => encode_ints(&a.name, "UInt32", 4, v.iter().map(|&x| x as i64), format),
    };
    e.components = a.components;
    e
}

/// Writes one `DataArray` tag: inline ASCII, or a reference at `offset` into the appended block
/// (which it then advances past this array's byte count and data).
fn tag(s: &mut String, e: &Encoded, format: &FrameFormat, offset: &mut usize) {
    let _ = write!(
        s,
        "<DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\"",
        e.ty, e.name, e.components
    );
    match format.encoding {
        Encoding::Binary => {
            let _ = writeln!(s, " format=\"appended\" offset=\"{offset}\"/>");
            *offset += 8 + e.bytes.len();
        }
        Encoding::Ascii => {
            let _ = writeln!(s, " format=\"ascii\">\n{}\n</DataArray>", e.text);
        }
    }
}

/// The file: `xml` (up to the dataset's closing tag), then the appended block of `arrays` in the
/// order their tags were written, and the closing `</VTKFile>`.
fn finish(xml: String, arrays: &[Encoded], format: &FrameFormat) -> Vec<u8> {
    let mut out = xml.into_bytes();
    if format.encoding == Encoding::Binary {
        out.extend_from_slice(b"<AppendedData encoding=\"raw\">\n_");
        for e in arrays {
            out.extend_from_slice(&(e.bytes.len() as u64).to_le_bytes());
            out.extend_from_slice(&e.bytes);
        }
        out.extend_from_slice(b"\n</AppendedData>\n");
    }
    out.extend_from_slice(b"</VTKFile>\n");
    out
}

fn header(s: &mut String, kind: &str, extra: &str, time_s: f64) {
    s.push_str("<?xml version=\"1.0\"?>\n");
    let _ = writeln!(
        s,
        "<VTKFile type=\"{kind}\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"
    );
    let _ = writeln!(s, "<{kind}{extra}>");
    let _ = writeln!(
        s,
        "<FieldData><DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{time_s:e}</DataArray></FieldData>"
    );
}

/// `points` (3D) as vertex cells with `arrays`, at `time_s`, in `format`'s encoding and precision.
pub fn grid(points: &[[f64; 3]], arrays: &[Array], time_s: f64, format: &FrameFormat) -> Vec<u8> {
    let n = points.len();
    let flat: Vec<f64> = points.iter().flatten().copied().collect();
    let mut all = vec![
        encode_reals("Points", 3, &flat, format),
        encode_ints("connectivity", "Int64", 8, 0..n as i64, format),
        encode_ints("offsets", "Int64", 8, 1..=n as i64, format),
        // VTK_VERTEX.
        encode_ints("types", "UInt8", 1, std::iter::repeat_n(1, n), format),
    ];
    all.extend(arrays.iter().map(|a| encode(a, format)));
    let mut s = String::new();
    header(&mut s, "UnstructuredGrid", "", time_s);
    let _ = writeln!(s, "<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">");
    let mut offset = 0;
    s.push_str("<Points>\n");
    tag(&mut s, &all[0], format, &mut offset);
    s.push_str("</Points>\n<Cells>\n");
    for e in &all[1..4] {
        tag(&mut s, e, format, &mut offset);
    }
    s.push_str("</Cells>\n<PointData>\n");
    for e in &all[4..] {
        tag(&mut s, e, format, &mut offset);
    }
    s.push_str("</PointData>\n</Piece>\n</UnstructuredGrid>\n");
    finish(s, &all, format)
}

/// A regular `nu × nv` map (`.vti`, VTK ImageData) of cell spacing `du × dv` with `arrays` as
/// point data, one value per map cell in row-major order (`u` fastest), at `time_s`.
pub fn image(
    (nu, nv): (usize, usize),
    (du, dv): (f64, f64),
    arrays: &[Array],
    time_s: f64,
    format: &FrameFormat,
) -> Vec<u8> {
    let all: Vec<Encoded> = arrays.iter().map(|a| encode(a, format)).collect();
    let extent = format!("0 {} 0 {} 0 0", nu.saturating_sub(1), nv.saturating_sub(1));
    let mut s = String::new();
    header(
        &mut s,
        "ImageData",
        &format!(
            " WholeExtent=\"{extent}\" Origin=\"{:e} {:e} 0\" Spacing=\"{du:e} {dv:e} 1\"",
            0.5 * du,
            0.5 * dv
        ),
        time_s,
    );
    let _ = writeln!(s, "<Piece Extent=\"{extent}\">\n<PointData>");
    let mut offset = 0;
    for e in &all {
        tag(&mut s, e, format, &mut offset);
    }
    s.push_str("</PointData>\n</Piece>\n</ImageData>\n");
    finish(s, &all, format)
}

/// A vector padded to 3D with zeros.
pub fn pad3<const D: usize>(v: &nalgebra::SVector<f64, D>) -> [f64; 3] {
    let mut out = [0.0; 3];
    for k in 0..D.min(3) {
        out[k] = v[k];
    }
    out
}

/// The particles' frame: positions in 3D (zeros pad lower dimensions) and the fields `format`
/// names. Drops go in their own file ([`grid`] with their own fields).
pub fn frame<const D: usize>(p: &Particles<D>, time_s: f64, format: &FrameFormat) -> Vec<u8> {
    let points: Vec<[f64; 3]> = p.position.iter().map(pad3).collect();
    let arrays: Vec<Array> = format
        .fields
        .iter()
        .map(|&f| {
            let name = f.name();
            match f {
                Field::Velocity => Array::real(name, 3, p.velocity.iter().flat_map(pad3).collect()),
                Field::Density => Array::real(name, 1, p.density.clone()),
                Field::Pressure => Array::real(name, 1, p.pressure.clone()),
                Field::Temperature => Array::real(name, 1, p.temperature.clone()),
                Field::Humidity => Array::real(name, 1, p.humidity.clone()),
                Field::Vapour => Array::real(name, 1, p.vapour.clone()),
                Field::Kind => Array {
                    name: name.into(),
                    components: 1,
                    values: Values::Int(p.kind.iter().map(|k| k.code()).collect()),
                },
                Field::Id => Array {
                    name: name.into(),
                    components: 1,
                    values: Values::UInt(p.id.clone()),
                },
            }
        })
        .collect();
    grid(&points, &arrays, time_s, format)
}

/// The `.pvd` collection text for frames `(time_s, relative file name)`.
pub fn collection(frames: &[(f64, String)]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n",
    );
    for (t, file) in frames {
        let _ = writeln!(
            s,
            "<DataSet timestep=\"{t:e}\" part=\"0\" file=\"{file}\"/>"
        );
    }
    s.push_str("</Collection>\n</VTKFile>\n");
    s
}
