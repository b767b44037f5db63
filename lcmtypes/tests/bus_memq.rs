//! The transport over liblcm's in-process `memq://` provider.
mod bus_support;

use std::sync::{Arc, Mutex};
use std::time::Duration;

use bus_support::Probe;
use lcmtypes::transport::{BusError, Lcm};
use lcmtypes::Message;

const T: Duration = Duration::from_secs(2);

type Store<M> = Arc<Mutex<Vec<M>>>;

fn collector<M: Send + 'static>() -> (Store<M>, impl FnMut(&str, M) + Send + 'static) {
    let store = Arc::new(Mutex::new(Vec::new()));
    let s = Arc::clone(&store);
    (store, move |_ch: &str, m| s.lock().unwrap().push(m))
}

#[test]
fn typed_round_trip_preserves_every_field() {
    let mut lcm = Lcm::new("memq://").unwrap();
    let (got, cb) = collector::<Probe>();
    lcm.subscribe::<Probe, _>("PROBE", cb).unwrap();
    let sent: Vec<Probe> = (0..4).map(Probe::sample).collect();
    for m in &sent {
        lcm.publish("PROBE", m).unwrap();
    }
    assert!(lcm.handle_until(T, || got.lock().unwrap().len() == sent.len()).unwrap());
    assert_eq!(*got.lock().unwrap(), sent);
}

#[test]
fn raw_subscription_matches_a_regex_and_keeps_bytes_and_time() {
    let mut lcm = Lcm::new("memq://").unwrap();
    let got = Arc::new(Mutex::new(Vec::new()));
    let g = Arc::clone(&got);
    lcm.subscribe_raw("CAM_.*", move |m| g.lock().unwrap().push((m.channel.to_string(), m.data.to_vec(), m.recv_utime)))
        .unwrap();
    lcm.publish_raw("CAM_0", b"zero").unwrap();
    lcm.publish_raw("OTHER", b"not me").unwrap();
    lcm.publish_raw("XCAM_1", b"not me either").unwrap();
    lcm.publish_raw("CAM_1", &[]).unwrap();
    while lcm.handle_timeout(Duration::from_millis(200)).unwrap() {}
    let got = got.lock().unwrap();
    let names: Vec<_> = got.iter().map(|(c, d, _)| (c.as_str(), d.as_slice())).collect();
    assert_eq!(names, [("CAM_0", &b"zero"[..]), ("CAM_1", &b""[..])]);
    let now = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap().as_micros() as i64;
    for (_, _, t) in got.iter() {
        assert!((now - t).abs() < 60_000_000, "receive time {t} is not near now {now}");
    }
}

#[test]
fn undecodable_message_is_an_error_and_serving_continues() {
    let mut lcm = Lcm::new("memq://").unwrap();
    let (got, cb) = collector::<Probe>();
    lcm.subscribe::<Probe, _>("PROBE", cb).unwrap();
    let good = Probe::sample(3).encode();
    lcm.publish_raw("PROBE", &good[..good.len() - 3]).unwrap(); // truncated
    let mut foreign = good.clone();
    foreign[0] ^= 0xff; // another type's fingerprint
    lcm.publish_raw("PROBE", &foreign).unwrap();
    lcm.publish_raw("PROBE", &good).unwrap();

    match lcm.handle_timeout(T) {
        Err(BusError::Decode { channel, source }) => {
            assert_eq!(channel, "PROBE");
            assert_eq!(source.field, "label", "truncation is inside the label: {source}");
        }
        other => panic!("expected a decode error, got {other:?}"),
    }
    match lcm.handle_timeout(T) {
        Err(BusError::Decode { source, .. }) => assert_eq!(source.field, "fingerprint"),
        other => panic!("expected a fingerprint error, got {other:?}"),
    }
    assert!(lcm.handle_timeout(T).unwrap());
    assert_eq!(*got.lock().unwrap(), [Probe::sample(3)]);
}

#[test]
fn panic_in_a_handler_is_returned_as_an_error_not_unwound_through_c() {
    let mut lcm = Lcm::new("memq://").unwrap();
    let (got, mut cb) = collector::<Probe>();
    lcm.subscribe::<Probe, _>("PROBE", move |ch, m: Probe| {
        if m.seq == 1 {
            panic!("handler refuses seq {}", m.seq);
        }
        cb(ch, m)
    })
    .unwrap();
    for seq in 0..3 {
        lcm.publish("PROBE", &Probe::sample(seq)).unwrap();
    }
    assert!(lcm.handle_timeout(T).unwrap());
    match lcm.handle_timeout(T) {
        Err(BusError::HandlerPanic { channel, message }) => {
            assert_eq!(channel, "PROBE");
            assert_eq!(message, "handler refuses seq 1");
        }
        other => panic!("expected the panic as an error, got {other:?}"),
    }
    assert!(lcm.handle_timeout(T).unwrap());
    let seqs: Vec<i32> = got.lock().unwrap().iter().map(|m| m.seq).collect();
    assert_eq!(seqs, [0, 2]);
}

