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

/// `points` (3D) as vertex cells with `arrays`, at `time_s`, in `format`'s encoding and precision.
pub fn grid(points: &[[f64; 3]], arrays: &[Array], time_s: f64, format: &FrameFormat) -> Vec<u8> {
    let n = points.len();
    let real = match format.real {
        Real::F32 => "Float32",
        Real::F64 => "Float64",
    };
    // Every array as (type, name, components, little-endian bytes, ASCII text).
    let mut all: Vec<(&str, String, usize, Vec<u8>, String)> = Vec::new();
    let reals = |v: &[f64]| -> (Vec<u8>, String) {
        let mut b = Vec::with_capacity(v.len() * 8);
        let mut t = String::new();
        for &x in v {
            match format.real {
                Real::F32 => b.extend_from_slice(&(x as f32).to_le_bytes()),
                Real::F64 => b.extend_from_slice(&x.to_le_bytes()),
            }
            if format.encoding == Encoding::Ascii {
                match format.real {
                    Real::F32 => write!(t, "{:e} ", x as f32),
                    Real::F64 => write!(t, "{x:e} "),
                }
                .expect("writing to a string");
            }
        }
        (b, t)
    };
    let flat: Vec<f64> = points.iter().flatten().copied().collect();
    let (b, t) = reals(&flat);
    all.push((real, "Points".into(), 3, b, t));
    let ints = |v: &mut dyn Iterator<Item = i64>, bytes: usize| -> (Vec<u8>, String) {
        let (mut b, mut t) = (Vec::new(), String::new());
        for x in v {
            b.extend_from_slice(&x.to_le_bytes()[..bytes]);
            if format.encoding == Encoding::Ascii {
                write!(t, "{x} ").expect("writing to a string");
            }
        }
        (b, t)
    };
    let (b, t) = ints(&mut (0..n as i64), 8);
    all.push(("Int64", "connectivity".into(), 1, b, t));
    let (b, t) = ints(&mut (1..=n as i64), 8);
    all.push(("Int64", "offsets".into(), 1, b, t));
    let (b, t) = ints(&mut std::iter::repeat_n(1, n), 1); // VTK_VERTEX
    all.push(("UInt8", "types".into(), 1, b, t));
    for a in arrays {
        let (ty, (b, t)) = match &a.values {
            Values::Real(v) => (real, reals(v)),
            Values::Int(v) => ("Int32", ints(&mut v.iter().map(|&x| x as i64), 4)),
            Values::UInt(v) => ("UInt32", ints(&mut v.iter().map(|&x| x as i64), 4)),
        };
        all.push((ty, a.name.clone(), a.components, b, t));
    }
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\"?>\n");
    s.push_str("<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<UnstructuredGrid>\n");
    let _ = writeln!(
        s,
        "<FieldData><DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{time_s:e}</DataArray></FieldData>"
    );
    let _ = writeln!(s, "<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">");
    let mut offset = 0usize;
    let mut tag = |s: &mut String, k: usize| {
        let (ty, name, comps, bytes, text) = &all[k];
        let _ = write!(
            s,
            "<DataArray type=\"{ty}\" Name=\"{name}\" NumberOfComponents=\"{comps}\""
        );
        match format.encoding {
            Encoding::Binary => {
                let _ = writeln!(s, " format=\"appended\" offset=\"{offset}\"/>");
                offset += 8 + bytes.len();
            }
            Encoding::Ascii => {
                let _ = writeln!(s, " format=\"ascii\">\n{text}\n</DataArray>");
            }
        }
    };
    s.push_str("<Points>\n");
    tag(&mut s, 0);
    s.push_str("</Points>\n<Cells>\n");
    for k in 1..4 {
        tag(&mut s, k);
    }
    s.push_str("</Cells>\n<PointData>\n");
    for k in 4..all.len() {
        tag(&mut s, k);
    }
    s.push_str("</PointData>\n</Piece>\n</UnstructuredGrid>\n");
    let mut out = s.into_bytes();
    if format.encoding == Encoding::Binary {
        out.extend_from_slice(b"<AppendedData encoding=\"raw\">\n_");
        for (_, _, _, bytes, _) in &all {
            out.extend_from_slice(&(bytes.len() as u64).to_le_bytes());
            out.extend_from_slice(bytes);
        }
        out.extend_from_slice(b"\n</AppendedData>\n");
    }
    out.extend_from_slice(b"</VTKFile>\n");
    out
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
