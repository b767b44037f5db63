//! `chairlift-sim chair`: output files, JSON, and bad input.

use std::process::Command;

fn sim() -> Command {
    Command::new(env!("CARGO_BIN_EXE_chairlift-sim"))
}

#[test]
fn chair_writes_mesh_png_and_json() {
    let d = tempfile::tempdir().unwrap();
    let obj = d.path().join("chair.obj");
    let png = d.path().join("chair.png");
    let out = sim()
        .args(["chair", "--kind", "dining", "--seed", "7", "--json", "--png-size", "160"])
        .arg("--out")
        .arg(&obj)
        .arg("--png")
        .arg(&png)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["chair"], "dining:7");
    let chair = geometry::Chair::generate(geometry::ChairKind::Dining, 7);
    assert_eq!(j["parts"].as_array().unwrap().len(), chair.parts.len());
    assert!((j["mass"].as_f64().unwrap() - chair.mass_properties(600.0).mass).abs() < 1e-9);
    let mesh = geometry::TriMesh::load(&obj).unwrap();
    assert_eq!(mesh.triangles.len() as u64, j["triangles"].as_u64().unwrap());
    let h = j["size"][2].as_f64().unwrap();
    assert!((0.75..=1.10).contains(&h));
    let img = image::open(&png).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (160, 160));
    // Not a blank picture: the chair covers a good share of the pixels.
    let bg = img.get_pixel(0, 0);
    let drawn = img.pixels().filter(|p| *p != bg).count();
    assert!(drawn > 160 * 160 / 20, "{drawn} pixels drawn");
    // Same result with --chair K:S.
    let obj2 = d.path().join("chair2.obj");
    let st = sim().args(["chair", "--chair", "dining:7", "--out"]).arg(&obj2).status().unwrap();
    assert!(st.success());
    assert_eq!(std::fs::read(&obj).unwrap(), std::fs::read(&obj2).unwrap());
}

#[test]
fn chair_rejects_bad_input_without_output() {
    let d = tempfile::tempdir().unwrap();
    let cases: [(&[&str], &str); 6] = [
        (&["chair", "--kind", "dining", "--out", "x.obj", "--png", "no/such/dir/x.png"], "x.png"),
        (&["chair", "--kind", "dining", "--out", "x.obj", "--png", "x.png", "--png-size", "3"], "png-size"),
        (&["chair", "--kind", "sofa", "--out", "x.obj"], "sofa"),
        (&["chair", "--chair", "dining:x", "--out", "x.obj"], "dining:x"),
        (&["chair", "--kind", "stool", "--out", "x.stl"], "x.stl"),
        (&["chair", "--out", "x.obj"], "--kind"),
    ];
    for (args, needle) in cases {
        let out = sim().current_dir(d.path()).args(args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    let left: Vec<_> = std::fs::read_dir(d.path()).unwrap().collect();
    assert!(left.is_empty(), "files left behind: {left:?}");
}
