//! A Debian `lcm-logger` log of chairlift traffic replays through
//! `lcm-logplayer` and Rust decodes it on the other side (inside the netns).
mod bus_support;

use std::process::{Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use bus_support::{run_in_netns, test_url};
use lcmtypes::channels::JOINT_STATE_A;
use lcmtypes::transport::Lcm;
use lcmtypes::JointState;

fn joint_state(i: i64) -> JointState {
    let q = |k: usize| (i as f64) * 0.125 + k as f64 * 0.5;
    JointState {
        utime: 1_765_620_000_000_000 + i,
        arm: "a".into(),
        position: std::array::from_fn(q),
        velocity: std::array::from_fn(|k| -q(k)),
        effort: std::array::from_fn(|k| k as f64),
    }
}

#[test]
fn lcm_logger_log_replays_through_lcm_logplayer_into_rust() {
    if !run_in_netns("lcm_logger_log_replays_through_lcm_logplayer_into_rust") {
        return;
    }
    let url = test_url("lcm_logger_log_replays_through_lcm_logplayer_into_rust");
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("chairlift.lcmlog");
    let mut logger = Command::new("lcm-logger")
        .args(["-f", "-q", "--flush-interval=10"])
        .arg(format!("--lcm-url={url}"))
        .arg(&log)
        .spawn()
        .expect("lcm-logger (Debian liblcm-bin) must be installed");
    let lcm = Lcm::new(&url).unwrap();
    // Publish until the logger has written a good part, then 30 more.
    let deadline = Instant::now() + Duration::from_secs(10);
    let mut i = 0;
    let mut extra = None;
    while extra.is_none_or(|e| i < e) && Instant::now() < deadline {
        lcm.publish(JOINT_STATE_A, &joint_state(i)).unwrap();
        i += 1;
        if extra.is_none() && std::fs::metadata(&log).map(|m| m.len()).unwrap_or(0) > 0 {
            extra = Some(i + 30);
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    std::thread::sleep(Duration::from_millis(200));
    // SAFETY: signalling our own child by its pid.
    unsafe { libc::kill(logger.id() as libc::pid_t, libc::SIGINT) };
    assert!(logger.wait().unwrap().success() || log.exists());
    assert!(extra.is_some(), "lcm-logger wrote nothing in 10 s");

    let mut rx = Lcm::new(&url).unwrap();
    let got = Arc::new(Mutex::new(Vec::new()));
    let g = Arc::clone(&got);
    rx.subscribe::<JointState, _>(JOINT_STATE_A, move |_, m| g.lock().unwrap().push(m)).unwrap();
    let mut player = Command::new("lcm-logplayer")
        .args(["-s", "4"])
        .arg(format!("--lcm-url={url}"))
        .arg(&log)
        .stdout(Stdio::null())
        .spawn()
        .expect("lcm-logplayer (Debian liblcm-bin) must be installed");
    let deadline = Instant::now() + Duration::from_secs(20);
    while player.try_wait().unwrap().is_none() && Instant::now() < deadline {
        rx.handle_timeout(Duration::from_millis(50)).unwrap();
    }
    while rx.handle_timeout(Duration::from_millis(300)).unwrap() {}
    assert!(player.wait().unwrap().success());

    let got = got.lock().unwrap();
    assert!(got.len() >= 30, "only {} joint states came back", got.len());
    let first = got[0].utime - 1_765_620_000_000_000;
    for (k, m) in got.iter().enumerate() {
        assert_eq!(*m, joint_state(first + k as i64), "message {k} after the log round trip");
    }
}
