//! The MCAP recorder and replay, in-process over `memq://`.
mod bus_support;

use std::io::Cursor;
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use bus_support::{Probe, PROBE_LCM};
use lcmtypes::record::{self, read_recording, record_until, RecordError, Recorder, RecordingFile, ReplayMessage, TypeInfo, TypeRegistry};
use lcmtypes::transport::Lcm;
use lcmtypes::Message;

fn registry() -> TypeRegistry {
    TypeRegistry::new().with(TypeInfo::of::<Probe>(PROBE_LCM))
}

#[test]
fn recording_is_self_describing_mcap_with_the_exact_bytes() {
    let mut lcm = Lcm::new("memq://").unwrap();
    let publisher = lcm.publisher();
    let probes: Vec<Probe> = (0..3).map(Probe::sample).collect();
    let foreign = [0xde, 0xad, 0xbe, 0xef, 0, 0, 0, 1, 42];
    let mut rec = Recorder::new(Cursor::new(Vec::new()), registry(), "test.mcap".as_ref()).unwrap();
    let deadline = Instant::now() + Duration::from_secs(5);
    let mut published = false;
    // memq delivers only to subscriptions that exist at publish time, so publish
    // once record_until has subscribed (its first stop check).
    record_until(&mut lcm, ".*", &mut rec, |r| {
        if !published {
            for p in &probes {
                publisher.publish("PROBE", p).unwrap();
            }
            publisher.publish_raw("BLOB", &foreign).unwrap();
            publisher.publish_raw("TINY", &[1, 2, 3]).unwrap();
            published = true;
        }
        r.summary().messages == 5 || Instant::now() > deadline
    })
    .unwrap();
    let (summary, out) = rec.finish().unwrap();
    assert_eq!((summary.messages, summary.unknown_messages), (5, 2));
    let probe_bytes: u64 = probes.iter().map(|p| p.encode().len() as u64).sum();
    assert_eq!(summary.bytes, probe_bytes + 9 + 3);
    let chans: Vec<_> = summary.channels.iter().map(|c| (c.channel.as_str(), c.type_name.as_deref(), c.messages)).collect();
    assert_eq!(chans, [("BLOB", None, 1), ("PROBE", Some("chairlift_test.probe_t"), 3), ("TINY", None, 1)]);

    let bytes = out.into_inner();
    let mut decoded = Vec::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let ch = &m.channel;
        assert_eq!(ch.message_encoding, "lcm");
        match ch.topic.as_str() {
            "PROBE" => {
                let schema = ch.schema.as_ref().expect("known type has a schema");
                assert_eq!(schema.name, "chairlift_test.probe_t");
                assert_eq!(schema.encoding, "lcm");
                assert_eq!(std::str::from_utf8(&schema.data).unwrap(), PROBE_LCM);
                assert_eq!(ch.metadata["fingerprint"], "0xc269e552b8168661");
                assert_eq!(ch.metadata["lcm_type"], "chairlift_test.probe_t");
                decoded.push(Probe::decode(&m.data).unwrap());
            }
            "BLOB" => {
                assert!(ch.schema.is_none());
                assert_eq!(ch.metadata["fingerprint"], "0xdeadbeef00000001");
                assert!(!ch.metadata.contains_key("lcm_type"));
                assert_eq!(&m.data[..], &foreign);
            }
            "TINY" => {
                assert!(ch.metadata.is_empty());
                assert_eq!(&m.data[..], &[1, 2, 3]);
            }
            other => panic!("unexpected channel {other}"),
        }
        assert!(m.log_time > 1_600_000_000_000_000_000, "log time is receive time in ns: {}", m.log_time);
    }
    assert_eq!(decoded, probes);
}

