//! ParaView outputs: a `.vtu` parsed back with an independent XML parser (roxmltree)
//! holds one vertex cell per point and every array under its name with its values bit
//! for bit; a `.pvd` lists its snapshots and times after every addition.

use backfill_creep::io::output::vtu::{PvdWriter, VtuWriter, write_balls_vtu};
use base64::Engine as _;
use base64::engine::general_purpose::STANDARD as BASE64;
use glam::DVec3;
use std::path::PathBuf;

mod common;

fn tmp(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("io_vtu");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// A parsed `DataArray`: attributes and decoded payload bytes.
struct Parsed {
    name: Option<String>,
    vtk_type: String,
    components: usize,
    bytes: Vec<u8>,
}

fn decode(node: roxmltree::Node) -> Parsed {
    assert_eq!(node.attribute("format"), Some("binary"));
    let raw = BASE64
        .decode(node.text().unwrap_or("").trim())
        .expect("payload is base64");
    let (head, bytes) = raw.split_at(8);
    let count = u64::from_le_bytes(head.try_into().unwrap());
    assert_eq!(count as usize, bytes.len(), "UInt64 header = byte count");
    Parsed {
        name: node.attribute("Name").map(str::to_string),
        vtk_type: node.attribute("type").unwrap().to_string(),
        components: node
            .attribute("NumberOfComponents")
            .unwrap()
            .parse()
            .unwrap(),
        bytes: bytes.to_vec(),
    }
}

/// Little-endian values of `N` bytes each.
fn le<T, const N: usize>(b: &[u8], from: fn([u8; N]) -> T) -> Vec<T> {
    b.chunks_exact(N)
        .map(|c| from(c.try_into().unwrap()))
        .collect()
}

fn f64s(b: &[u8]) -> Vec<u64> {
    // Compared as bit patterns, so NaN and -0.0 must come back exactly too.
    le(b, f64::from_le_bytes)
        .iter()
        .map(|x| x.to_bits())
        .collect()
}

fn i64s(b: &[u8]) -> Vec<i64> {
    le(b, i64::from_le_bytes)
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn vec_bits(v: &[DVec3]) -> Vec<u64> {
    v.iter()
        .flat_map(|p| p.to_array())
        .map(f64::to_bits)
        .collect()
}

/// Everything a test needs from a written `.vtu`.
struct Vtu {
    points: usize,
    cells: usize,
    point_data: Vec<Parsed>,
    coords: Parsed,
    connectivity: Vec<i64>,
    offsets: Vec<i64>,
    types: Vec<u8>,
}

fn read_vtu(path: &std::path::Path) -> Vtu {
    let text = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&text).expect("well-formed XML");
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "VTKFile");
    assert_eq!(root.attribute("type"), Some("UnstructuredGrid"));
    assert_eq!(root.attribute("byte_order"), Some("LittleEndian"));
    assert_eq!(root.attribute("header_type"), Some("UInt64"));
    let piece = doc.descendants().find(|n| n.has_tag_name("Piece")).unwrap();
    let arrays_of = |tag: &str| -> Vec<Parsed> {
        let parent = piece.children().find(|n| n.has_tag_name(tag)).unwrap();
        parent
            .children()
            .filter(|n| n.has_tag_name("DataArray"))
            .map(decode)
            .collect()
    };
    let mut cells = arrays_of("Cells");
    let cell = |name: &str, cells: &mut Vec<Parsed>| {
        let i = cells
            .iter()
            .position(|a| a.name.as_deref() == Some(name))
            .unwrap();
        cells.remove(i)
    };
    let conn = cell("connectivity", &mut cells);
    let offs = cell("offsets", &mut cells);
    let types = cell("types", &mut cells);
    assert_eq!(
        (conn.vtk_type.as_str(), offs.vtk_type.as_str()),
        ("Int64", "Int64")
    );
    assert_eq!(types.vtk_type, "UInt8");
    let mut pts = arrays_of("Points");
    assert_eq!(pts.len(), 1);
    let coords = pts.remove(0);
    assert_eq!(
        (coords.vtk_type.as_str(), coords.components),
        ("Float64", 3)
    );
    Vtu {
        points: piece.attribute("NumberOfPoints").unwrap().parse().unwrap(),
        cells: piece.attribute("NumberOfCells").unwrap().parse().unwrap(),
        point_data: arrays_of("PointData"),
        coords,
        connectivity: i64s(&conn.bytes),
        offsets: i64s(&offs.bytes),
        types: types.bytes,
    }
}

