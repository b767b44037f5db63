//! The `chairlift-record` binary: recording and replay over udpm inside the
//! loopback-only namespace, and its handling of bad input.
mod bus_support;

use std::process::{Child, Command, Output, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use bus_support::{run_in_netns, test_url};
use lcmtypes::channels::HEARTBEAT;
use lcmtypes::record::{read_recording, RecordingFile, TypeRegistry};
use lcmtypes::transport::Lcm;
use lcmtypes::{Heartbeat, Message};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_chairlift-record"))
}

fn heartbeat(sequence: i64) -> Heartbeat {
    Heartbeat {
        utime: 1_765_620_000_000_000 + sequence,
        process: "record-test".into(),
        pid: 77,
        sequence,
        state: format!("beat {sequence}"),
    }
}

/// Publishes heartbeats (sequence 0, 1, ...) every 20 ms plus one foreign
/// message, until `child` exits or `until` returns true; returns how many.
fn publish_while(url: &str, child: &mut Child, mut until: impl FnMut(i64) -> bool) -> i64 {
    let lcm = Lcm::new(url).unwrap();
    let deadline = Instant::now() + Duration::from_secs(20);
    let mut seq = 0;
    while child.try_wait().unwrap().is_none() && !until(seq) && Instant::now() < deadline {
        lcm.publish(HEARTBEAT, &heartbeat(seq)).unwrap();
        lcm.publish_raw("FOREIGN", &[0xab; 16]).unwrap();
        seq += 1;
        std::thread::sleep(Duration::from_millis(20));
    }
    seq
}

fn json_of(out: &Output) -> serde_json::Value {
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "chairlift-record failed: {}\n{stdout}\n{}", out.status, String::from_utf8_lossy(&out.stderr));
    serde_json::from_str(stdout.trim()).unwrap_or_else(|e| panic!("stdout is not one JSON object ({e}): {stdout}"))
}

/// The recorded heartbeats decode, are a contiguous run of what was published,
/// and the file agrees with the JSON summary.
fn check_recording(path: &std::path::Path, json: &serde_json::Value, published: i64) {
    let messages = read_recording(path).unwrap();
    let beats: Vec<Heartbeat> =
        messages.iter().filter(|m| m.channel == HEARTBEAT).map(|m| Heartbeat::decode(&m.data).unwrap()).collect();
    assert!(beats.len() >= 5, "only {} heartbeats recorded", beats.len());
    let first = beats[0].sequence;
    for (i, b) in beats.iter().enumerate() {
        assert_eq!(*b, heartbeat(first + i as i64), "heartbeats in order, none lost on loopback");
    }
    assert!(first + (beats.len() as i64) <= published);
    assert_eq!(json["messages"].as_u64().unwrap(), messages.len() as u64);
    let chans = json["channels"].as_array().unwrap();
    let hb = chans.iter().find(|c| c["channel"] == HEARTBEAT).unwrap();
    assert_eq!(hb["type"], "chairlift.heartbeat_t");
    assert_eq!(hb["fingerprint"], format!("{:#018x}", Heartbeat::FINGERPRINT));
    assert_eq!(hb["messages"].as_u64().unwrap(), beats.len() as u64);
    let foreign = chans.iter().find(|c| c["channel"] == "FOREIGN").unwrap();
    assert!(foreign["type"].is_null());
    assert_eq!(json["unknown_messages"], foreign["messages"]);
}

#[test]
fn records_for_a_duration_with_json_summary() {
    if !run_in_netns("records_for_a_duration_with_json_summary") {
        return;
    }
    let url = test_url("records_for_a_duration_with_json_summary");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let mut child = bin().arg(&path).args(["--url", &url]).args(["--duration", "1.5", "--json"]).stdout(Stdio::piped()).spawn().unwrap();
    let published = publish_while(&url, &mut child, |_| false);
    let out = child.wait_with_output().unwrap();
    let json = json_of(&out);
    assert_eq!(json["interrupted"], false);
    assert!(json["seconds"].as_f64().unwrap() >= 1.5);
    check_recording(&path, &json, published);
}

