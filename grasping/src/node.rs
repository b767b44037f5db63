//! The grasp-selection process on the bus (`chairlift-grasping run`): a thin
//! translation layer over [`crate::detect::detect`].
//!
//! - Subscribes to `CHAIRLIFT_CLOUD_CHAIR` (`point_cloud_t`: the segmented chair,
//!   world frame, with normals, from perception).
//! - Every cloud is checked ([`cloud_from_msg`]: frame "world", normals count,
//!   finite points); one that does not decode (truncated, foreign type) or does
//!   not check is logged on stderr, counted and skipped: the node keeps serving.
//! - Detection runs with the reachability ranking, as `chairlift-grasping detect`
//!   does by default. When several clouds wait at one step, only the newest is
//!   detected on (the others are counted as superseded): a detection takes
//!   longer than perception's frame period, and the newest scene is the one to
//!   act on.
//! - Result on `CHAIRLIFT_GRASPS` (`dual_grasp_set_t`, [`grasp_set_msg`]: ranked
//!   best first, arms assigned "a"/"b") and an `episode_status_t` with stage
//!   `DETECT`: outcome SUCCESS with the timings of [`STAGE_NAMES`], or FAILURE
//!   with the reason. No grasp set is published on failure: no template, empty
//!   cloud, the fit refused by the confidence check, no grasp surviving the
//!   transfer, or none of them reachable — a set is only sent when executing
//!   its first grasp makes sense.
//! - A `heartbeat_t` (process `chairlift-grasping`) about once a second.
//!
//! [`GraspingNode::step`] does one round (handle the bus up to a timeout, then
//! the received clouds, then the heartbeat), so tests and a one-process batch
//! run drive it directly.

#![allow(non_snake_case)] // frame names: X_WG (DESIGN.md §1)

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use lcmtypes::channels;
use lcmtypes::transport::{error_chain, BusError, Lcm, Publisher};
use nalgebra::Point3;

use perception::node::{utime_now, Heartbeat};

use crate::analysis::{analyse_grasp, ContactModel};
use crate::database::Template;
use crate::detect::{detect, DetectParams, DetectResult, DetectedGrasp};
use crate::synthesis::ArmGrasp;

/// Process name in heartbeats.
pub const PROCESS_NAME: &str = "chairlift-grasping";

/// Names of the timings of a successful detection's status, in order (`stage_names`).
pub const STAGE_NAMES: [&str; 4] = ["matching", "transfer", "reachability", "detect_total"];

/// Settings of the node.
#[derive(Debug, Clone)]
pub struct GraspingConfig {
    pub prefix: String,
    pub params: DetectParams,
}

/// What became of one cloud.
#[derive(Debug, Clone)]
pub enum CloudOutcome {
    /// Detected and published: the grasp set and the SUCCESS status.
    Published { utime: i64, set: lcmtypes::DualGraspSet, status: lcmtypes::EpisodeStatus },
    /// No grasp set; the FAILURE status with the reason was published.
    Failed { utime: i64, status: lcmtypes::EpisodeStatus },
}

/// Counters, for the heartbeat state, the `--json` summary and tests.
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize)]
pub struct NodeStats {
    pub clouds: u64,
    pub bad_messages: u64,
    /// Clouds not detected on because a newer one arrived in the same step.
    pub superseded: u64,
    pub grasp_sets: u64,
    pub failures: u64,
}

type Inbox = Arc<Mutex<Vec<lcmtypes::PointCloud>>>;

pub struct GraspingNode {
    templates: Vec<Template>,
    config: GraspingConfig,
    publisher: Publisher,
    cloud_channel: String,
    grasps_channel: String,
    status_channel: String,
    inbox: Inbox,
    heartbeat: Heartbeat,
    stats: NodeStats,
    last_error: Option<String>,
    outcomes: Vec<CloudOutcome>,
}