#[test]
fn vtu_arrays_round_trip_bit_for_bit() {
    let points = [
        DVec3::new(0.0, -0.0, 1.0),
        DVec3::new(0.1, 1e-300, -2.5e300),
        DVec3::new(f64::MIN_POSITIVE / 3.0, 1.0 / 3.0, std::f64::consts::PI),
    ];
    let f = [0.1 + 0.2, f64::NAN, -f64::INFINITY];
    let u = [0, 7, u32::MAX];
    let i = [-1, i32::MIN, i32::MAX];
    let l = [-1, i64::MIN, 42];
    let ids = [1, u64::MAX, 3];
    let v = [
        DVec3::X * 1e-17,
        DVec3::new(f64::INFINITY, 2.0, -3.0),
        DVec3::ZERO,
    ];
    let path = tmp("arrays.vtu");
    let write = || -> backfill_creep::Result<()> {
        VtuWriter::new(&points)
            .scalar_f64("a & <b>", &f)?
            .scalar_u32("u", &u)?
            .scalar_i32("i", &i)?
            .scalar_i64("l", &l)?
            .scalar_u64("id", &ids)?
            .vector("v", &v)?
            .write(&path)
    };
    write().unwrap();
    let vtu = read_vtu(&path);
    assert_eq!((vtu.points, vtu.cells), (3, 3));
    assert_eq!(vtu.connectivity, [0, 1, 2]);
    assert_eq!(vtu.offsets, [1, 2, 3]);
    assert_eq!(vtu.types, [1, 1, 1], "VTK_VERTEX");
    assert_eq!(f64s(&vtu.coords.bytes), vec_bits(&points));
    let names: Vec<_> = vtu
        .point_data
        .iter()
        .map(|a| a.name.clone().unwrap())
        .collect();
    assert_eq!(names, ["a & <b>", "u", "i", "l", "id", "v"]);
    let types: Vec<_> = vtu
        .point_data
        .iter()
        .map(|a| (a.vtk_type.as_str(), a.components))
        .collect();
    assert_eq!(
        types,
        [
            ("Float64", 1),
            ("UInt32", 1),
            ("Int32", 1),
            ("Int64", 1),
            ("UInt64", 1),
            ("Float64", 3)
        ]
    );
    let pd = &vtu.point_data;
    assert_eq!(f64s(&pd[0].bytes), bits(&f));
    let u_back = le(&pd[1].bytes, u32::from_le_bytes);
    assert_eq!(u_back, u);
    let i_back = le(&pd[2].bytes, i32::from_le_bytes);
    assert_eq!(i_back, i);
    assert_eq!(i64s(&pd[3].bytes), l);
    let id_back = le(&pd[4].bytes, u64::from_le_bytes);
    assert_eq!(id_back, ids);
    assert_eq!(f64s(&pd[5].bytes), vec_bits(&v));
}

#[test]
fn an_empty_vtu_is_valid() {
    let path = tmp("empty.vtu");
    VtuWriter::new(&[])
        .scalar_f64("r", &[])
        .unwrap()
        .write(&path)
        .unwrap();
    let vtu = read_vtu(&path);
    assert_eq!((vtu.points, vtu.cells), (0, 0));
    assert!(vtu.connectivity.is_empty() && vtu.types.is_empty());
    assert!(vtu.point_data[0].bytes.is_empty());
}

#[test]
fn wrong_lengths_and_duplicate_names_are_rejected() {
    let w = VtuWriter::new(&[DVec3::ZERO, DVec3::X]);
    let e = w.clone().scalar_f64("r", &[1.0]).unwrap_err().to_string();
    assert!(
        e.contains("`r`") && e.contains("1 values for 2 points"),
        "{e}"
    );
    let e = w
        .clone()
        .vector("v", &[DVec3::ZERO; 3])
        .unwrap_err()
        .to_string();
    assert!(e.contains("3 values for 2 points"), "{e}");
    let e = w
        .scalar_u32("m", &[1, 2])
        .unwrap()
        .scalar_i32("m", &[1, 2])
        .unwrap_err()
        .to_string();
    assert!(e.contains("duplicate"), "{e}");
}

