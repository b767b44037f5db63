//! The grasp-selection process (`grasping::node::GraspingNode`) over `memq://`
//! behind the simulator's depth publisher and the perception node, all stepped
//! in one process:
//!
//! - an unseen procedural dining chair (dining:3), rendered by both cameras and
//!   segmented by perception, gives a `dual_grasp_set_t` whose ranking equals the
//!   offline `detect` (as `chairlift-grasping detect` runs it) on the very cloud
//!   perception published — first grasp identical, arms named "a"/"b", best first,
//!   the template's name, the registration RMS — and a DETECT status with the
//!   timings;
//! - garbage, a foreign message and a cloud in a camera frame on the cloud
//!   channel before it are logged and skipped, and the node keeps serving;
//! - the process sends its heartbeat.
//!
//! The database is one small template (dining:0) built in the test with an
//! evaluation budget (seconds, not minutes).

#![allow(non_snake_case)]

use std::sync::{Arc, Mutex};
use std::time::Duration;

use geometry::chair::{Chair, ChairKind};
use grasping::database::Template;
use grasping::detect::{detect, DetectParams};
use grasping::node::{cloud_from_msg, GraspingConfig, GraspingNode, PROCESS_NAME, STAGE_NAMES};
use lcmtypes::channels::{self, channel};
use lcmtypes::transport::Lcm;
use lcmtypes::{DualGraspSet, EpisodeStatus, Heartbeat, Message, PointCloud};
use perception::node::{NodeConfig, PerceptionNode};
use perception::segmentation::SegmentParams;
use sim::camera::KinectModel;
use sim::node::{DepthPublisher, DepthPublisherConfig};
use sim::scene::Scene;

const T0: i64 = 1_800_000_000_000_000;

/// dining:0 with cell-aware hypotheses and a small evaluation budget.
fn template() -> Template {
    tests::cell_template(ChairKind::Dining, 0)
}

#[derive(Default)]
struct Seen {
    clouds: Vec<PointCloud>,
    sets: Vec<DualGraspSet>,
    detect_statuses: Vec<EpisodeStatus>,
    heartbeats: Vec<Heartbeat>,
}

fn drain(lcm: &mut Lcm) {
    while lcm.handle_timeout(Duration::ZERO).expect("the watchers' messages decode") {}
}

