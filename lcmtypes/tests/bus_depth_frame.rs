//! A full 640x480 depth frame (about 600 kB, many UDP fragments) crosses udpm
//! intact and is recorded and replayed byte for byte (inside the netns).
mod bus_support;

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use bus_support::{run_in_netns, test_url};
use lcmtypes::record::{read_recording, record_until, Recorder, TypeRegistry};
use lcmtypes::transport::Lcm;
use lcmtypes::{DepthFrame, Message, Pose};

fn frame(k: i32) -> DepthFrame {
    let (w, h) = (640, 480);
    DepthFrame {
        utime: 1_765_620_000_000_000 + i64::from(k),
        camera: k % 2,
        camera_name: format!("cam{}", k % 2),
        width: w,
        height: h,
        fx: 525.0,
        fy: 525.0,
        cx: 319.5,
        cy: 239.5,
        X_WC: Pose { position: [1.5, 0.0, 1.25], quaternion: [0.5, -0.5, 0.5, -0.5] },
        min_range: 0.5,
        max_range: 4.5,
        depth_mm: (0..h).map(|v| (0..w).map(|u| ((u * 7 + v * 13 + k) % 4000) as i16).collect()).collect(),
    }
}

#[test]
fn depth_frames_cross_udpm_and_record_intact() {
    if !run_in_netns("depth_frames_cross_udpm_and_record_intact") {
        return;
    }
    let url = test_url("depth_frames_cross_udpm_and_record_intact");
    let sender = Lcm::new(&url).unwrap();
    let mut rx = Lcm::new(&url).unwrap();
    let got = Arc::new(Mutex::new(Vec::new()));
    let g = Arc::clone(&got);
    rx.subscribe::<DepthFrame, _>("CHAIRLIFT_DEPTH_CAM0", move |_, m| g.lock().unwrap().push(m)).unwrap();
    let sent: Vec<DepthFrame> = (0..3).map(frame).collect();
    assert!(sent[0].encode().len() > 600_000);

    // The recorder runs in its own thread with its own instance; it reports
    // once it has subscribed (its first stop check) so nothing is missed.
    let (ready_tx, ready_rx) = std::sync::mpsc::channel();
    let rec_url = url.clone();
    let recorder = std::thread::spawn(move || {
        let mut lcm = Lcm::new(&rec_url).unwrap();
        let mut rec = Recorder::new(std::io::Cursor::new(Vec::new()), TypeRegistry::chairlift(), "frames.mcap".as_ref()).unwrap();
        let deadline = Instant::now() + Duration::from_secs(20);
        record_until(&mut lcm, "CHAIRLIFT_DEPTH.*", &mut rec, |r| {
            let _ = ready_tx.send(());
            r.summary().messages == 3 || Instant::now() > deadline
        })
        .unwrap();
        rec.finish().unwrap()
    });
    ready_rx.recv_timeout(Duration::from_secs(10)).expect("recorder subscribed");
    // One frame at a time, each received before the next is sent: this checks
    // fragmentation and reassembly, not the socket buffer under sustained load.
    for (i, f) in sent.iter().enumerate() {
        sender.publish("CHAIRLIFT_DEPTH_CAM0", f).unwrap();
        assert!(rx.handle_until(Duration::from_secs(5), || got.lock().unwrap().len() == i + 1).unwrap(), "frame {i} lost");
    }
    assert_eq!(*got.lock().unwrap(), sent);
    let (summary, out) = recorder.join().unwrap();
    assert_eq!(summary.messages, 3, "the recorder got every frame");
    assert_eq!(summary.channels[0].type_name.as_deref(), Some("chairlift.depth_frame_t"));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("frames.mcap");
    std::fs::write(&path, out.into_inner()).unwrap();
    let back: Vec<DepthFrame> = read_recording(&path).unwrap().iter().map(|m| DepthFrame::decode(&m.data).unwrap()).collect();
    assert_eq!(back, sent);
}
