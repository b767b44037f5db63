//! Rust and Python (PyPI lcm + lcm-gen -p bindings) understand each other on a
//! real udpm bus, inside the loopback-only namespace.
mod bus_support;

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use bus_support::{lcm_gen_python, probe_lcm_path, python, python_dir, run_in_netns, test_url, Probe};
use lcmtypes::transport::Lcm;

#[test]
fn rust_publishes_python_decodes() {
    if !run_in_netns("rust_publishes_python_decodes") {
        return;
    }
    let url = test_url("rust_publishes_python_decodes");
    let dir = tempfile::tempdir().unwrap();
    lcm_gen_python(&[probe_lcm_path()], dir.path());
    let mut child = Command::new(python())
        .arg(python_dir().join("bus_peer.py"))
        .args(["listen", &url, "PROBE", "chairlift_test.probe_t", "3"])
        .env("PYTHONPATH", dir.path())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    assert_eq!(lines.next().expect("Python listener died before it was ready").unwrap(), "ready");
    let lcm = Lcm::new(&url).unwrap();
    let sent: Vec<Probe> = (1..4).map(Probe::sample).collect();
    // Publish a few rounds so the subscriber cannot miss its three.
    let deadline = Instant::now() + Duration::from_secs(10);
    while child.try_wait().unwrap().is_none() && Instant::now() < deadline {
        for m in &sent {
            lcm.publish("PROBE", m).unwrap();
            std::thread::sleep(Duration::from_millis(20));
        }
    }
    let status = child.wait().unwrap();
    assert!(status.success(), "Python listener failed: {status}");
    let got: Vec<serde_json::Value> = lines.map(|l| serde_json::from_str(&l.unwrap()).unwrap()).collect();
    assert_eq!(got.len(), 3);
    for g in &got {
        assert_eq!(g["channel"], "PROBE");
        assert_eq!(g["fingerprint"], "c269e552b8168661");
        let seq = g["message"]["seq"].as_i64().unwrap() as i32;
        assert_eq!(g["message"], Probe::sample(seq).to_json(), "Python decoded every field");
    }
}

#[test]
fn python_publishes_rust_decodes() {
    if !run_in_netns("python_publishes_rust_decodes") {
        return;
    }
    let url = test_url("python_publishes_rust_decodes");
    let dir = tempfile::tempdir().unwrap();
    lcm_gen_python(&[probe_lcm_path()], dir.path());
    let mut lcm = Lcm::new(&url).unwrap();
    let got = Arc::new(Mutex::new(Vec::new()));
    let g = Arc::clone(&got);
    lcm.subscribe::<Probe, _>("PROBE", move |_, m| g.lock().unwrap().push(m)).unwrap();
    let expected = Probe::sample(4);
    let mut child = Command::new(python())
        .arg(python_dir().join("bus_peer.py"))
        .args(["publish", &url, "PROBE", "chairlift_test.probe_t"])
        .arg(expected.to_json().to_string())
        .args(["0.05", "100"])
        .env("PYTHONPATH", dir.path())
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let ok = lcm.handle_until(Duration::from_secs(10), || {
        !got.lock().unwrap().is_empty() || child.try_wait().unwrap().is_some()
    });
    let early_exit = child.try_wait().unwrap();
    let _ = child.kill();
    let _ = child.wait();
    assert!(early_exit.is_none(), "Python publisher exited early: {early_exit:?}");
    assert!(ok.unwrap(), "nothing from Python within 10 s");
    assert_eq!(got.lock().unwrap()[0], expected);
}

fn chairlift_python_bindings(dir: &std::path::Path) {
    let mut files: Vec<_> = std::fs::read_dir(env!("CARGO_MANIFEST_DIR"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "lcm"))
        .collect();
    files.sort();
    assert_eq!(files.len(), lcmtypes::TYPES.len(), "one .lcm file per chairlift type");
    lcm_gen_python(&files, dir);
}

