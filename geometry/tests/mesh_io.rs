//! Mesh files: round trips of every format, cleaning, and every bad input.

use geometry::chair::{Chair, ChairKind};
use geometry::mesh::{LoadOptions, MeshError};
use geometry::TriMesh;
use std::path::{Path, PathBuf};

fn dir() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// A unit-ish cube in metres (0.5 m side), outward winding, as OBJ text.
const CUBE_OBJ: &str = "v 0 0 0\nv 0.5 0 0\nv 0 0.5 0\nv 0.5 0.5 0\nv 0 0 0.5\nv 0.5 0 0.5\nv 0 0.5 0.5\nv 0.5 0.5 0.5\n\
f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";

fn same_shape(a: &TriMesh, b: &TriMesh) {
    assert_eq!(a.triangles.len(), b.triangles.len());
    assert!((a.area() - b.area()).abs() < 1e-9 * a.area());
    assert!((a.signed_volume() - b.signed_volume()).abs() < 1e-9);
    let (la, ha) = a.aabb();
    let (lb, hb) = b.aabb();
    assert!((la - lb).norm() < 1e-9 && (ha - hb).norm() < 1e-9);
}

#[test]
fn obj_and_ply_round_trip_a_chair() {
    let d = dir();
    let m = Chair::generate(ChairKind::Ladder, 4).mesh();
    for ext in ["obj", "ply", "OBJ"] {
        let p = d.path().join(format!("chair.{ext}"));
        m.save(&p).unwrap();
        let back = TriMesh::load(&p).unwrap();
        same_shape(&m, &back);
    }
}

#[test]
fn obj_polygons_and_negative_indices() {
    let d = dir();
    let m = TriMesh::load(write(d.path(), "cube.obj", CUBE_OBJ)).unwrap();
    assert_eq!((m.vertices.len(), m.triangles.len()), (8, 12));
    assert!((m.signed_volume() - 0.125).abs() < 1e-12);
    // Relative (negative) indices and two objects.
    let rel = "o a\nv 0 0 0\nv 0.5 0 0\nv 0 0.5 0\nf -3 -2 -1\no b\nv 0 0 0.5\nv 0.5 0 0.5\nv 0 0.5 0.5\nf 4 5 6\n";
    let m = TriMesh::load(write(d.path(), "rel.obj", rel)).unwrap();
    assert_eq!(m.triangles.len(), 2);
    assert!((m.area() - 0.25).abs() < 1e-12);
}

fn cube_triangles() -> Vec<[[f32; 3]; 3]> {
    let m = TriMesh::load(write(dir().path(), "c.obj", CUBE_OBJ)).unwrap();
    (0..m.triangles.len())
        .map(|t| m.triangle(t).map(|p| [p.x as f32, p.y as f32, p.z as f32]))
        .collect()
}

#[test]
fn stl_binary_and_ascii_are_read_and_welded() {
    let d = dir();
    let tris = cube_triangles();
    // Binary, written by stl_io: a triangle soup (36 corners).
    let p = d.path().join("cube.stl");
    let soup: Vec<stl_io::Triangle> = tris
        .iter()
        .map(|t| stl_io::Triangle { normal: stl_io::Normal::new([0.0, 0.0, 0.0]), vertices: t.map(stl_io::Vertex::new) })
        .collect();
    let mut f = std::fs::File::create(&p).unwrap();
    stl_io::write_stl(&mut f, soup.iter()).unwrap();
    drop(f);
    let (m, report) = TriMesh::load_with(&p, &LoadOptions::default()).unwrap();
    assert_eq!((m.vertices.len(), m.triangles.len()), (8, 12), "{report:?}");
    assert!((m.signed_volume() - 0.125).abs() < 1e-6);
    // ASCII.
    let mut text = String::from("solid cube\n");
    for t in &tris {
        text += "facet normal 0 0 0\nouter loop\n";
        for v in t {
            text += &format!("vertex {} {} {}\n", v[0], v[1], v[2]);
        }
        text += "endloop\nendfacet\n";
    }
    text += "endsolid cube\n";
    let m = TriMesh::load(write(d.path(), "ascii.stl", &text)).unwrap();
    assert_eq!((m.vertices.len(), m.triangles.len()), (8, 12));
}