impl GraspingNode {
    /// Subscribes to the chair-cloud channel of `lcm` (under the prefix).
    pub fn new(lcm: &mut Lcm, templates: Vec<Template>, config: GraspingConfig) -> Result<Self, BusError> {
        let cloud_channel = channels::channel(&config.prefix, channels::CLOUD_CHAIR);
        let inbox: Inbox = Arc::default();
        {
            let inbox = Arc::clone(&inbox);
            lcm.subscribe::<lcmtypes::PointCloud, _>(&cloud_channel, move |_, msg| {
                inbox.lock().unwrap_or_else(|e| e.into_inner()).push(msg);
            })?;
        }
        Ok(GraspingNode {
            grasps_channel: channels::channel(&config.prefix, channels::GRASPS),
            status_channel: channels::channel(&config.prefix, channels::EPISODE_STATUS),
            heartbeat: Heartbeat::new(PROCESS_NAME, &config.prefix),
            publisher: lcm.publisher(),
            cloud_channel,
            templates,
            config,
            inbox,
            stats: NodeStats::default(),
            last_error: None,
            outcomes: Vec::new(),
        })
    }

    pub fn stats(&self) -> &NodeStats {
        &self.stats
    }

    pub fn cloud_channel(&self) -> &str {
        &self.cloud_channel
    }

    /// The last problem logged (bad message, failed detection), if any.
    pub fn last_error(&self) -> Option<&str> {
        self.last_error.as_deref()
    }

    /// The clouds handled since the last call, oldest first.
    pub fn take_outcomes(&mut self) -> Vec<CloudOutcome> {
        std::mem::take(&mut self.outcomes)
    }

    fn log(&mut self, message: String) {
        eprintln!("{PROCESS_NAME}: {message}");
        self.last_error = Some(message);
    }

    /// One round: handle the bus for up to `timeout` (every message waiting, then
    /// at most `timeout` for a new one), detect on the newest cloud received, send
    /// the heartbeat if due. Only a failure to publish is an error; bad input is logged.
    pub fn step(&mut self, lcm: &mut Lcm, timeout: Duration) -> Result<(), BusError> {
        for e in lcm.serve(timeout, 64)? {
            self.stats.bad_messages += 1;
            self.log(format!("ignoring a message: {}", error_chain(&e)));
        }
        let received = std::mem::take(&mut *self.inbox.lock().unwrap_or_else(|e| e.into_inner()));
        let mut newest: Option<(i64, Vec<Point3<f64>>)> = None;
        for msg in received {
            match cloud_from_msg(&msg) {
                Ok(points) => {
                    self.stats.clouds += 1;
                    if newest.replace((msg.utime, points)).is_some() {
                        self.stats.superseded += 1;
                    }
                }
                Err(e) => {
                    self.stats.bad_messages += 1;
                    self.log(format!("ignoring a cloud on {}: {e}", self.cloud_channel));
                }
            }
        }
        if let Some((utime, points)) = newest {
            self.on_cloud(utime, &points)?;
        }
        let s = &self.stats;
        let state = format!(
            "serving: {} clouds, {} grasp sets, {} failures, {} bad messages",
            s.clouds, s.grasp_sets, s.failures, s.bad_messages
        );
        self.heartbeat.tick(&self.publisher, utime_now(), &state)?;
        Ok(())
    }

    /// Detection on one checked cloud (world frame) observed at `utime`; publishes
    /// the grasp set and the status, or only the FAILURE status.
    pub fn on_cloud(&mut self, utime: i64, observed: &[Point3<f64>]) -> Result<(), BusError> {
        let t = Instant::now();
        let result = detect(&self.templates, observed, &self.config.params);
        let total = t.elapsed().as_secs_f64();
        let verdict = match result {
            Err(e) => Err(format!("detect: {e}")),
            Ok(r) => match refusal(&r) {
                Some(reason) => Err(reason),
                None => {
                    let rms = registration_rms(observed, &r.present_cloud());
                    grasp_set_msg(&r, &self.templates[r.template_index], &self.config.params, rms, utime)
                        .map(|set| (set, r.seconds))
                        .map_err(|e| format!("detect: {e}"))
                }
            },
        };
        let outcome = match verdict {
            Ok((set, seconds)) => {
                self.publisher.publish(&self.grasps_channel, &set)?;
                let timings = [seconds.matching, seconds.transfer, seconds.reachability, seconds.total];
                let status = status_msg(utime, Ok(timings));
                self.publisher.publish(&self.status_channel, &status)?;
                self.stats.grasp_sets += 1;
                CloudOutcome::Published { utime, set, status }
            }
            Err(reason) => {
                self.stats.failures += 1;
                self.log(format!("cloud at utime {utime}: {reason}"));
                let status = status_msg(utime, Err((&reason, total)));
                self.publisher.publish(&self.status_channel, &status)?;
                CloudOutcome::Failed { utime, status }
            }
        };
        self.outcomes.push(outcome);
        Ok(())
    }
}


