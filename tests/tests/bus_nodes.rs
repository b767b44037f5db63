//! The first two LCM processes, run in one process over `memq://` by driving
//! their step functions: the simulator's depth publisher and the perception node.
//!
//! - A rendered procedural chair goes sim → depth_frame_t → perception →
//!   point_cloud_t, and the published object cloud is exactly what the offline
//!   pipeline (render_scene + segment, as `chairlift-sim render` and
//!   `chairlift-perception segment` do) gives on the same frame; the status
//!   carries every stage's timing; both processes send heartbeats; the frame
//!   schedule keeps the rate.
//! - Truncated, foreign and invalid messages on the depth channels are logged and
//!   skipped; a pair that cannot be segmented gives a FAILURE status with the
//!   reason; a valid pair after all that still gives a cloud.

#![allow(non_snake_case)]

use std::sync::{Arc, Mutex};
use std::time::Duration;

use lcmtypes::channels::{self, channel};
use lcmtypes::transport::Lcm;
use lcmtypes::{EpisodeStatus, Heartbeat, Message, PointCloud};
use perception::depth::{frame_to_msg, DepthFrame};
use perception::node::{NodeConfig, PerceptionNode, STAGE_NAMES};
use perception::segmentation::{segment, SegmentParams, View};
use sim::camera::{render_scene, KinectModel};
use sim::node::{frame_seed, DepthPublisher, DepthPublisherConfig};
use sim::scene::{default_camera_poses, Scene};

const T0: i64 = 1_800_000_000_000_000;

/// Everything published on the cloud, status and heartbeat channels.
#[derive(Default)]
struct Seen {
    clouds: Vec<PointCloud>,
    statuses: Vec<EpisodeStatus>,
    heartbeats: Vec<Heartbeat>,
}

fn watch(lcm: &mut Lcm, prefix: &str) -> Arc<Mutex<Seen>> {
    let seen = Arc::new(Mutex::new(Seen::default()));
    let s = Arc::clone(&seen);
    lcm.subscribe::<PointCloud, _>(&channel(prefix, channels::CLOUD_CHAIR), move |_, m| s.lock().unwrap().clouds.push(m)).unwrap();
    let s = Arc::clone(&seen);
    lcm.subscribe::<EpisodeStatus, _>(&channel(prefix, channels::EPISODE_STATUS), move |_, m| s.lock().unwrap().statuses.push(m))
        .unwrap();
    let s = Arc::clone(&seen);
    lcm.subscribe::<Heartbeat, _>(&channel(prefix, channels::HEARTBEAT), move |_, m| s.lock().unwrap().heartbeats.push(m)).unwrap();
    seen
}

/// Delivers what is still queued (the perception node's own output).
fn drain(lcm: &mut Lcm) {
    while lcm.handle_timeout(Duration::ZERO).expect("the watchers' messages decode") {}
}

fn nodes(prefix: &str, chair: &str, seed: u64) -> (Lcm, DepthPublisher, PerceptionNode, Arc<Mutex<Seen>>) {
    let mut lcm = Lcm::new("memq://").unwrap();
    let mesh = chair.parse::<geometry::ChairSpec>().unwrap().generate().mesh();
    let config = DepthPublisherConfig { prefix: prefix.into(), rate_hz: 2.0, frames: 0, seed, model: KinectModel::default() };
    let sim = DepthPublisher::new(Scene::new(&mesh).unwrap(), config, lcm.publisher()).unwrap();
    let node_config = NodeConfig { prefix: prefix.into(), params: SegmentParams::default(), pair_tolerance_us: 20_000 };
    let node = PerceptionNode::new(&mut lcm, node_config).unwrap();
    let seen = watch(&mut lcm, prefix);
    (lcm, sim, node, seen)
}