#[test]
fn ply_ascii_with_polygons() {
    let d = dir();
    let text = "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n\
element face 6\nproperty list uchar int vertex_indices\nend_header\n\
0 0 0\n0.5 0 0\n0 0.5 0\n0.5 0.5 0\n0 0 0.5\n0.5 0 0.5\n0 0.5 0.5\n0.5 0.5 0.5\n\
4 0 2 3 1\n4 4 5 7 6\n4 0 1 5 4\n4 2 6 7 3\n4 0 4 6 2\n4 1 3 7 5\n";
    let m = TriMesh::load(write(d.path(), "cube.ply", text)).unwrap();
    assert_eq!(m.triangles.len(), 12);
    assert!((m.signed_volume() - 0.125).abs() < 1e-7);
}

#[test]
fn duplicate_vertices_and_faces_listed_twice_with_both_windings() {
    let d = dir();
    // Every face listed twice, once reversed; every vertex listed twice.
    let mut text = String::new();
    for line in CUBE_OBJ.lines().filter(|l| l.starts_with('v')) {
        text += &format!("{line}\n{line}\n");
    }
    for line in CUBE_OBJ.lines().filter(|l| l.starts_with('f')) {
        let idx: Vec<usize> = line[2..].split(' ').map(|s| s.parse().unwrap()).collect();
        let fwd: Vec<String> = idx.iter().map(|i| (2 * i - 1).to_string()).collect();
        let rev: Vec<String> = idx.iter().rev().map(|i| (2 * i).to_string()).collect();
        text += &format!("f {}\nf {}\n", fwd.join(" "), rev.join(" "));
    }
    let (m, r) = TriMesh::load_with(write(d.path(), "twice.obj", &text), &LoadOptions::default()).unwrap();
    assert_eq!((m.vertices.len(), m.triangles.len()), (8, 12));
    assert_eq!((r.welded_vertices, r.duplicate_faces), (8, 6)); // six quads listed twice
}

fn load_err(dir: &Path, name: &str, text: &str) -> (MeshError, String) {
    let p = write(dir, name, text);
    let e = TriMesh::load(&p).expect_err(name);
    let msg = e.to_string();
    assert!(msg.contains(&p.display().to_string()), "error does not name the file: {msg}");
    (e, msg)
}