/// The points of a `point_cloud_t` in the world frame, checked: frame "world",
/// 0 or one normal per point, finite coordinates. An empty cloud passes (its
/// detection fails with a FAILURE status, which is data, not a bad message).
pub fn cloud_from_msg(msg: &lcmtypes::PointCloud) -> Result<Vec<Point3<f64>>, String> {
    if msg.frame != "world" {
        return Err(format!("frame {:?}: grasp detection needs the cloud in \"world\"", msg.frame));
    }
    if msg.points.len() != msg.num_points.max(0) as usize {
        return Err(format!("num_points = {} but {} points", msg.num_points, msg.points.len()));
    }
    if msg.num_normals != 0 && msg.num_normals != msg.num_points {
        return Err(format!("num_normals = {} must be 0 or num_points = {}", msg.num_normals, msg.num_points));
    }
    msg.points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            if p.iter().all(|v| v.is_finite()) {
                Ok(Point3::new(p[0] as f64, p[1] as f64, p[2] as f64))
            } else {
                Err(format!("point {i} is not finite: {p:?}"))
            }
        })
        .collect()
}

/// Why a detection that ran is not worth executing (no grasp set is sent), if so.
pub fn refusal(r: &DetectResult) -> Option<String> {
    let g = &r.registration;
    if !g.accepted {
        return Some(format!(
            "refused: template {} fits poorly (coverage {:.2}, residual {:.4} m, fit {:.4} m, confidence {:.2})",
            r.template, g.coverage, g.residual, g.fit, g.confidence
        ));
    }
    let d = &r.dropped;
    if r.grasps.is_empty() {
        return Some(format!(
            "no grasp of template {} survived the transfer ({} in the database; dropped: {} open collision, {} no contact, {} grippers collide, {} no force closure, {} degenerate)",
            r.template, d.template_grasps, d.open_collision, d.no_contact, d.grippers_collide, d.no_force_closure, d.degenerate
        ));
    }
    if !r.grasps.iter().any(DetectedGrasp::reachable) {
        return Some(format!("none of the {} transferred grasps of template {} is reachable by the arms", r.grasps.len(), r.template));
    }
    None
}

/// Root mean square of the observed points' distances to the nearest point of
/// the registered (warped) template cloud, metres; 0 for an empty observation.
pub fn registration_rms(observed: &[Point3<f64>], warped: &[Point3<f64>]) -> f64 {
    if observed.is_empty() || warped.is_empty() {
        return 0.0;
    }
    let sum: f64 = observed
        .iter()
        .map(|p| warped.iter().map(|q| (p - q).norm_squared()).fold(f64::INFINITY, f64::min))
        .sum();
    (sum / observed.len() as f64).sqrt()
}

