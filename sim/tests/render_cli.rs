//! `chairlift-sim render` end to end: the five files, their agreement, and bad
//! input giving an error and no files.

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_chairlift-sim"))
}

#[test]
fn render_writes_frames_clouds_and_cameras_that_agree() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("scene");
    let o = bin().args(["render", "--chair", "stool:1", "--seed", "4", "--json", "--out-dir"]).arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let cams: perception::depth::CamerasFile =
        serde_json::from_str(&std::fs::read_to_string(out.join("cameras.json")).unwrap()).unwrap();
    assert_eq!(cams.cameras.len(), 2);
    for (i, cam) in cams.cameras.iter().enumerate() {
        let frame = perception::depth::read_depth_png(&out.join(format!("cam{i}.png"))).unwrap();
        assert_eq!((frame.width, frame.height), (640, 480));
        let cloud = geometry::cloud_io::read_ply(out.join(format!("cam{i}.ply"))).unwrap();
        assert_eq!(cloud.points.len(), frame.valid_count());
        assert_eq!(j["cameras"][i]["points"].as_u64().unwrap() as usize, cloud.points.len());
        // the PNG back-projected with the JSON's camera is the PLY
        let again = perception::depth::depth_to_cloud(&frame, &cam.intrinsics, &cam.X_WC().unwrap()).unwrap();
        assert_eq!(again.points.len(), cloud.points.len());
        for (a, b) in again.points.iter().zip(&cloud.points).step_by(101) {
            assert!((a - b).norm() < 1e-9);
        }
        let eye = nalgebra::Vector3::from(cam.position);
        assert!((eye - nalgebra::Vector3::from(perception::depth::DESIGN_CAMERA_EYES[i])).norm() < 1e-12);
    }
}

#[test]
fn bad_chair_is_an_error_and_writes_nothing() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("scene");
    for args in [&["--chair", "sofa:1"][..], &["--mesh", "/nonexistent/chair.obj"][..], &["--chair", "dining:1", "--max-incidence-deg", "120"][..]] {
        let o = bin().arg("render").args(args).arg("--out-dir").arg(&out).output().unwrap();
        assert!(!o.status.success(), "{args:?}");
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains("error"), "{e}");
        assert!(!out.exists(), "{args:?} left files");
    }
}
