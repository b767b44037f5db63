//! Point cloud files: round trips and bad inputs.

use geometry::cloud_io::{read_cloud, read_ply, read_xyz, write_cloud, write_ply, write_ply_ascii, write_xyz, CloudError};
use geometry::sampling::sample_surface;
use geometry::chair::{Chair, ChairKind};
use geometry::PointCloud;
use std::path::Path;

fn cloud(with_normals: bool) -> PointCloud {
    let mut c = sample_surface(&Chair::generate(ChairKind::Arched, 2).mesh(), 300, 5);
    if !with_normals {
        c.normals = None;
    }
    c
}

fn close(a: &PointCloud, b: &PointCloud, tol: f64) {
    assert_eq!(a.points.len(), b.points.len());
    for (p, q) in a.points.iter().zip(&b.points) {
        assert!((p - q).norm() <= tol, "{p:?} vs {q:?}");
    }
    assert_eq!(a.normals.is_some(), b.normals.is_some());
    if let (Some(x), Some(y)) = (&a.normals, &b.normals) {
        for (n, m) in x.iter().zip(y) {
            assert!((n - m).norm() <= tol.max(1e-12));
        }
    }
}

#[test]
fn round_trips() {
    let d = tempfile::tempdir().unwrap();
    for normals in [true, false] {
        let c = cloud(normals);
        let p = d.path().join(format!("b{normals}.ply"));
        write_ply(&p, &c).unwrap();
        close(&c, &read_ply(&p).unwrap(), 0.0); // binary doubles: exact
        let p = d.path().join(format!("a{normals}.ply"));
        write_ply_ascii(&p, &c).unwrap();
        close(&c, &read_ply(&p).unwrap(), 1e-15); // shortest round-trip decimal
        let p = d.path().join(format!("x{normals}.xyz"));
        write_xyz(&p, &c).unwrap();
        close(&c, &read_xyz(&p).unwrap(), 1e-15);
        let p = d.path().join(format!("c{normals}.ply"));
        write_cloud(&p, &c).unwrap();
        close(&c, &read_cloud(&p).unwrap(), 0.0);
    }
}

#[test]
fn foreign_ply_float_and_normals_renormalised() {
    let d = tempfile::tempdir().unwrap();
    let text = "ply\nformat ascii 1.0\ncomment from elsewhere\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n\
property float nx\nproperty float ny\nproperty float nz\nproperty uchar red\nend_header\n0 0 0 0 0 2 255\n1 2 3 3 0 4 0\n";
    let p = d.path().join("f.ply");
    std::fs::write(&p, text).unwrap();
    let c = read_ply(&p).unwrap();
    let n = c.normals.unwrap();
    assert!((n[0] - nalgebra::Vector3::z()).norm() < 1e-12);
    assert!((n[1] - nalgebra::Vector3::new(0.6, 0.0, 0.8)).norm() < 1e-7);
    // XYZ with commas, comments and blank lines.
    let p = d.path().join("c.xyz");
    std::fs::write(&p, "# header\n0,0,0\n\n1, 2, 3 # trailing\n").unwrap();
    assert_eq!(read_xyz(&p).unwrap().points.len(), 2);
}

fn err(path: &Path, text: &str, read: fn(&Path) -> Result<PointCloud, CloudError>) -> String {
    std::fs::write(path, text).unwrap();
    let e = read(path).expect_err(&path.display().to_string()).to_string();
    assert!(e.contains(&path.display().to_string()), "does not name the file: {e}");
    e
}

#[test]
fn bad_clouds() {
    let d = tempfile::tempdir().unwrap();
    let x = |n: &str| d.path().join(n);
    let rx: fn(&Path) -> Result<PointCloud, CloudError> = |p| read_xyz(p);
    let rp: fn(&Path) -> Result<PointCloud, CloudError> = |p| read_ply(p);
    assert!(err(&x("e.xyz"), "", rx).contains("empty"));
    assert!(err(&x("e2.xyz"), "# only a comment\n", rx).contains("empty"));
    assert!(err(&x("nan.xyz"), "0 0 0\nnan 1 2\n", rx).contains("point 1"));
    assert!(err(&x("word.xyz"), "0 0 zero\n", rx).contains("not a number"));
    assert!(err(&x("cols.xyz"), "0 0 0\n0 0 0 1 0 0\n", rx).contains("earlier lines"));
    assert!(err(&x("four.xyz"), "0 0 0 0\n", rx).contains("expected 3 or 6"));
    assert!(err(&x("zero.xyz"), "0 0 0 0 0 0\n", rx).contains("normal"));
    let hdr = "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
    assert!(err(&x("e.ply"), hdr, rp).contains("empty"));
    assert!(err(&x("g.ply"), "garbage\n", rp).contains("not a valid PLY"));
    let trunc = "ply\nformat binary_little_endian 1.0\nelement vertex 10\nproperty double x\nproperty double y\nproperty double z\nend_header\n\x01\x02";
    assert!(err(&x("t.ply"), trunc, rp).contains("not a valid PLY"));
    let noxyz = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float a\nend_header\n1\n";
    assert!(err(&x("n.ply"), noxyz, rp).contains("x, y, z"));
    let missing = read_ply(x("nope.ply")).unwrap_err();
    assert!(matches!(missing, CloudError::Io { .. }));
    // Writing a cloud with a wrong number of normals is refused, and leaves nothing.
    let mut c = cloud(true);
    c.normals.as_mut().unwrap().pop();
    assert!(matches!(write_ply(x("bad.ply"), &c), Err(CloudError::NormalCount { .. })));
    assert!(!x("bad.ply").exists());
}
