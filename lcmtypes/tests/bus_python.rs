//! Rust and Python (PyPI lcm + lcm-gen -p bindings) understand each other on a
//! real udpm bus, inside the loopback-only namespace.
mod bus_support;

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use bus_support::{lcm_gen_python, probe_lcm_path, python, python_dir, run_in_netns, Probe};
use lcmtypes::transport::{Lcm, DEFAULT_URL};

#[test]
fn rust_publishes_python_decodes() {
    if !run_in_netns("rust_publishes_python_decodes") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    lcm_gen_python(&[probe_lcm_path()], dir.path());
    let mut child = Command::new(python())
        .arg(python_dir().join("bus_peer.py"))
        .args(["listen", DEFAULT_URL, "PROBE", "chairlift_test.probe_t", "3"])
        .env("PYTHONPATH", dir.path())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    assert_eq!(lines.next().unwrap().unwrap(), "ready");
    let lcm = Lcm::new(DEFAULT_URL).unwrap();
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
    let dir = tempfile::tempdir().unwrap();
    lcm_gen_python(&[probe_lcm_path()], dir.path());
    let mut lcm = Lcm::new(DEFAULT_URL).unwrap();
    let got = Arc::new(Mutex::new(Vec::new()));
    let g = Arc::clone(&got);
    lcm.subscribe::<Probe, _>("PROBE", move |_, m| g.lock().unwrap().push(m)).unwrap();
    let expected = Probe::sample(4);
    let mut child = Command::new(python())
        .arg(python_dir().join("bus_peer.py"))
        .args(["publish", DEFAULT_URL, "PROBE", "chairlift_test.probe_t"])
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