/// `DetectResult` → `dual_grasp_set_t`: every ranked grasp in order (best first),
/// the template's name and the registration RMS (m). Per dual grasp: q, v1,
/// epsilon (pair metrics on the reconstruction), q_reach and reachable; per arm:
/// the assigned arm ("a"/"b", "" when reachability was not run), TCP position and
/// rotation (rows; columns = TCP x, y, z in W), the opening (the gripper's full
/// opening before closing), both contacts (`contacts[0]` the +y pad =
/// `FINGER_RIGHT`, `contacts[1]` the -y pad = `FINGER_LEFT`; the chair's outward
/// normal) and the single gripper's own analysis on the reconstruction's contact
/// model (two hard contacts cannot resist a torque about the line through them,
/// so `force_closure` is false and `epsilon` 0 for a single arm; `v1` is its hull
/// volume). The per-arm `quality` is that arm's term of Q_reach,
/// w_pos (1 - |p - b| / r) + w_ang (1 - angle_xy / phi), 0 without reachability.
pub fn grasp_set_msg(r: &DetectResult, template: &Template, p: &DetectParams, registration_rms: f64, utime: i64) -> Result<lcmtypes::DualGraspSet, String> {
    let model = &r.contact_model;
    let opening = template.gripper.max_opening;
    let grasps: Vec<lcmtypes::DualGrasp> = r
        .grasps
        .iter()
        .map(|g| {
            let arms = g.arms();
            let one = |i: usize| {
                let quality = match (&g.reach, &p.reach) {
                    (Some(reach), Some(cfg)) => {
                        let rep = &reach.grasps[i];
                        cfg.w_pos * (1.0 - rep.distance / cfg.r) + cfg.w_ang * (1.0 - rep.angle_xy_deg.to_radians() / cfg.phi)
                    }
                    _ => 0.0,
                };
                grasp_msg(&g.grasp.arms[i], arms[i].map(|a| a.name()).unwrap_or(""), opening, model, quality, utime)
            };
            lcmtypes::DualGrasp {
                utime,
                arms: [one(0), one(1)],
                q: g.grasp.q,
                v1: g.grasp.v1,
                epsilon: g.grasp.epsilon,
                q_reach: g.reach.as_ref().map_or(0.0, |x| x.q_reach),
                reachable: g.reachable(),
            }
        })
        .collect();
    Ok(lcmtypes::DualGraspSet {
        utime,
        template_name: r.template.clone(),
        registration_rms,
        num_grasps: grasps.len() as i32,
        grasps,
    })
}

/// One arm's grasp as `grasp_t`.
fn grasp_msg(a: &ArmGrasp, arm: &str, opening: f64, model: &ContactModel, quality: f64, utime: i64) -> lcmtypes::Grasp {
    let m = a.X_WG.rotation.to_rotation_matrix().into_inner();
    let t = a.X_WG.translation.vector;
    let single = analyse_grasp(&a.contacts, model);
    let fingers = [lcmtypes::Contact::FINGER_RIGHT, lcmtypes::Contact::FINGER_LEFT];
    let contacts: Vec<lcmtypes::Contact> = a
        .contacts
        .iter()
        .zip(fingers)
        .map(|(c, finger)| lcmtypes::Contact { finger, position: [c.p.x, c.p.y, c.p.z], normal: [c.n.x, c.n.y, c.n.z] })
        .collect();
    lcmtypes::Grasp {
        utime,
        arm: arm.to_string(),
        position: [t.x, t.y, t.z],
        rotation: std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)])),
        opening,
        num_contacts: contacts.len() as i32,
        contacts,
        force_closure: single.force_closure,
        epsilon: single.epsilon,
        v1: single.v1,
        quality,
    }
}

