//! The VTU frames read back by a reader written here (the XML header, then each `DataArray` from
//! the appended raw block or the ASCII text): every position and field round-trips exactly in f64
//! binary and ASCII, and to f32 rounding in f32; the drops have their own file. Prints the bytes per
//! particle of each format.

use dewsph::io::vtk::{Encoding, Field, FrameFormat, Real, frame};
use dewsph::scene::Scene;

/// One array as read: its name, type and values (as f64).
struct Read {
    name: String,
    ty: String,
    values: Vec<f64>,
}

fn attr(tag: &str, key: &str) -> Option<String> {
    let start = tag.find(&format!(" {key}=\""))? + key.len() + 3;
    let end = start + tag[start..].find('"')?;
    Some(tag[start..end].to_string())
}

/// A minimal reader of the files `io::vtk` writes.
fn read(bytes: &[u8]) -> Vec<Read> {
    let split = bytes
        .windows(15)
        .position(|w| w == b"<AppendedData e")
        .unwrap_or(bytes.len());
    let header = std::str::from_utf8(&bytes[..split]).expect("an XML header");
    let data = bytes[split..]
        .iter()
        .position(|&b| b == b'_')
        .map(|k| &bytes[split + k + 1..]);
    let mut out = Vec::new();
    // The point set's arrays (the frame's time is a field-data array before the piece).
    let mut rest = &header[header.find("<Piece").expect("a piece")..];
    while let Some(k) = rest.find("<DataArray ") {
        rest = &rest[k..];
        let end = rest.find('>').unwrap();
        let tag = &rest[..end];
        let (name, ty) = (attr(tag, "Name").unwrap(), attr(tag, "type").unwrap());
        let width = match ty.as_str() {
            "Float64" | "Int64" => 8,
            "Float32" | "Int32" | "UInt32" => 4,
            _ => 1,
        };
        let values: Vec<f64> = if let Some(off) = attr(tag, "offset") {
            let block = &data.expect("appended data")[off.parse::<usize>().unwrap()..];
            let len = u64::from_le_bytes(block[..8].try_into().unwrap()) as usize;
            block[8..8 + len]
                .chunks_exact(width)
                .map(|c| match ty.as_str() {
                    "Float64" => f64::from_le_bytes(c.try_into().unwrap()),
                    "Float32" => f32::from_le_bytes(c.try_into().unwrap()) as f64,
                    "Int64" => i64::from_le_bytes(c.try_into().unwrap()) as f64,
                    "Int32" => i32::from_le_bytes(c.try_into().unwrap()) as f64,
                    "UInt32" => u32::from_le_bytes(c.try_into().unwrap()) as f64,
                    _ => c[0] as f64,
                })
                .collect()
        } else {
            let body = &rest[end + 1..rest.find("</DataArray>").unwrap()];
            body.split_whitespace()
                .map(|v| v.parse().unwrap())
                .collect()
        };
        out.push(Read { name, ty, values });
        rest = &rest[end..];
    }
    out
}

#[test]
fn frames_read_back_exactly_in_every_format() {
    let sc = Scene::default_scene();
    let mut p = sc.build::<3>();
    for (i, v) in p.velocity.iter_mut().enumerate() {
        v[0] = 1e-3 * (i as f64).sin();
    }
    let n = p.len() as f64;
    for (encoding, real) in [
        (Encoding::Binary, Real::F64),
        (Encoding::Binary, Real::F32),
        (Encoding::Ascii, Real::F64),
    ] {
        let format = FrameFormat {
            encoding,
            real,
            fields: Field::ALL.to_vec(),
        };
        let bytes = frame(&p, 0.25, &format);
        eprintln!(
            "{encoding:?} {real:?}: {:.1} bytes per particle (every field)",
            bytes.len() as f64 / n
        );
        let arrays = read(&bytes);
        let get = |name: &str| {
            arrays
                .iter()
                .find(|a| a.name == name)
                .unwrap_or_else(|| panic!("{name}"))
        };
        let same = |x: f64, y: f64| match real {
            Real::F64 => x.to_bits() == y.to_bits(),
            Real::F32 => x == (y as f32) as f64,
        };
        let points = &get("Points").values;
        for i in 0..p.len() {
            for k in 0..3 {
                assert!(
                    same(points[3 * i + k], p.position[i][k]),
                    "{encoding:?} {real:?} point {i}"
                );
                assert!(same(get("velocity").values[3 * i + k], p.velocity[i][k]));
            }
            for (name, want) in [
                ("density", p.density[i]),
                ("pressure", p.pressure[i]),
                ("temperature", p.temperature[i]),
                ("humidity", p.humidity[i]),
                ("vapour", p.vapour[i]),
            ] {
                assert!(
                    same(get(name).values[i], want),
                    "{encoding:?} {real:?} {name} of {i}"
                );
            }
            assert_eq!(get("kind").values[i], p.kind[i].code() as f64);
            assert_eq!(get("id").values[i], p.id[i] as f64);
            assert_eq!(get("connectivity").values[i], i as f64);
        }
        assert_eq!(
            get("Points").ty,
            if real == Real::F64 {
                "Float64"
            } else {
                "Float32"
            }
        );
        // 3 + 3 + 5 reals, connectivity and offset (8 bytes each), kind, id (4 each) and the type
        // byte: 113 bytes a particle in f64, 69 in f32, and the header.
        let per = bytes.len() as f64 / n;
        match (encoding, real) {
            (Encoding::Binary, Real::F64) => assert!((113.0..114.0).contains(&per), "{per}"),
            (Encoding::Binary, Real::F32) => assert!((69.0..70.0).contains(&per), "{per}"),
            _ => {}
        }
    }
    // A choice of fields: only those are written.
    let format = FrameFormat {
        fields: vec![Field::Temperature, Field::Id],
        ..FrameFormat::default()
    };
    let names: Vec<String> = read(&frame(&p, 0.0, &format))
        .into_iter()
        .map(|a| a.name)
        .collect();
    assert_eq!(
        names,
        [
            "Points",
            "connectivity",
            "offsets",
            "types",
            "temperature",
            "id"
        ]
    );
}

