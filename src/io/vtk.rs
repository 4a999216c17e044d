//! VTK XML unstructured grids (`.vtu`, ASCII) of the particles, one vertex cell per particle, and a
//! ParaView collection (`.pvd`) that lists the frames with their times. Format: "VTK File Formats",
//! Kitware, VTK User's Guide 11th ed., the XML `UnstructuredGrid` and `Collection` types.

use std::fmt::Write;

use crate::particles::{DROP_KIND_CODE, Drop, Particles};

/// The `.vtu` text of a frame. Points are written in 3D (zeros pad lower dimensions), with the point
/// fields `velocity` (m/s, 3 components), `density` (kg/m³), `pressure` (Pa), `temperature` (°C),
/// `humidity` (% RH), `liquid_mass` (kg, drops only), `kind` (0 air, 1 solid, 2 drop) and `id`.
/// Drops follow the particles as extra points (zero velocity, density and pressure; the
/// temperature of nothing: NaN is avoided, 0 is written).
pub fn frame<const D: usize>(p: &Particles<D>, drops: &[Drop<D>], time_s: f64) -> String {
    let np = p.len();
    let n = np + drops.len();
    let mut s = String::with_capacity(n * 160 + 2048);
    let pad3 = |v: &nalgebra::SVector<f64, D>| -> [f64; 3] {
        let mut out = [0.0; 3];
        for k in 0..D.min(3) {
            out[k] = v[k];
        }
        out
    };
    s.push_str("<?xml version=\"1.0\"?>\n");
    s.push_str("<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n");
    s.push_str("<UnstructuredGrid>\n");
    let _ = writeln!(
        s,
        "<FieldData><DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{time_s:e}</DataArray></FieldData>"
    );
    let _ = writeln!(s, "<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">");
    s.push_str(
        "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n",
    );
    for x in p.position.iter().chain(drops.iter().map(|d| &d.position)) {
        let [a, b, c] = pad3(x);
        let _ = writeln!(s, "{a:e} {b:e} {c:e}");
    }
    s.push_str("</DataArray>\n</Points>\n<Cells>\n");
    s.push_str("<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
    for i in 0..n {
        let _ = write!(s, "{i} ");
    }
    s.push_str("\n</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    for i in 0..n {
        let _ = write!(s, "{} ", i + 1);
    }
    s.push_str("\n</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
    for _ in 0..n {
        s.push_str("1 "); // VTK_VERTEX
    }
    s.push_str("\n</DataArray>\n</Cells>\n");
    s.push_str("<PointData Scalars=\"temperature\" Vectors=\"velocity\">\n");
    s.push_str("<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n");
    for v in &p.velocity {
        let [a, b, c] = pad3(v);
        let _ = writeln!(s, "{a:e} {b:e} {c:e}");
    }
    for _ in drops {
        s.push_str("0e0 0e0 0e0\n");
    }
    s.push_str("</DataArray>\n");
    let zeros = vec![0.0; np];
    let drop_zeros = vec![0.0; drops.len()];
    let drop_mass: Vec<f64> = drops.iter().map(|d| d.mass).collect();
    for (name, values, tail) in [
        ("density", &p.density, &drop_zeros),
        ("pressure", &p.pressure, &drop_zeros),
        ("temperature", &p.temperature, &drop_zeros),
        ("humidity", &p.humidity, &drop_zeros),
        ("liquid_mass", &zeros, &drop_mass),
    ] {
        let _ = writeln!(
            s,
            "<DataArray type=\"Float64\" Name=\"{name}\" format=\"ascii\">"
        );
        for v in values.iter().chain(tail.iter()) {
            let _ = writeln!(s, "{v:e}");
        }
        s.push_str("</DataArray>\n");
    }
    s.push_str("<DataArray type=\"Int32\" Name=\"kind\" format=\"ascii\">\n");
    for k in &p.kind {
        let _ = write!(s, "{} ", k.code());
    }
    for _ in drops {
        let _ = write!(s, "{DROP_KIND_CODE} ");
    }
    s.push_str("\n</DataArray>\n<DataArray type=\"UInt32\" Name=\"id\" format=\"ascii\">\n");
    for id in &p.id {
        let _ = write!(s, "{id} ");
    }
    for d in drops {
        let _ = write!(s, "{} ", d.on_solid);
    }
    s.push_str("\n</DataArray>\n</PointData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    s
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
