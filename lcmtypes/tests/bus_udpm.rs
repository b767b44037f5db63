//! The transport over UDP multicast, always inside a loopback-only network
//! namespace (`scripts/netns-run`): outside one, each test re-runs itself there.
mod bus_support;

use std::sync::{Arc, Mutex};
use std::time::Duration;

use bus_support::{run_in_netns, test_url, Probe};
use lcmtypes::transport::{Lcm, DEFAULT_URL};

#[test]
fn udpm_round_trip_between_two_instances() {
    if !run_in_netns("udpm_round_trip_between_two_instances") {
        return;
    }
    // The default URL here; every other udpm test has a port of its own.
    let sender = Lcm::new(DEFAULT_URL).unwrap();
    let mut receiver = Lcm::new(DEFAULT_URL).unwrap();
    let typed = Arc::new(Mutex::new(Vec::new()));
    let raw = Arc::new(Mutex::new(Vec::new()));
    let (t, r) = (Arc::clone(&typed), Arc::clone(&raw));
    receiver.subscribe::<Probe, _>("PROBE", move |_, m| t.lock().unwrap().push(m)).unwrap();
    receiver.subscribe_raw(".*", move |m| r.lock().unwrap().push(m.channel.to_string())).unwrap();
    let sent: Vec<Probe> = (0..5).map(Probe::sample).collect();
    for m in &sent {
        sender.publish("PROBE", m).unwrap();
    }
    assert!(receiver.handle_until(Duration::from_secs(5), || typed.lock().unwrap().len() == sent.len()).unwrap());
    assert_eq!(*typed.lock().unwrap(), sent);
    // liblcm's LCM_SELF_TEST start-up message is never delivered.
    assert!(raw.lock().unwrap().iter().all(|c| c == "PROBE"), "{:?}", raw.lock().unwrap());
}

#[test]
fn udpm_honours_lcm_default_url() {
    if !run_in_netns("udpm_honours_lcm_default_url") {
        return;
    }
    // Setting the variable is safe: no other test of this binary reads it.
    let url = &test_url("udpm_honours_lcm_default_url");
    std::env::set_var("LCM_DEFAULT_URL", url);
    let mut receiver = Lcm::from_env().unwrap();
    assert_eq!(receiver.url(), url);
    let other = Lcm::new(&test_url("udpm_honours_lcm_default_url: another port")).unwrap();
    let sender = Lcm::new(url).unwrap();
    let got = Arc::new(Mutex::new(Vec::new()));
    let g = Arc::clone(&got);
    receiver.subscribe::<Probe, _>("PROBE", move |_, m| g.lock().unwrap().push(m.seq)).unwrap();
    other.publish("PROBE", &Probe::sample(1)).unwrap(); // another group: not received
    sender.publish("PROBE", &Probe::sample(2)).unwrap();
    assert!(receiver.handle_until(Duration::from_secs(5), || !got.lock().unwrap().is_empty()).unwrap());
    while receiver.handle_timeout(Duration::from_millis(200)).unwrap() {}
    assert_eq!(*got.lock().unwrap(), [2]);
}