#[test]
fn sigterm_finishes_the_file_cleanly() {
    if !run_in_netns("sigterm_finishes_the_file_cleanly") {
        return;
    }
    let url = test_url("sigterm_finishes_the_file_cleanly");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let mut child = bin().arg(&path).args(["--url", &url, "--json"]).stdout(Stdio::piped()).spawn().unwrap();
    let published = publish_while(&url, &mut child, |seq| seq >= 60);
    assert!(!path.exists(), "nothing under the final name while recording");
    // SAFETY: signalling our own child by its pid.
    assert_eq!(unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGTERM) }, 0);
    let out = child.wait_with_output().unwrap();
    let json = json_of(&out);
    assert_eq!(json["interrupted"], true);
    check_recording(&path, &json, published);
    let leftovers: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(leftovers, [std::ffi::OsString::from("run.mcap")], "no temporary file left behind");
}

#[test]
fn replay_publishes_the_recording_onto_the_bus() {
    if !run_in_netns("replay_publishes_the_recording_onto_the_bus") {
        return;
    }
    let url = test_url("replay_publishes_the_recording_onto_the_bus");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("in.mcap");
    let mut f = RecordingFile::create(&path, TypeRegistry::chairlift()).unwrap();
    for seq in 0..6 {
        // recorded 100 ms apart
        f.recorder().record(HEARTBEAT, &heartbeat(seq).encode(), 1_765_620_000_000_000 + seq * 100_000).unwrap();
    }
    f.finish().unwrap();

    let mut lcm = Lcm::new(&url).unwrap();
    let got = Arc::new(Mutex::new(Vec::new()));
    let g = Arc::clone(&got);
    lcm.subscribe::<Heartbeat, _>(HEARTBEAT, move |_, m| g.lock().unwrap().push(m)).unwrap();
    let child = bin().arg("--replay").arg(&path).args(["--url", &url, "--speed", "2", "--json"]).stdout(Stdio::piped()).spawn().unwrap();
    lcm.handle_until(Duration::from_secs(10), || got.lock().unwrap().len() == 6).unwrap();
    let out = child.wait_with_output().unwrap();
    let json = json_of(&out);
    assert_eq!(json["messages"], 6);
    assert!((json["recorded_seconds"].as_f64().unwrap() - 0.5).abs() < 1e-9);
    assert!(json["seconds"].as_f64().unwrap() >= 0.25, "0.5 s at speed 2 takes at least 0.25 s");
    assert_eq!(*got.lock().unwrap(), (0..6).map(heartbeat).collect::<Vec<_>>());
}

fn fails_with(args: &[&str], needle: &str) {
    let out = bin().args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{args:?} should fail with exit code 1: {stderr}");
    assert!(out.stdout.is_empty());
    assert!(stderr.contains("chairlift-record: error:") && stderr.contains(needle), "{args:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn bad_input_is_one_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let junk = dir.path().join("junk.mcap");
    std::fs::write(&junk, b"not mcap").unwrap();
    let missing = dir.path().join("missing.mcap");
    let out = dir.path().join("out.mcap");
    fails_with(&["--replay", missing.to_str().unwrap(), "--url", "memq://"], "missing.mcap");
    fails_with(&["--replay", junk.to_str().unwrap(), "--url", "memq://"], "junk.mcap");
    fails_with(&["--replay", junk.to_str().unwrap(), "--speed", "0"], "--speed");
    fails_with(&[out.to_str().unwrap(), "--duration", "-1"], "--duration");
    fails_with(&[out.to_str().unwrap(), "--url", "udpm://239.255.76.67:7667"], "ttl=0");
    fails_with(&[dir.path().join("no/such/dir/x.mcap").to_str().unwrap(), "--url", "memq://", "--duration", "1"], "x.mcap");
    assert!(!out.exists());
    let usage = bin().output().unwrap();
    assert_eq!(usage.status.code(), Some(2), "no arguments: usage error");
}