#[test]
fn unsubscribe_stops_delivery_and_two_subscriptions_both_receive() {
    let mut lcm = Lcm::new("memq://").unwrap();
    let (a, cb_a) = collector::<Probe>();
    let (b, cb_b) = collector::<Probe>();
    let sub_a = lcm.subscribe::<Probe, _>("PROBE", cb_a).unwrap();
    lcm.subscribe::<Probe, _>("PROBE", cb_b).unwrap();
    lcm.publish("PROBE", &Probe::sample(0)).unwrap();
    assert!(lcm.handle_timeout(T).unwrap());
    lcm.unsubscribe(sub_a).unwrap();
    assert!(matches!(lcm.unsubscribe(sub_a), Err(BusError::UnknownSubscription(_))));
    lcm.publish("PROBE", &Probe::sample(1)).unwrap();
    assert!(lcm.handle_timeout(T).unwrap());
    assert_eq!(a.lock().unwrap().len(), 1);
    assert_eq!(b.lock().unwrap().len(), 2);
}

#[test]
fn fileno_becomes_readable_when_a_message_waits() {
    let mut lcm = Lcm::new("memq://").unwrap();
    let (got, cb) = collector::<Probe>();
    lcm.subscribe::<Probe, _>("PROBE", cb).unwrap();
    let poll = |fd, ms| {
        let mut p = libc::pollfd { fd, events: libc::POLLIN, revents: 0 };
        // SAFETY: one valid pollfd.
        unsafe { libc::poll(&mut p, 1, ms) }
    };
    assert!(lcm.fileno() >= 0);
    assert_eq!(poll(lcm.fileno(), 50), 0, "nothing published yet");
    lcm.publish("PROBE", &Probe::sample(2)).unwrap();
    assert_eq!(poll(lcm.fileno(), 1000), 1);
    assert!(lcm.handle_timeout(Duration::ZERO).unwrap());
    assert_eq!(got.lock().unwrap().len(), 1);
}

#[test]
fn publisher_works_from_another_thread_and_outlives_nothing_unsafe() {
    let mut lcm = Lcm::new("memq://").unwrap();
    let (got, cb) = collector::<Probe>();
    lcm.subscribe::<Probe, _>("PROBE", cb).unwrap();
    let publisher = lcm.publisher();
    let t = std::thread::spawn(move || {
        for seq in 0..20 {
            publisher.publish("PROBE", &Probe::sample(seq)).unwrap();
        }
        publisher
    });
    assert!(lcm.handle_until(Duration::from_secs(5), || got.lock().unwrap().len() == 20).unwrap());
    let publisher = t.join().unwrap();
    drop(lcm);
    // The instance lives on for the publisher; no subscription can fire any more.
    publisher.publish("PROBE", &Probe::sample(99)).unwrap();
    let seqs: Vec<i32> = got.lock().unwrap().iter().map(|m| m.seq).collect();
    assert_eq!(seqs, (0..20).collect::<Vec<_>>());
}

#[test]
fn bad_urls_and_channels_are_clear_errors() {
    let e = Lcm::new("udpm://239.255.76.67:7667").err().expect("no ttl=0 refused");
    assert!(e.to_string().contains("ttl=0"), "{e}");
    let e = Lcm::new("nosuchprovider://").err().expect("unknown provider refused");
    assert!(matches!(e, BusError::Create { .. }), "{e}");
    let lcm = Lcm::new("memq://").unwrap();
    assert!(matches!(lcm.publish_raw("", b"x"), Err(BusError::BadChannel { .. })));
    assert!(matches!(lcm.publish_raw("A\0B", b"x"), Err(BusError::BadChannel { .. })));
}

#[test]
fn unencodable_message_is_an_error_naming_the_field_not_a_panic() {
    let lcm = Lcm::new("memq://").unwrap();
    // A count that does not match its array: a programming error of the sender,
    // which a process on the bus must get back as an error to log.
    let cloud = lcmtypes::PointCloud { num_points: 3, ..Default::default() };
    match lcm.publish("CLOUD", &cloud) {
        Err(BusError::Encode { channel, source }) => {
            assert_eq!(channel, "CLOUD");
            assert!(source.field.contains("points"), "names the field: {source}");
        }
        other => panic!("expected an encode error, got {other:?}"),
    }
    assert!(matches!(lcm.publisher().publish("CLOUD", &cloud), Err(BusError::Encode { .. })));
}