/// The status of one detection: stage DETECT, SUCCESS with the timings (s) of
/// [`STAGE_NAMES`], or FAILURE with the reason and the time it took (`detect_total`).
pub fn status_msg(utime: i64, result: Result<[f64; 4], (&str, f64)>) -> lcmtypes::EpisodeStatus {
    let (outcome, reason, names, seconds): (i8, String, Vec<String>, Vec<f64>) = match result {
        Ok(t) => (lcmtypes::EpisodeStatus::OUTCOME_SUCCESS, String::new(), STAGE_NAMES.iter().map(|s| s.to_string()).collect(), t.to_vec()),
        Err((reason, total)) => (lcmtypes::EpisodeStatus::OUTCOME_FAILURE, reason.to_string(), vec![STAGE_NAMES[3].to_string()], vec![total]),
    };
    lcmtypes::EpisodeStatus {
        utime,
        episode_id: format!("detect@{utime}"),
        stage: lcmtypes::EpisodeStatus::STAGE_DETECT,
        outcome,
        reason,
        num_timings: seconds.len() as i32,
        stage_names: names,
        stage_seconds: seconds,
        ..Default::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::Contact;
    use crate::synthesis::DualGrasp;
    use control::collision::Scene;
    use control::reach::{assess_dual, ReachConfig};
    use nalgebra::{Isometry3, Vector3};

    /// A database-like template: dining:0 mesh and a 400-point surface cloud, no grasps.
    fn dining_template() -> Template {
        let mesh = geometry::chair::Chair::generate(geometry::chair::ChairKind::Dining, 0).mesh();
        let cloud = geometry::sampling::sample_surface(&mesh, 400, 3);
        Template {
            name: "dining:0".into(),
            source: "dining:0".into(),
            mesh: crate::database::StoredMesh { vertices: mesh.vertices.clone(), triangles: mesh.triangles.clone() },
            cloud: crate::database::StoredCloud { points: cloud.points.clone(), normals: cloud.normals.clone().unwrap() },
            gripper: crate::gripper::GripperParams::robotiq_2f140(),
            contact_model: ContactModel { mu: 0.8, com: Point3::new(0.0, 0.0, 0.4), r: 0.8 },
            sampler: Default::default(),
            synthesis: Default::default(),
            counts: Default::default(),
            seed: 0,
            grasps: vec![],
        }
    }

    /// Two seat-rim grasps of dining:0 as detected grasps, with the cell's real reachability.
    fn result(t: &Template) -> DetectResult {
        let chair = geometry::chair::Chair::generate(geometry::chair::ChairKind::Dining, 0);
        let rim = control::bench::seat_rim_grasps(&chair, 8);
        let arm = |X: &Isometry3<f64>| {
            let y = X.rotation * Vector3::y();
            let p = Point3::from(X.translation.vector);
            ArmGrasp { X_WG: *X, contacts: [Contact { p: p + 0.01 * y, n: -y }, Contact { p: p - 0.01 * y, n: y }], closed_y: [0.01, 0.01] }
        };
        let scene = Scene::ur10_cell(None);
        let cfg = ReachConfig::default();
        let grasps: Vec<DetectedGrasp> = [(1, 5), (2, 6)]
            .iter()
            .enumerate()
            .map(|(k, &(i, j))| {
                let g = DualGrasp { q: 0.5 - 0.1 * k as f64, v1: 0.01, epsilon: 0.02, arms: [arm(&rim[i]), arm(&rim[j])] };
                let reach = assess_dual(&scene, &[rim[i], rim[j]], [None, None], &cfg);
                DetectedGrasp { score: g.q + reach.q_reach, grasp: g, template_rank: k, reach: Some(reach), robust: true, observed: None }
            })
            .collect();
        // a real (cheap) detection for everything but the grasps: the template
        // registered onto its own surface cloud, no database grasps
        let mut r = detect(std::slice::from_ref(t), &t.cloud.points, &DetectParams::default()).unwrap();
        assert!(r.registration.accepted, "{:?}", r.registration);
        r.grasps = grasps;
        r
    }

    /// The set goes through the wire format and control's reader unchanged: same
    /// poses (to 1e-12), contacts with their fingers, arms named as the reachability
    /// check assigned them, rank order, pair metrics.
    #[test]
    fn grasp_set_round_trips_through_lcm_and_controls_reader() {
        use lcmtypes::Message;
        let t = dining_template();
        let r = result(&t);
        let p = DetectParams::default();
        let set = grasp_set_msg(&r, &t, &p, 0.004, 77).unwrap();
        let decoded = lcmtypes::DualGraspSet::decode(&set.encode()).unwrap();
        assert_eq!(decoded, set);
        assert_eq!((decoded.template_name.as_str(), decoded.registration_rms, decoded.num_grasps), ("dining:0", 0.004, 2));
        for (msg, g) in decoded.grasps.iter().zip(&r.grasps) {
            let (poses, named) = control::bus::translate::dual_grasp_poses(msg).unwrap();
            let reach = g.reach.as_ref().unwrap();
            assert_eq!(named, [Some(reach.grasps[0].arm), Some(reach.grasps[1].arm)]);
            assert_ne!(named[0], named[1], "one grasp per arm");
            for ((pose, a), m) in poses.iter().zip(&g.grasp.arms).zip(&msg.arms) {
                assert!((pose.translation.vector - a.X_WG.translation.vector).norm() < 1e-12);
                assert!(pose.rotation.angle_to(&a.X_WG.rotation) < 1e-9);
                assert_eq!(m.num_contacts, 2);
                assert_eq!(m.contacts[0].finger, lcmtypes::Contact::FINGER_RIGHT);
                assert_eq!(m.contacts[1].finger, lcmtypes::Contact::FINGER_LEFT);
                for (c, want) in m.contacts.iter().zip(&a.contacts) {
                    assert_eq!(c.position, [want.p.x, want.p.y, want.p.z]);
                    assert_eq!(c.normal, [want.n.x, want.n.y, want.n.z]);
                }
                assert_eq!(m.opening, t.gripper.max_opening);
                assert!(!m.force_closure && m.epsilon == 0.0, "two hard contacts alone are never in force closure");
                assert!(m.quality > 0.0 && m.quality <= 1.0, "arm term of Q_reach {}", m.quality);
            }
            assert_eq!((msg.q, msg.v1, msg.epsilon), (g.grasp.q, g.grasp.v1, g.grasp.epsilon));
            assert_eq!((msg.q_reach, msg.reachable), (reach.q_reach, reach.reachable));
            // the per-arm terms average to Q_reach (DESIGN.md §3 step 13)
            assert!(((msg.arms[0].quality + msg.arms[1].quality) / 2.0 - reach.q_reach).abs() < 1e-9);
        }
        assert!(decoded.grasps[0].q > decoded.grasps[1].q, "rank order kept");
    }

    #[test]
    fn clouds_are_checked() {
        let mut m = lcmtypes::PointCloud {
            frame: "world".into(),
            num_points: 2,
            points: vec![[0.0, 0.0, 0.5], [0.1, 0.0, 0.5]],
            ..Default::default()
        };
        assert_eq!(cloud_from_msg(&m).unwrap()[1], Point3::new(0.1f32 as f64, 0.0, 0.5));
        m.num_normals = 1;
        m.normals = vec![[0.0, 0.0, 1.0]];
        assert!(cloud_from_msg(&m).unwrap_err().contains("num_normals"));
        m.num_normals = 0;
        m.normals.clear();
        m.points[1][2] = f32::NAN;
        assert!(cloud_from_msg(&m).unwrap_err().contains("point 1"));
        m.frame = "cam0".into();
        assert!(cloud_from_msg(&m).unwrap_err().contains("\"cam0\""));
    }

    #[test]
    fn rms_is_of_nearest_distances() {
        let w = [Point3::origin(), Point3::new(1.0, 0.0, 0.0)];
        let o = [Point3::new(0.0, 0.3, 0.0), Point3::new(1.0, 0.0, 0.4)];
        assert!((registration_rms(&o, &w) - ((0.09 + 0.16) / 2.0f64).sqrt()).abs() < 1e-12);
        assert_eq!(registration_rms(&[], &w), 0.0);
    }

    type Statuses = Arc<Mutex<Vec<lcmtypes::EpisodeStatus>>>;

    fn node(templates: Vec<Template>) -> (Lcm, GraspingNode, Statuses, Arc<Mutex<usize>>) {
        let mut lcm = Lcm::new("memq://").unwrap();
        let config = GraspingConfig { prefix: "GUNIT_".into(), params: DetectParams::default() };
        let node = GraspingNode::new(&mut lcm, templates, config).unwrap();
        let statuses: Statuses = Arc::default();
        let s = Arc::clone(&statuses);
        lcm.subscribe::<lcmtypes::EpisodeStatus, _>("GUNIT_CHAIRLIFT_EPISODE_STATUS", move |_, m| s.lock().unwrap().push(m)).unwrap();
        let sets: Arc<Mutex<usize>> = Arc::default();
        let g = Arc::clone(&sets);
        lcm.subscribe::<lcmtypes::DualGraspSet, _>("GUNIT_CHAIRLIFT_GRASPS", move |_, _| *g.lock().unwrap() += 1).unwrap();
        (lcm, node, statuses, sets)
    }

    /// Garbage, a foreign type, a camera-frame and a truncated cloud are logged and skipped; an
    /// empty cloud and an empty database are FAILURE statuses with the reason and
    /// no grasp set; the node keeps serving and sends its heartbeat.
    #[test]
    fn bad_clouds_are_skipped_and_failures_are_statuses() {
        use lcmtypes::Message;
        let (mut lcm, mut node, statuses, sets) = node(vec![]);
        lcm.publish_raw("GUNIT_CHAIRLIFT_CLOUD_CHAIR", b"\x01\x02garbage").unwrap();
        lcm.publish_raw("GUNIT_CHAIRLIFT_CLOUD_CHAIR", &lcmtypes::Heartbeat::default().encode()).unwrap();
        let cam = lcmtypes::PointCloud { frame: "cam0".into(), num_points: 1, points: vec![[0.0; 3]], ..Default::default() };
        lcm.publish("GUNIT_CHAIRLIFT_CLOUD_CHAIR", &cam).unwrap();
        let whole = lcmtypes::PointCloud { frame: "world".into(), num_points: 2, points: vec![[0.0; 3]; 2], ..Default::default() }.encode();
        lcm.publish_raw("GUNIT_CHAIRLIFT_CLOUD_CHAIR", &whole[..whole.len() - 5]).unwrap(); // truncated
        node.step(&mut lcm, Duration::ZERO).unwrap();
        assert_eq!(node.heartbeat.sent(), 1, "the first step sends a heartbeat");
        assert_eq!(node.stats().bad_messages, 4);
        assert!(node.last_error().unwrap().contains("GUNIT_CHAIRLIFT_CLOUD_CHAIR"), "{:?}", node.last_error());
        assert_eq!(node.stats().clouds, 0);

        let empty = lcmtypes::PointCloud { utime: 5, frame: "world".into(), ..Default::default() };
        lcm.publish("GUNIT_CHAIRLIFT_CLOUD_CHAIR", &empty).unwrap();
        node.step(&mut lcm, Duration::ZERO).unwrap();
        let one = lcmtypes::PointCloud { utime: 6, frame: "world".into(), num_points: 1, points: vec![[0.0, 0.0, 0.4]], ..Default::default() };
        lcm.publish("GUNIT_CHAIRLIFT_CLOUD_CHAIR", &one).unwrap();
        node.step(&mut lcm, Duration::ZERO).unwrap();
        while lcm.handle_timeout(Duration::ZERO).unwrap() {}
        let st = statuses.lock().unwrap();
        assert_eq!(st.len(), 2);
        assert!(st.iter().all(|s| s.stage == lcmtypes::EpisodeStatus::STAGE_DETECT && s.outcome == lcmtypes::EpisodeStatus::OUTCOME_FAILURE));
        assert_eq!((st[0].utime, st[1].utime), (5, 6));
        assert!(st[0].reason.contains("empty"), "{}", st[0].reason);
        assert!(st[1].reason.contains("no template"), "{}", st[1].reason);
        assert_eq!(*sets.lock().unwrap(), 0, "no grasp set on failure");
        assert_eq!((node.stats().clouds, node.stats().failures), (2, 2));
    }

    #[test]
    fn a_refused_fit_is_a_failure_without_grasps() {
        let t = dining_template();
        let mut r = result(&t);
        assert!(refusal(&r).is_none());
        r.registration.accepted = false;
        assert!(refusal(&r).unwrap().starts_with("refused"));
        r.registration.accepted = true;
        for g in &mut r.grasps {
            g.reach.as_mut().unwrap().reachable = false;
        }
        assert!(refusal(&r).unwrap().contains("reachable"));
        r.grasps.clear();
        assert!(refusal(&r).unwrap().contains("survived"));
        let s = status_msg(3, Err(("why", 0.5)));
        assert_eq!((s.outcome, s.reason.as_str(), s.stage_names[0].as_str(), s.stage_seconds[0]), (lcmtypes::EpisodeStatus::OUTCOME_FAILURE, "why", "detect_total", 0.5));
    }
}