/// The offline pipeline on frame `index` of a run with `seed`.
fn offline_object(chair: &str, seed: u64, index: u64) -> geometry::PointCloud {
    let mesh = chair.parse::<geometry::ChairSpec>().unwrap().generate().mesh();
    let scene = Scene::new(&mesh).unwrap();
    let views: Vec<View> = render_scene(&scene, &KinectModel::default(), &default_camera_poses(), frame_seed(seed, index))
        .into_iter()
        .map(|c| View { name: c.info.name.clone(), X_WC: c.info.X_WC().unwrap(), intrinsics: c.info.intrinsics, cloud: c.cloud })
        .collect();
    segment(&views, &SegmentParams::default()).unwrap().object
}

#[test]
fn sim_and_perception_over_memq_publish_the_offline_segmentation() {
    let (chair, seed) = ("dining:3", 7);
    let (mut lcm, mut sim, mut node, seen) = nodes("BUSTEST1_", chair, seed);

    let r = sim.step(T0).unwrap();
    assert_eq!(r.frame, Some(0));
    assert!(r.heartbeat);
    assert_eq!(r.next_due, Some(T0 + 500_000), "2 Hz");
    node.step(&mut lcm, Duration::ZERO).unwrap();
    drain(&mut lcm);

    let expected = offline_object(chair, seed, 0);
    {
        let seen = seen.lock().unwrap();
        assert_eq!(seen.clouds.len(), 1, "one pair, one cloud");
        let cloud = &seen.clouds[0];
        assert_eq!((cloud.utime, cloud.frame.as_str(), cloud.source.as_str()), (T0, "world", "segment"));
        assert!(expected.points.len() > 1000, "the chair is seen: {}", expected.points.len());
        assert_eq!(cloud.num_points as usize, expected.points.len(), "online = offline point count");
        assert_eq!(cloud.num_normals, cloud.num_points, "with normals");
        for (got, want) in cloud.points.iter().zip(&expected.points) {
            let d = ((got[0] as f64 - want.x).powi(2) + (got[1] as f64 - want.y).powi(2) + (got[2] as f64 - want.z).powi(2)).sqrt();
            assert!(d < 1e-5, "online point {got:?} vs offline {want:?}");
        }
        // the chair, not the floor: every point above it, inside the chair's footprint
        assert!(cloud.points.iter().all(|p| p[2] > 0.02 && p[0].abs() < 0.6 && p[1].abs() < 0.6));

        assert_eq!(seen.statuses.len(), 1);
        let st = &seen.statuses[0];
        assert_eq!((st.stage, st.outcome, st.reason.as_str()), (EpisodeStatus::STAGE_SEGMENT, EpisodeStatus::OUTCOME_SUCCESS, ""));
        assert_eq!(st.utime, T0);
        let names: Vec<&str> = st.stage_names.iter().map(String::as_str).collect();
        assert_eq!(names, STAGE_NAMES);
        assert_eq!(st.num_timings as usize, STAGE_NAMES.len());
        assert!(st.stage_seconds.iter().all(|s| s.is_finite() && *s >= 0.0), "{:?}", st.stage_seconds);
        // segment_total covers merge..normals
        let total = *st.stage_seconds.last().unwrap();
        let parts: f64 = st.stage_seconds[1..STAGE_NAMES.len() - 1].iter().sum();
        assert!(total >= parts * 0.999 && total > 0.0, "total {total} parts {parts}");
        assert!(st.stage_seconds[0] > 0.0, "converting 2 x 300k pixels takes time");

        let from = |p: &str| seen.heartbeats.iter().filter(|h| h.process == p).count();
        assert_eq!(from("chairlift-sim"), 1);
        assert_eq!(from("chairlift-perception"), 1);
    }

    // The schedule: nothing before the period is over, then frame 1 with its own noise.
    let r = sim.step(T0 + 499_999).unwrap();
    assert_eq!((r.frame, r.heartbeat), (None, false));
    let r = sim.step(T0 + 500_000).unwrap();
    assert_eq!(r.frame, Some(1));
    node.step(&mut lcm, Duration::ZERO).unwrap();
    drain(&mut lcm);
    let seen = seen.lock().unwrap();
    assert_eq!(seen.clouds.len(), 2);
    assert_eq!(seen.clouds[1].utime, T0 + 500_000);
    assert_ne!(seen.clouds[1].points, seen.clouds[0].points, "fresh noise per frame");
    assert_eq!(node.stats().pairs, 2);
    assert_eq!(node.stats().bad_messages, 0);
    drop(seen);

    // Far behind (10 s late): one frame now, then the schedule restarts from now
    // instead of bursting the missed frames; a heartbeat is due again.
    let late = T0 + 10_000_000;
    let r = sim.step(late).unwrap();
    assert_eq!((r.frame, r.heartbeat, r.next_due), (Some(2), true, Some(late + 500_000)));
    assert_eq!(sim.step(late + 1).unwrap().frame, None);
}