#[test]
fn a_run_writes_the_drops_in_their_own_file_and_an_output_table_is_checked() {
    let tmp = tempfile::tempdir_in(env!("CARGO_TARGET_TMPDIR")).unwrap();
    let text = format!(
        "{}\n[output]\nformat = \"binary\"\nprecision = \"f32\"\nfields = [\"temperature\", \"velocity\"]\n",
        dewsph::scene::DEFAULT_SCENE
    );
    let sc = Scene::from_str(&text, "with output").unwrap();
    let opts = dewsph::run::RunOptions {
        out_dir: tmp.path().to_path_buf(),
        steps: Some(360),
        checkpoint_every: Some(360),
        ..Default::default()
    };
    dewsph::run::run_scene(&sc, &opts, &mut |_, _| {}).unwrap();
    let particles = read(&std::fs::read(tmp.path().join("frames/00360.vtu")).unwrap());
    let names: Vec<&str> = particles.iter().map(|a| a.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "Points",
            "connectivity",
            "offsets",
            "types",
            "temperature",
            "velocity"
        ]
    );
    assert_eq!(particles[4].ty, "Float32");
    let drops = read(&std::fs::read(tmp.path().join("frames/00360_drops.vtu")).unwrap());
    let mass = &drops.iter().find(|a| a.name == "mass").unwrap().values;
    let radius = &drops.iter().find(|a| a.name == "radius").unwrap().values;
    assert!(!mass.is_empty(), "the default scene has drops by step 360");
    for (m, r) in mass.iter().zip(radius) {
        // A hemisphere of water: m = (2/3) π ρ r³ (the scene's one hemisphere per drop).
        let want = (3.0 * m / (2.0 * std::f64::consts::PI * 1000.0)).cbrt();
        assert!((r - want).abs() <= 1e-6 * want, "radius {r} for mass {m}");
    }
    assert!(tmp.path().join("drops.pvd").exists());
    // The height map as ImageData: one value per cell, u fastest, the state's own numbers (the
    // checkpoint at the same step holds them).
    let vti = std::fs::read(tmp.path().join("heightmap/00360.vti")).unwrap();
    let header = String::from_utf8_lossy(&vti[..400]).into_owned();
    let surface = dewsph::checkpoint::Checkpoint::read(&tmp.path().join(dewsph::checkpoint::FILE))
        .unwrap()
        .surface
        .unwrap();
    let map = read(&vti);
    let height = &map.iter().find(|a| a.name == "height").unwrap().values;
    let mu = &map.iter().find(|a| a.name == "mu").unwrap().values;
    let ids = &map.iter().find(|a| a.name == "drop_id").unwrap().values;
    assert_eq!(height.len(), surface.height.len());
    assert!(
        header.contains("<ImageData WholeExtent=\"0 127 0 255 0 0\""),
        "{header}"
    );
    for c in 0..height.len() {
        // f32 frames: the map's values to f32 rounding; ids exactly.
        assert_eq!(height[c], surface.height[c] as f32 as f64);
        assert_eq!(mu[c], surface.mu[c] as f32 as f64);
        assert_eq!(ids[c], surface.id[c] as f64);
    }
    assert!(
        height.iter().any(|&h| h > 0.0),
        "the mirror has water on it by step 360"
    );
    let bad = format!(
        "{}\n[output]\nfields = [\"id\", \"id\"]\n",
        dewsph::scene::DEFAULT_SCENE
    );
    let err = Scene::from_str(&bad, "bad").unwrap_err().to_string();
    assert!(
        err.contains("output.fields") && err.contains("repeated"),
        "{err}"
    );
}
