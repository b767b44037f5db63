//! `chairlift-perception segment` end to end: JSON keys, output file, and bad
//! input giving one clear error, a non-zero exit and no output file.

use std::path::PathBuf;
use std::process::Command;

use geometry::PointCloud;
use nalgebra::Point3;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_chairlift-perception"))
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("chairlift-segment-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn floor() -> Vec<Point3<f64>> {
    (0..150 * 150).map(|i| Point3::new((i % 150) as f64 * 0.01 - 0.75, (i / 150) as f64 * 0.01 - 0.75, 0.0)).collect()
}

fn pillar() -> Vec<Point3<f64>> {
    let mut v = Vec::new();
    for k in 0..80 {
        for i in 0..20 {
            let x = i as f64 * 0.01 - 0.1;
            v.push(Point3::new(x, -0.1, k as f64 * 0.01));
            v.push(Point3::new(x, 0.1, k as f64 * 0.01));
            v.push(Point3::new(-0.1, x, k as f64 * 0.01));
            v.push(Point3::new(0.1, x, k as f64 * 0.01));
        }
    }
    v
}

fn write(dir: &std::path::Path, name: &str, points: Vec<Point3<f64>>) -> PathBuf {
    let p = dir.join(name);
    geometry::cloud_io::write_ply(&p, &PointCloud { points, normals: None }).unwrap();
    p
}

#[test]
fn segments_and_reports_every_stage() {
    let d = scratch("ok");
    let a = write(&d, "cam0.ply", floor());
    let b = write(&d, "cam1.ply", pillar());
    let out = d.join("object.ply");
    let o = bin().arg("segment").arg(&a).arg(&b).arg("--out").arg(&out).arg("--json").output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for k in ["merged", "voxel", "outliers", "ground", "cluster"] {
        assert!(j["points"][k].as_u64().is_some(), "points.{k} missing: {j}");
    }
    for k in ["merge", "voxel", "outliers", "ground", "cluster", "normals", "total"] {
        assert!(j["ms"][k].as_f64().is_some(), "ms.{k} missing");
    }
    let obj = geometry::cloud_io::read_ply(&out).unwrap();
    assert_eq!(obj.points.len() as u64, j["points"]["cluster"].as_u64().unwrap());
    assert!(obj.normals.is_some());
    assert!(obj.points.iter().all(|p| p.z > 0.03 && p.x.abs() < 0.11 && p.y.abs() < 0.11));
    // a config file key and a flag that overrides it
    let cfg = d.join("seg.json");
    std::fs::write(&cfg, r#"{"cluster_min_points": 100000}"#).unwrap();
    let o = bin().arg("segment").arg(&a).arg(&b).arg("--out").arg(&out).arg("--config").arg(&cfg).output().unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("no cluster"));
    let o = bin()
        .args(["segment"]).arg(&a).arg(&b).arg("--out").arg(&out)
        .arg("--config").arg(&cfg).args(["--cluster-min-points", "250", "--json"])
        .output()
        .unwrap();
    assert!(o.status.success());
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn bad_input_is_one_clear_error_and_no_output() {
    let d = scratch("bad");
    let a = write(&d, "cam0.ply", floor());
    let out = d.join("object.ply");
    let run = |args: &[&std::ffi::OsStr]| {
        let o = bin().arg("segment").args(args).arg("--out").arg(&out).output().unwrap();
        assert!(!o.status.success());
        assert!(!out.exists(), "partial output written");
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let missing = d.join("nope.ply");
    let e = run(&[a.as_os_str(), missing.as_os_str()]);
    assert!(e.contains("nope.ply"), "{e}");
    // floor only: nothing to segment
    let e = run(&[a.as_os_str()]);
    assert!(e.contains("no cluster"), "{e}");
    // not a PLY
    let junk = d.join("cam1.ply");
    std::fs::write(&junk, "hello").unwrap();
    let e = run(&[a.as_os_str(), junk.as_os_str()]);
    assert!(e.contains("cam1.ply"), "{e}");
    // nonsense parameter and unknown config key
    let e = run(&[a.as_os_str(), "--voxel-size=-1".as_ref()]);
    assert!(e.contains("voxel_size"), "{e}");
    let cfg = d.join("c.json");
    std::fs::write(&cfg, r#"{"voxel_sise": 0.02}"#).unwrap();
    let e = run(&[a.as_os_str(), "--config".as_ref(), cfg.as_os_str()]);
    assert!(e.contains("c.json"), "{e}");
    assert_eq!(e.trim().lines().count(), 1, "one line: {e}");
    std::fs::remove_dir_all(&d).unwrap();
}