#[test]
fn bad_messages_are_logged_and_the_node_keeps_serving() {
    let prefix = "BUSTEST2_";
    let (mut lcm, mut sim, mut node, seen) = nodes(prefix, "stool:1", 3);
    let cam0 = channel(prefix, channels::DEPTH_CAM0);
    let cam1 = channel(prefix, channels::DEPTH_CAM1);
    let publisher = lcm.publisher();

    // A real frame's bytes cut short, a heartbeat on a depth channel, and a frame
    // that decodes but is not a pose (zero quaternion).
    let info = sim.cameras()[0].clone();
    let blank = DepthFrame { width: 640, height: 480, depth_mm: vec![0; 640 * 480] };
    let good = frame_to_msg(&blank, &info, 0, T0).unwrap().encode();
    publisher.publish_raw(&cam0, &good[..good.len() / 2]).unwrap();
    publisher.publish(&cam1, &Heartbeat { process: "intruder".into(), ..Default::default() }).unwrap();
    let mut not_a_pose = frame_to_msg(&blank, &info, 0, T0).unwrap();
    not_a_pose.X_WC.quaternion = [0.0; 4];
    publisher.publish(&cam0, &not_a_pose).unwrap();
    node.step(&mut lcm, Duration::ZERO).unwrap();
    drain(&mut lcm);
    assert_eq!(node.stats().bad_messages, 3);
    assert_eq!(node.stats().frames, 0);
    assert!(node.last_error().unwrap().contains(&cam0) && node.last_error().unwrap().contains("X_WC"), "{:?}", node.last_error());
    assert!(seen.lock().unwrap().statuses.is_empty(), "bad messages are not pairs");

    // A pair with no returns at all: a FAILURE status naming the reason, no cloud.
    for (i, ch) in [&cam0, &cam1].into_iter().enumerate() {
        publisher.publish(ch, &frame_to_msg(&blank, &sim.cameras()[i], i as i32, T0 - 1_000_000).unwrap()).unwrap();
    }
    node.step(&mut lcm, Duration::ZERO).unwrap();
    drain(&mut lcm);
    {
        let seen = seen.lock().unwrap();
        assert!(seen.clouds.is_empty());
        assert_eq!(seen.statuses.len(), 1);
        let st = &seen.statuses[0];
        assert_eq!(st.outcome, EpisodeStatus::OUTCOME_FAILURE);
        assert!(st.reason.contains("empty"), "{}", st.reason);
        assert_eq!(st.stage_names, vec!["to_cloud".to_string()]);
    }

    // A valid pair from the simulator after all that still gives a cloud.
    sim.step(T0).unwrap();
    node.step(&mut lcm, Duration::ZERO).unwrap();
    drain(&mut lcm);
    let seen = seen.lock().unwrap();
    assert_eq!(seen.clouds.len(), 1);
    assert!(seen.clouds[0].num_points > 250, "{}", seen.clouds[0].num_points);
    assert_eq!(seen.statuses.last().unwrap().outcome, EpisodeStatus::OUTCOME_SUCCESS);
    assert_eq!(node.stats().pairs, 2);
    assert_eq!(node.stats().failures, 1);
}