#[test]
fn segmented_chair_over_memq_gets_the_offline_detection() {
    let prefix = "BUSGRASP_";
    let templates = vec![template()];
    assert!(!templates[0].grasps.is_empty());
    let mut lcm = Lcm::new("memq://").unwrap();
    let mesh = Chair::generate(ChairKind::Dining, 3).mesh();
    let depth_config = DepthPublisherConfig { prefix: prefix.into(), rate_hz: 2.0, frames: 0, seed: 5, model: KinectModel::default() };
    let mut sim = DepthPublisher::new(Scene::new(&mesh).unwrap(), depth_config, lcm.publisher()).unwrap();
    let pconfig = NodeConfig { prefix: prefix.into(), params: SegmentParams::default(), pair_tolerance_us: 20_000 };
    let mut perception = PerceptionNode::new(&mut lcm, pconfig).unwrap();
    let params = DetectParams::default();
    let gconfig = GraspingConfig { prefix: prefix.into(), params: params.clone() };
    let mut grasping = GraspingNode::new(&mut lcm, templates.clone(), gconfig).unwrap();

    let seen = Arc::new(Mutex::new(Seen::default()));
    let s = Arc::clone(&seen);
    lcm.subscribe::<DualGraspSet, _>(&channel(prefix, channels::GRASPS), move |_, m| s.lock().unwrap().sets.push(m)).unwrap();
    let s = Arc::clone(&seen);
    lcm.subscribe::<EpisodeStatus, _>(&channel(prefix, channels::EPISODE_STATUS), move |_, m| {
        if m.stage == EpisodeStatus::STAGE_DETECT {
            s.lock().unwrap().detect_statuses.push(m)
        }
    })
    .unwrap();
    let s = Arc::clone(&seen);
    lcm.subscribe::<Heartbeat, _>(&channel(prefix, channels::HEARTBEAT), move |_, m| s.lock().unwrap().heartbeats.push(m)).unwrap();

    // Bad input first: garbage, a foreign type, a camera-frame cloud (only the node listens there yet).
    let cloud_channel = channel(prefix, channels::CLOUD_CHAIR);
    lcm.publish_raw(&cloud_channel, b"not an lcm message").unwrap();
    lcm.publish_raw(&cloud_channel, &Heartbeat::default().encode()).unwrap();
    let cam = PointCloud { frame: "cam0".into(), num_points: 1, points: vec![[0.0, 0.0, 1.0]], ..Default::default() };
    lcm.publish(&cloud_channel, &cam).unwrap();
    grasping.step(&mut lcm, Duration::ZERO).unwrap();
    assert_eq!(grasping.stats().bad_messages, 3, "{:?}", grasping.last_error());
    drain(&mut lcm);
    // (watching the cloud channel only now: a watcher's failed decodes count as the node's in one process)
    let s = Arc::clone(&seen);
    lcm.subscribe::<PointCloud, _>(&channel(prefix, channels::CLOUD_CHAIR), move |_, m| s.lock().unwrap().clouds.push(m)).unwrap();

    // The scene: frames -> perception -> cloud -> grasping.
    assert_eq!(sim.step(T0).unwrap().frame, Some(0));
    perception.step(&mut lcm, Duration::ZERO).unwrap();
    grasping.step(&mut lcm, Duration::ZERO).unwrap();
    drain(&mut lcm);

    let seen = seen.lock().unwrap();
    assert_eq!(seen.clouds.len(), 1, "perception published the chair");
    assert_eq!(grasping.stats().clouds, 1);
    assert_eq!(grasping.stats().bad_messages, 3, "the valid cloud is not a bad message");
    assert_eq!(seen.sets.len(), 1, "one grasp set: {:?}", seen.detect_statuses);
    let set = &seen.sets[0];

    // The offline detection on the same cloud.
    let observed = cloud_from_msg(&seen.clouds[0]).unwrap();
    let offline = detect(&templates, &observed, &params).unwrap();
    eprintln!(
        "offline: template {}, {} grasps ({} reachable), residual {:.4} m, coverage {:.2}; online: {} grasps, RMS {:.4} m",
        offline.template,
        offline.grasps.len(),
        offline.grasps.iter().filter(|g| g.reachable()).count(),
        offline.registration.residual,
        offline.registration.coverage,
        set.num_grasps,
        set.registration_rms
    );
    assert_eq!(set.utime, T0, "stamped with the observation's time");
    assert_eq!(set.template_name, "dining:0");
    assert_eq!(set.num_grasps as usize, offline.grasps.len());
    assert!(set.registration_rms > 0.0 && set.registration_rms < 0.03, "RMS {}", set.registration_rms);
    let mut previous_reachable = true;
    for (msg, g) in set.grasps.iter().zip(&offline.grasps) {
        assert_eq!((msg.q, msg.v1, msg.epsilon, msg.reachable), (g.grasp.q, g.grasp.v1, g.grasp.epsilon, g.reachable()));
        assert!(previous_reachable || !msg.reachable, "reachable grasps first");
        previous_reachable = msg.reachable;
        for ((m, a), arm) in msg.arms.iter().zip(&g.grasp.arms).zip(g.arms()) {
            let t = a.X_WG.translation.vector;
            assert_eq!(m.position, [t.x, t.y, t.z], "TCP of the same grasp, bit for bit");
            assert_eq!(m.arm, arm.unwrap().name());
            assert_eq!(m.contacts[0].position, [a.contacts[0].p.x, a.contacts[0].p.y, a.contacts[0].p.z]);
        }
    }
    let best = &set.grasps[0];
    assert!(best.reachable, "the first grasp is reachable");
    let (poses, named) = control::bus::translate::dual_grasp_poses(best).unwrap();
    let names = named.map(|a| a.map(|a| a.name()));
    assert_eq!(names, [Some(best.arms[0].arm.as_str()), Some(best.arms[1].arm.as_str())], "control reads the arms as named");
    assert!(matches!(names, [Some("a"), Some("b")] | [Some("b"), Some("a")]), "one grasp per arm: {names:?}");
    for (x, a) in poses.iter().zip(&offline.grasps[0].grasp.arms) {
        assert_eq!(x.translation.vector, a.X_WG.translation.vector, "control reads the offline first grasp's TCPs");
    }

    let st = &seen.detect_statuses;
    assert_eq!(st.len(), 1);
    assert_eq!((st[0].outcome, st[0].reason.as_str(), st[0].utime), (EpisodeStatus::OUTCOME_SUCCESS, "", T0));
    let names: Vec<&str> = st[0].stage_names.iter().map(String::as_str).collect();
    assert_eq!(names, STAGE_NAMES);
    assert!(st[0].stage_seconds.iter().all(|s| s.is_finite() && *s >= 0.0) && st[0].stage_seconds[3] > 0.0);
    // about once a second (wall clock): at least the first step's, numbered from 0
    let beats: Vec<i64> = seen.heartbeats.iter().filter(|h| h.process == PROCESS_NAME).map(|h| h.sequence).collect();
    assert!(!beats.is_empty() && beats.iter().enumerate().all(|(k, s)| *s == k as i64), "{beats:?}");
}