#[test]
fn every_chairlift_type_rust_publishes_python_decodes_and_reencodes_identically() {
    if !run_in_netns("every_chairlift_type_rust_publishes_python_decodes_and_reencodes_identically") {
        return;
    }
    let url = test_url("every_chairlift_type_rust_publishes_python_decodes_and_reencodes_identically");
    let dir = tempfile::tempdir().unwrap();
    chairlift_python_bindings(dir.path());
    let n = lcmtypes::TYPES.len();
    let mut child = Command::new(python())
        .arg(python_dir().join("bus_peer.py"))
        .args(["listen", &url, "T_.*", "auto"])
        .arg(n.to_string())
        .env("PYTHONPATH", dir.path())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    assert_eq!(lines.next().expect("Python listener died before it was ready").unwrap(), "ready");
    let lcm = Lcm::new(&url).unwrap();
    // One filled message per type, each on its own channel T_<type>; published
    // once per round until the listener has seen one of each.
    let msgs: Vec<(String, Vec<u8>)> = lcmtypes::TYPES
        .iter()
        .map(|t| (format!("T_{}", t.name), lcmtypes::chairlift::dispatch_filled_encoding(t.name, 7).unwrap()))
        .collect();
    let deadline = Instant::now() + Duration::from_secs(10);
    let mut rounds = 0;
    while rounds == 0 || (child.try_wait().unwrap().is_none() && Instant::now() < deadline) {
        for (ch, data) in &msgs {
            lcm.publish_raw(ch, data).unwrap();
        }
        rounds += 1;
        std::thread::sleep(Duration::from_millis(50));
    }
    let status = child.wait().unwrap();
    assert!(status.success(), "Python listener failed: {status}");
    let got: Vec<serde_json::Value> = lines.map(|l| serde_json::from_str(&l.unwrap()).unwrap()).collect();
    let mut seen: Vec<&str> = got.iter().map(|g| g["type"].as_str().unwrap()).collect();
    seen.sort();
    let mut all: Vec<&str> = lcmtypes::TYPES.iter().map(|t| t.name).collect();
    all.sort();
    assert_eq!(seen, all, "Python decoded one message of every chairlift type");
    for g in &got {
        let ty = g["type"].as_str().unwrap();
        assert_eq!(g["channel"], format!("T_{ty}"), "Python picked {ty} by fingerprint");
        assert_eq!(g["reencoded_equal"], true, "{ty}: Python's re-encoding differs from Rust's bytes");
        let t = lcmtypes::TYPES.iter().find(|t| t.name == ty).unwrap();
        assert_eq!(g["fingerprint"], format!("{:016x}", t.fingerprint));
    }
}

#[test]
fn python_publishes_joint_state_rust_decodes() {
    if !run_in_netns("python_publishes_joint_state_rust_decodes") {
        return;
    }
    let url = test_url("python_publishes_joint_state_rust_decodes");
    let dir = tempfile::tempdir().unwrap();
    chairlift_python_bindings(dir.path());
    let mut lcm = Lcm::new(&url).unwrap();
    let got = Arc::new(Mutex::new(Vec::new()));
    let g = Arc::clone(&got);
    lcm.subscribe::<lcmtypes::JointState, _>(lcmtypes::channels::JOINT_STATE_A, move |_, m| g.lock().unwrap().push(m))
        .unwrap();
    let values = serde_json::json!({
        "utime": 1_765_620_000_123_456i64, "arm": "a",
        "position": [0.0, -1.5, 1.5, -1.5, -1.5, 0.25],
        "velocity": [0.125, 0.0, 0.0, 0.0, 0.0, -0.125],
        "effort": [0.0, 12.5, 4.25, 0.5, 0.25, 0.0],
    });
    let mut child = Command::new(python())
        .arg(python_dir().join("bus_peer.py"))
        .args(["publish", &url, lcmtypes::channels::JOINT_STATE_A, "chairlift.joint_state_t"])
        .arg(values.to_string())
        .args(["0.05", "100"])
        .env("PYTHONPATH", dir.path())
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let ok = lcm.handle_until(Duration::from_secs(10), || {
        !got.lock().unwrap().is_empty() || child.try_wait().unwrap().is_some()
    });
    let _ = child.kill();
    let _ = child.wait();
    assert!(ok.unwrap() && !got.lock().unwrap().is_empty(), "no joint state from Python within 10 s");
    let m = got.lock().unwrap()[0].clone();
    assert_eq!((m.utime, m.arm.as_str()), (1_765_620_000_123_456, "a"));
    assert_eq!(m.position, [0.0, -1.5, 1.5, -1.5, -1.5, 0.25]);
    assert_eq!(m.velocity, [0.125, 0.0, 0.0, 0.0, 0.0, -0.125]);
    assert_eq!(m.effort, [0.0, 12.5, 4.25, 0.5, 0.25, 0.0]);
}