#[test]
fn bad_inputs_give_one_clear_error_naming_the_file() {
    let d = dir();
    let d = d.path();
    // Empty, in each format.
    for name in ["empty.obj", "empty.stl", "empty.ply"] {
        let (e, msg) = load_err(d, name, "");
        assert!(matches!(e, MeshError::Empty { .. } | MeshError::Parse { .. }), "{name}: {msg}");
    }
    let (e, _) = load_err(d, "novert.obj", "# nothing\n");
    assert!(matches!(e, MeshError::Empty { .. }));
    let (e, _) = load_err(d, "nofaces.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
    assert!(matches!(e, MeshError::Empty { .. }));
    // NaN and infinity.
    let (e, msg) = load_err(d, "nan.obj", &CUBE_OBJ.replacen("v 0.5 0 0", "v NaN 0 0", 1));
    assert!(matches!(e, MeshError::NonFinite { .. }), "{msg}");
    let ply_inf = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n\
element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\ninf 0 0\n0 1 0\n3 0 1 2\n";
    let (e, msg) = load_err(d, "inf.ply", ply_inf);
    assert!(matches!(e, MeshError::NonFinite { .. } | MeshError::Parse { .. }), "{msg}");
    // Index out of range.
    let ply_oob = ply_inf.replace("inf 0 0", "1 0 0").replace("3 0 1 2", "3 0 1 7");
    let (e, msg) = load_err(d, "oob.ply", &ply_oob);
    assert!(matches!(e, MeshError::IndexOutOfRange { face: 0, index: 7, vertex_count: 3, .. }), "{msg}");
    let (_, msg) = load_err(d, "oob.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
    assert!(msg.contains("out of"), "{msg}");
    // Degenerate faces: all collinear.
    let (e, msg) = load_err(d, "flat.obj", "v 0 0 0\nv 0.5 0 0\nv 1 0 0\nv 0 0.5 0\nf 1 2 3\nf 1 3 2\nf 2 3 1\nf 1 1 4\n");
    assert!(matches!(e, MeshError::Degenerate { .. }), "{msg}");
    // Sizes: a chair in millimetres, in centimetres, and something tiny.
    let scaled = |s: f64| {
        CUBE_OBJ
            .lines()
            .map(|l| {
                if let Some(rest) = l.strip_prefix("v ") {
                    let v: Vec<String> = rest.split(' ').map(|x| (x.parse::<f64>().unwrap() * s).to_string()).collect();
                    format!("v {}\n", v.join(" "))
                } else {
                    format!("{l}\n")
                }
            })
            .collect::<String>()
    };
    let (e, msg) = load_err(d, "mm.obj", &scaled(1800.0)); // 900 units tall
    assert!(matches!(e, MeshError::ImplausibleSize { .. }) && msg.contains("millimetres"), "{msg}");
    let (_, msg) = load_err(d, "cm.obj", &scaled(180.0));
    assert!(msg.contains("centimetres"), "{msg}");
    let (_, msg) = load_err(d, "tiny.obj", &scaled(0.01));
    assert!(msg.contains("too small"), "{msg}");
    // The size check can be turned off for meshes that are not chairs.
    assert!(TriMesh::load_with(d.join("mm.obj"), &LoadOptions::any_size()).is_ok());
    // Garbage and foreign files.
    let (e, msg) = load_err(d, "garbage.ply", "this is not a ply file\n");
    assert!(matches!(e, MeshError::Parse { .. }), "{msg}");
    let (e, msg) = load_err(d, "trunc.stl", "\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\x05\0\0\0abc");
    assert!(matches!(e, MeshError::Parse { .. } | MeshError::Empty { .. }), "{msg}");
    let (e, _) = load_err(d, "mesh.dae", "<COLLADA/>");
    assert!(matches!(e, MeshError::UnsupportedFormat { .. }));
    // Missing file.
    let e = TriMesh::load(d.join("missing.obj")).unwrap_err();
    assert!(matches!(e, MeshError::Io { .. }) && e.to_string().contains("missing.obj"));
}

#[test]
fn a_few_degenerate_faces_are_dropped() {
    let d = dir();
    let mut text = CUBE_OBJ.to_string();
    // 40 good faces would be needed to hide one at 5 %; the cube has 12, so use a
    // chair mesh plus one zero-area face.
    let m = Chair::generate(ChairKind::Desk, 0).mesh();
    let p = d.path().join("desk.obj");
    m.save(&p).unwrap();
    text.clear();
    text += &std::fs::read_to_string(&p).unwrap();
    text += "f 1 1 2\n";
    let (back, r) = TriMesh::load_with(write(d.path(), "desk2.obj", &text), &LoadOptions::default()).unwrap();
    assert_eq!(r.degenerate_faces, 1);
    assert_eq!(back.triangles.len(), m.triangles.len());
}

#[test]
fn saving_is_atomic_and_checked() {
    let d = dir();
    let m = Chair::generate(ChairKind::Stool, 0).mesh();
    let e = m.save(d.path().join("x.stl")).unwrap_err();
    assert!(matches!(e, MeshError::UnsupportedFormat { write: true, .. }));
    let e = m.save(d.path().join("no/such/dir/x.obj")).unwrap_err();
    assert!(matches!(e, MeshError::Io { .. }));
    m.save(d.path().join("ok.ply")).unwrap();
    let names: Vec<_> = std::fs::read_dir(d.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names.len(), 1, "temporary files left: {names:?}");
}

#[test]
fn validated_in_memory_mesh() {
    let bad = TriMesh::new(vec![nalgebra::Point3::new(0.0, 0.0, 0.0)], vec![[0, 0, 3]]);
    let e = bad.validated("<test>", &LoadOptions::default()).unwrap_err();
    assert!(matches!(e, MeshError::IndexOutOfRange { .. }) && e.to_string().contains("<test>"));
}

#[test]
fn paper_template_can_be_placed_in_the_chair_convention() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/chairs/paper_dining_chair.ply");
    if !p.exists() {
        eprintln!("SKIP: {} not found", p.display());
        return;
    }
    let mut m = TriMesh::load(&p).unwrap();
    let (lo, _) = m.aabb();
    assert!(lo.coords.norm() < 1e-9, "the template's origin is at a corner");
    let shift = m.floor_centring_shift();
    m.translate(&shift);
    let (lo, hi) = m.aabb();
    assert!((lo.x + hi.x).abs() < 1e-9 && (lo.y + hi.y).abs() < 1e-9 && lo.z.abs() < 1e-9);
    assert!((hi.z - 0.93).abs() < 1e-6);
    let up = nalgebra::Isometry3::translation(0.0, 0.0, 1.0);
    assert!((m.transformed(&up).aabb().0.z - 1.0).abs() < 1e-9);
}