#[test]
fn recording_file_appears_only_when_finished() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    {
        let mut f = RecordingFile::create(&path, registry()).unwrap();
        f.recorder().record("PROBE", &Probe::sample(1).encode(), 1_000_000).unwrap();
        // dropped unfinished (e.g. an error): no file, no temp file left
    }
    assert!(std::fs::read_dir(dir.path()).unwrap().next().is_none(), "nothing left behind");

    let mut f = RecordingFile::create(&path, registry()).unwrap();
    for (i, t) in [3_000_000, 1_000_000, 2_000_000].into_iter().enumerate() {
        f.recorder().record("PROBE", &Probe::sample(i as i32).encode(), t).unwrap();
    }
    assert!(!path.exists(), "not visible before finish");
    let summary = f.finish().unwrap();
    assert_eq!((summary.first_utime, summary.last_utime), (Some(1_000_000), Some(3_000_000)));
    let back = read_recording(&path).unwrap();
    let order: Vec<(u64, i32)> = back.iter().map(|m| (m.log_time_ns, Probe::decode(&m.data).unwrap().seq)).collect();
    assert_eq!(order, [(1_000_000_000, 1), (2_000_000_000, 2), (3_000_000_000, 0)], "sorted by log time");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn replay_keeps_order_bytes_and_scaled_timing() {
    let msgs: Vec<ReplayMessage> = (0..3)
        .map(|i| ReplayMessage {
            channel: if i == 1 { "OTHER".into() } else { "PROBE".into() },
            log_time_ns: 5_000_000_000 + i as u64 * 200_000_000,
            data: Probe::sample(i).encode(),
        })
        .collect();
    let mut lcm = Lcm::new("memq://").unwrap();
    let got = Arc::new(Mutex::new(Vec::new()));
    let g = Arc::clone(&got);
    lcm.subscribe_raw(".*", move |m| g.lock().unwrap().push((m.channel.to_string(), m.data.to_vec(), Instant::now())))
        .unwrap();
    let publisher = lcm.publisher();
    let start = Instant::now();
    let player = {
        let msgs = msgs.clone();
        std::thread::spawn(move || record::replay(&msgs, &publisher, 2.0, &AtomicBool::new(false)).unwrap())
    };
    assert!(lcm.handle_until(Duration::from_secs(5), || got.lock().unwrap().len() == 3).unwrap());
    let summary = player.join().unwrap();
    assert_eq!(summary.messages, 3);
    assert!((summary.recorded_seconds - 0.4).abs() < 1e-9);
    // 0.4 s recorded at speed 2: the last message cannot go out before 0.2 s.
    assert!(summary.seconds >= 0.2, "replay took {} s", summary.seconds);
    let got = got.lock().unwrap();
    assert!(got[2].2.duration_since(start) >= Duration::from_millis(200));
    for (m, (ch, data, _)) in msgs.iter().zip(got.iter()) {
        assert_eq!((&m.channel, &m.data), (ch, data));
    }
}

#[test]
fn replay_refuses_a_nonsense_speed_and_stops_when_asked() {
    let lcm = Lcm::new("memq://").unwrap();
    let msgs = vec![
        ReplayMessage { channel: "A".into(), log_time_ns: 0, data: vec![0; 8] },
        ReplayMessage { channel: "A".into(), log_time_ns: 3_600_000_000_000, data: vec![0; 8] },
    ];
    for speed in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(record::replay(&msgs, &lcm.publisher(), speed, &AtomicBool::new(false)), Err(RecordError::BadSpeed(_))));
    }
    let stop = Arc::new(AtomicBool::new(false));
    let s = Arc::clone(&stop);
    let t = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(100));
        s.store(true, std::sync::atomic::Ordering::SeqCst);
    });
    let summary = record::replay(&msgs, &lcm.publisher(), 1.0, &stop).unwrap();
    t.join().unwrap();
    assert!(summary.interrupted);
    assert_eq!(summary.messages, 1, "the hour-later message was never sent");
}

#[test]
fn unreadable_or_foreign_recordings_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let junk = dir.path().join("junk.mcap");
    std::fs::write(&junk, b"this is not an mcap file").unwrap();
    let e = read_recording(&junk).unwrap_err();
    assert!(matches!(e, RecordError::Mcap { .. }) && e.to_string().contains("junk.mcap"), "{e}");
    let e = read_recording(&dir.path().join("missing.mcap")).unwrap_err();
    assert!(matches!(e, RecordError::Io { .. }) && e.to_string().contains("missing.mcap"), "{e}");

    // A JSON channel (someone else's MCAP) is refused, naming the channel.
    let json = dir.path().join("json.mcap");
    let mut w = mcap::Writer::new(std::io::BufWriter::new(std::fs::File::create(&json).unwrap())).unwrap();
    let ch = w.add_channel(0, "/pose", "json", &Default::default()).unwrap();
    let header = mcap::records::MessageHeader { channel_id: ch, sequence: 0, log_time: 1, publish_time: 1 };
    w.write_to_known_channel(&header, b"{}").unwrap();
    w.finish().unwrap();
    drop(w);
    let e = read_recording(&json).unwrap_err();
    assert!(matches!(e, RecordError::NotLcm { .. }) && e.to_string().contains("/pose"), "{e}");
}
