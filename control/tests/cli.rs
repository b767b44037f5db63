//! The chairlift-control binary: JSON contract and bad input.

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_chairlift-control"))
}

fn tmp(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("chairlift-control-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn ik_json_has_solutions_that_round_trip() {
    // Top-down TCP 0.7 m from the origin toward arm a.
    let out = bin().args(["ik", "--arm", "a", "--pose", "0.495", "0.495", "0.5", "0", "0.7071067811865476", "0.7071067811865476", "0", "--json"]).output().unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["status"], "solved");
    let sols = v["solutions"].as_array().unwrap();
    assert_eq!(sols.len(), 8);
    for s in sols {
        let q: [f64; 6] = std::array::from_fn(|i| s[i].as_f64().unwrap());
        let x = control::cell::fk_tcp_world(control::cell::ArmId::A, &q);
        assert!((x.translation.vector - nalgebra::Vector3::new(0.495, 0.495, 0.5)).norm() < 1e-9);
    }
    let out = bin().args(["ik", "--arm", "b", "--pose", "5", "0", "0", "1", "0", "0", "0", "--json"]).output().unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["status"], "unreachable");
    assert_eq!(v["solutions"].as_array().unwrap().len(), 0);
}

#[test]
fn bad_input_is_one_clear_error_and_nonzero_exit() {
    let out = bin().args(["ik", "--arm", "a", "--pose", "0", "0", "0", "0", "0", "0", "0"]).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--pose: quaternion"), "{err}");
    let p = tmp("broken.json", "{\"arms\": [1, 2");
    let out = bin().args(["plan", "--grasp"]).arg(&p).arg("--json").output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not a dual grasp"));
    let out = bin().args(["plan", "--grasp", "/nonexistent/g.json"]).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--grasp /nonexistent/g.json"));
}

#[test]
fn plan_json_lists_segments_durations_and_peak_speeds() {
    // Seat-rim grasps of the procedural desk chair 1 found by the bench helper.
    let chair = geometry::chair::Chair::generate(geometry::chair::ChairKind::Desk, 1);
    let scene = control::collision::Scene::ur10_cell(Some(control::collision::ChairObstacle::from_mesh(&chair.mesh()).unwrap()));
    let pair = control::bench::find_plannable(&scene, &chair, &control::plan::PlanConfig::default()).expect("a plannable grasp on desk:1");
    let arms: Vec<_> = pair.iter().map(|x| control::reach::grasp_json::ArmGrasp::from_pose(x, None)).collect();
    let g = serde_json::json!({"q": 1.0, "v1": 0.1, "epsilon": 0.01, "arms": arms});
    let p = tmp("dual.json", &g.to_string());
    let png = p.with_file_name("plan.png");
    let out = bin().args(["plan", "--chair", "desk:1", "--grasp"]).arg(&p).arg("--png").arg(&png).arg("--json").output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let segs = v["segments"].as_array().unwrap();
    assert_eq!(segs.len(), 4);
    let total: f64 = segs.iter().map(|s| s["duration"].as_f64().unwrap()).sum();
    assert!((total - v["duration"].as_f64().unwrap()).abs() < 1e-9);
    assert_eq!(segs[3]["name"], "lift");
    assert_eq!(segs[0]["peak_joint_speed"].as_array().unwrap().len(), 12);
    let pic = image::open(&png).unwrap();
    assert_eq!((pic.width(), pic.height()), (1200, 700));
    // reach over a list: the plannable grasp and a copy 2.5 m up.
    let mut far = g.clone();
    far["arms"][0]["position"] = serde_json::json!([0.0, 0.0, 2.5]);
    let list = tmp("list.json", &serde_json::json!({"grasps": [g.clone(), far.clone()]}).to_string());
    let out = bin().args(["reach", "--chair", "desk:1", "--grasp"]).arg(&list).arg("--json").output().unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!((v["count"].as_u64(), v["reachable"].as_u64()), (Some(2), Some(1)));
    assert_eq!(v["results"][1]["grasps"][0]["status"], "no_ik");
    // An unreachable grasp (2 m up) exits 2 with the reason in the JSON.
    let p = tmp("far.json", &far.to_string());
    let out = bin().args(["plan", "--grasp"]).arg(&p).arg("--json").output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["planned"], false);
    assert_eq!(v["reach"]["grasps"][0]["status"], "no_ik");
}