#[test]
fn balls_vtu_holds_the_ball_state() {
    let mut world = common::example("box.toml").world;
    world.prepare().unwrap();
    for _ in 0..50 {
        world.cycle().unwrap();
    }
    let b = &world.balls;
    assert!(b.vel.iter().any(|v| *v != DVec3::ZERO) && b.disp.iter().any(|d| *d != DVec3::ZERO));
    let rock: Vec<i64> = (0..b.len() as i64).map(|k| k % 3 - 1).collect();

    let path = tmp("balls.vtu");
    write_balls_vtu(&path, &world, Some(&rock)).unwrap();
    let vtu = read_vtu(&path);
    assert_eq!(vtu.points, b.len());
    assert_eq!(f64s(&vtu.coords.bytes), vec_bits(&b.pos));
    let by = |name: &str| {
        vtu.point_data
            .iter()
            .find(|a| a.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("no array {name}"))
    };
    let names: Vec<_> = vtu
        .point_data
        .iter()
        .map(|a| a.name.clone().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "id",
            "radius",
            "material",
            "rock",
            "velocity",
            "displacement"
        ]
    );
    let ids = le(&by("id").bytes, u64::from_le_bytes);
    assert_eq!(ids, b.id);
    assert_eq!(f64s(&by("radius").bytes), bits(&b.radius));
    let mats = le(&by("material").bytes, u32::from_le_bytes);
    assert_eq!(mats, b.material);
    assert_eq!(i64s(&by("rock").bytes), rock);
    assert_eq!(f64s(&by("velocity").bytes), vec_bits(&b.vel));
    assert_eq!(f64s(&by("displacement").bytes), vec_bits(&b.disp));

    // Without rock ids there is no rock array; a wrong-length one is an error.
    write_balls_vtu(&path, &world, None).unwrap();
    assert!(
        read_vtu(&path)
            .point_data
            .iter()
            .all(|a| a.name.as_deref() != Some("rock"))
    );
    assert!(write_balls_vtu(&path, &world, Some(&rock[1..])).is_err());
}

fn read_pvd(path: &std::path::Path) -> Vec<(f64, String)> {
    let text = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&text).expect("well-formed XML");
    assert_eq!(doc.root_element().attribute("type"), Some("Collection"));
    let coll = doc
        .root_element()
        .children()
        .find(|n| n.has_tag_name("Collection"))
        .unwrap();
    coll.children()
        .filter(|n| n.has_tag_name("DataSet"))
        .map(|n| {
            (
                n.attribute("timestep").unwrap().parse().unwrap(),
                n.attribute("file").unwrap().to_string(),
            )
        })
        .collect()
}

#[test]
fn pvd_is_a_valid_index_after_every_snapshot() {
    let path = tmp("run.pvd");
    let mut pvd = PvdWriter::create(&path).unwrap();
    assert!(read_pvd(&path).is_empty(), "valid while empty");
    let times = [0.0, 0.1 + 0.2, 1.0 / 3.0 * 1e-7, 2.5e6];
    let mut want = Vec::new();
    for (k, t) in times.iter().enumerate() {
        let file = format!("snap & {k:03}.vtu");
        VtuWriter::new(&[DVec3::splat(*t)])
            .write(&tmp(&file))
            .unwrap();
        pvd.add(*t, file.as_ref()).unwrap();
        want.push((*t, file));
        let got = read_pvd(&path);
        assert_eq!(got.len(), k + 1);
        for ((tg, fg), (tw, fw)) in got.iter().zip(&want) {
            assert_eq!(tg.to_bits(), tw.to_bits(), "time round-trips exactly");
            assert_eq!(fg, fw);
            assert!(path.parent().unwrap().join(fg).exists());
        }
    }
    assert_eq!(pvd.entries(), want.as_slice());
    assert!(pvd.add(f64::NAN, "x.vtu".as_ref()).is_err());
    assert_eq!(
        read_pvd(&path).len(),
        times.len(),
        "a rejected add leaves the index"
    );
}
