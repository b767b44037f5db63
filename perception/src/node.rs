//! The perception process on the bus (`chairlift-perception run`): a thin
//! translation layer over the pure code.
//!
//! - Subscribes to both depth channels (`depth_frame_t`); every frame is checked
//!   and converted by [`crate::depth::frame_from_msg`].
//! - Keeps the latest frame of each camera; when both are there and their
//!   `utime`s differ by at most the tolerance, the pair is turned into world
//!   clouds ([`crate::depth::depth_to_cloud`]), segmented
//!   ([`crate::segmentation::segment`]) and published: the object cloud on
//!   `CHAIRLIFT_CLOUD_CHAIR` and an `episode_status_t` (stage `SEGMENT`) with the
//!   per-stage timings. A pair is used once.
//! - A segmentation failure (no plane, no cluster, empty cloud) is published as a
//!   status with outcome `FAILURE` and the reason; a frame that does not decode
//!   (truncated, foreign type) or does not convert is logged on stderr and the
//!   node keeps serving.
//! - A `heartbeat_t` about once a second.
//!
//! [`PerceptionNode::step`] does one round (handle the bus up to a timeout, then
//! the received frames, then the heartbeat), so tests drive it directly.

#![allow(non_snake_case)] // frame names: X_WC (DESIGN.md §1)

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use lcmtypes::channels;
use lcmtypes::transport::{error_chain, BusError, Lcm, Publisher};

use crate::depth::{depth_to_cloud, frame_from_msg, CameraInfo, DepthFrame};
use crate::segmentation::{segment, SegmentParams, Segmentation, View};

/// Process name in heartbeats.
pub const PROCESS_NAME: &str = "chairlift-perception";
/// Heartbeat period, microseconds.
pub const HEARTBEAT_PERIOD_US: i64 = 1_000_000;

/// Names of the timings in the status, in order (`stage_names`).
pub const STAGE_NAMES: [&str; 8] = ["to_cloud", "merge", "voxel", "outliers", "ground", "cluster", "normals", "segment_total"];

/// Microseconds since the Unix epoch, now.
pub fn utime_now() -> i64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_micros() as i64)
}

/// The clean-stop handler every chairlift process uses (SIGINT, SIGTERM).
pub use lcmtypes::shutdown::{install_shutdown_handler, shutdown_requested};

/// Periodic `heartbeat_t` sender.
pub struct Heartbeat {
    process: String,
    channel: String,
    sequence: i64,
    next_due: Option<i64>,
}

impl Heartbeat {
    pub fn new(process: &str, prefix: &str) -> Self {
        Heartbeat { process: process.into(), channel: channels::channel(prefix, channels::HEARTBEAT), sequence: 0, next_due: None }
    }

    /// Sends one if due at `now` (the first call always sends); returns whether it sent.
    pub fn tick(&mut self, publisher: &Publisher, now: i64, state: &str) -> Result<bool, BusError> {
        if self.next_due.is_some_and(|due| now < due) {
            return Ok(false);
        }
        let msg = lcmtypes::Heartbeat {
            utime: now,
            process: self.process.clone(),
            pid: std::process::id() as i32,
            sequence: self.sequence,
            state: state.into(),
        };
        publisher.publish(&self.channel, &msg)?;
        self.sequence += 1;
        self.next_due = Some(now + HEARTBEAT_PERIOD_US);
        Ok(true)
    }

    /// Heartbeats sent so far.
    pub fn sent(&self) -> i64 {
        self.sequence
    }
}

/// Settings of the node.
#[derive(Debug, Clone)]
pub struct NodeConfig {
    pub prefix: String,
    pub params: SegmentParams,
    /// Two frames form a pair when their `utime`s differ by at most this, µs.
    pub pair_tolerance_us: i64,
}

/// What became of one pair of frames.
#[derive(Debug, Clone)]
pub enum PairOutcome {
    /// Segmented and published: object points and the status sent.
    Segmented { utime: i64, points: usize, status: lcmtypes::EpisodeStatus },
    /// Segmentation failed; the status with the reason was published.
    Failed { utime: i64, status: lcmtypes::EpisodeStatus },
}

/// Counters, for the heartbeat state and for tests.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct NodeStats {
    pub frames: u64,
    pub bad_messages: u64,
    pub pairs: u64,
    pub failures: u64,
}

/// A received frame, converted.
struct Received {
    utime: i64,
    frame: DepthFrame,
    info: CameraInfo,
}

type Inbox = Arc<Mutex<Vec<(usize, lcmtypes::DepthFrame)>>>;

pub struct PerceptionNode {
    config: NodeConfig,
    publisher: Publisher,
    depth_channels: [String; 2],
    cloud_channel: String,
    status_channel: String,
    inbox: Inbox,
    latest: [Option<Received>; 2],
    heartbeat: Heartbeat,
    stats: NodeStats,
    last_error: Option<String>,
    outcomes: Vec<PairOutcome>,
}

impl PerceptionNode {
    /// Subscribes to both depth channels of `lcm` (under the prefix).
    pub fn new(lcm: &mut Lcm, config: NodeConfig) -> Result<Self, BusError> {
        let depth_channels =
            [channels::channel(&config.prefix, channels::DEPTH_CAM0), channels::channel(&config.prefix, channels::DEPTH_CAM1)];
        let inbox: Inbox = Arc::default();
        for (camera, ch) in depth_channels.iter().enumerate() {
            let inbox = Arc::clone(&inbox);
            lcm.subscribe::<lcmtypes::DepthFrame, _>(ch, move |_, msg| {
                inbox.lock().unwrap_or_else(|e| e.into_inner()).push((camera, msg));
            })?;
        }
        Ok(PerceptionNode {
            cloud_channel: channels::channel(&config.prefix, channels::CLOUD_CHAIR),
            status_channel: channels::channel(&config.prefix, channels::EPISODE_STATUS),
            heartbeat: Heartbeat::new(PROCESS_NAME, &config.prefix),
            publisher: lcm.publisher(),
            depth_channels,
            config,
            inbox,
            latest: [None, None],
            stats: NodeStats::default(),
            last_error: None,
            outcomes: Vec::new(),
        })
    }

    pub fn stats(&self) -> &NodeStats {
        &self.stats
    }

    /// The last problem logged (bad message, bus error), if any.
    pub fn last_error(&self) -> Option<&str> {
        self.last_error.as_deref()
    }

    /// The pairs handled since the last call, oldest first.
    pub fn take_outcomes(&mut self) -> Vec<PairOutcome> {
        std::mem::take(&mut self.outcomes)
    }

    fn log(&mut self, message: String) {
        eprintln!("{PROCESS_NAME}: {message}");
        self.last_error = Some(message);
    }

    /// One round: handle the bus for up to `timeout` (every message waiting, then
    /// at most `timeout` for a new one), process the frames received, send the
    /// heartbeat if due. Only a failure to publish is an error; bad input is logged.
    pub fn step(&mut self, lcm: &mut Lcm, timeout: Duration) -> Result<(), BusError> {
        // Every message already waiting (bounded, so a flood cannot starve the
        // pairing), then at most `timeout` for more.
        for e in lcm.serve(timeout, 64)? {
            self.stats.bad_messages += 1;
            self.log(format!("ignoring a message: {}", error_chain(&e)));
        }
        let received = std::mem::take(&mut *self.inbox.lock().unwrap_or_else(|e| e.into_inner()));
        for (camera, msg) in received {
            self.on_depth(camera, &msg)?;
        }
        let state = format!(
            "serving: {} frames, {} pairs, {} failures, {} bad messages",
            self.stats.frames, self.stats.pairs, self.stats.failures, self.stats.bad_messages
        );
        self.heartbeat.tick(&self.publisher, utime_now(), &state)?;
        Ok(())
    }

    /// One decoded frame from camera `camera` (0 or 1, by channel).
    pub fn on_depth(&mut self, camera: usize, msg: &lcmtypes::DepthFrame) -> Result<(), BusError> {
        let (frame, info) = match frame_from_msg(msg) {
            Ok(x) => x,
            Err(e) => {
                self.stats.bad_messages += 1;
                self.log(format!("ignoring a frame on {}: {e}", self.depth_channels[camera]));
                return Ok(());
            }
        };
        self.stats.frames += 1;
        self.latest[camera] = Some(Received { utime: msg.utime, frame, info });
        let paired = match &self.latest {
            [Some(a), Some(b)] => (a.utime - b.utime).abs() <= self.config.pair_tolerance_us,
            _ => false,
        };
        if paired {
            let [Some(a), Some(b)] = std::mem::take(&mut self.latest) else { unreachable!("checked above") };
            self.process_pair(a, b)?;
        }
        Ok(())
    }

    fn process_pair(&mut self, a: Received, b: Received) -> Result<(), BusError> {
        self.stats.pairs += 1;
        let utime = a.utime.max(b.utime);
        let t = Instant::now();
        let views: Result<Vec<View>, String> = [a, b]
            .into_iter()
            .map(|r| {
                let X_WC = r.info.X_WC().map_err(|e| e.to_string())?;
                let cloud = depth_to_cloud(&r.frame, &r.info.intrinsics, &X_WC).map_err(|e| e.to_string())?;
                Ok(View { name: r.info.name.clone(), cloud, intrinsics: r.info.intrinsics, X_WC })
            })
            .collect();
        let to_cloud_s = t.elapsed().as_secs_f64();
        let result = views.and_then(|v| segment(&v, &self.config.params).map_err(|e| e.to_string()));
        let outcome = match result {
            Ok(seg) => {
                let cloud = cloud_msg(&seg, utime);
                self.publisher.publish(&self.cloud_channel, &cloud)?;
                let status = status_msg(utime, Ok(&seg), to_cloud_s);
                self.publisher.publish(&self.status_channel, &status)?;
                PairOutcome::Segmented { utime, points: seg.object.points.len(), status }
            }
            Err(reason) => {
                self.stats.failures += 1;
                self.log(format!("segmentation of the pair at utime {utime} failed: {reason}"));
                let status = status_msg(utime, Err(&reason), to_cloud_s);
                self.publisher.publish(&self.status_channel, &status)?;
                PairOutcome::Failed { utime, status }
            }
        };
        self.outcomes.push(outcome);
        Ok(())
    }
}

/// The object cloud (world frame, with normals) as `point_cloud_t`.
pub fn cloud_msg(seg: &Segmentation, utime: i64) -> lcmtypes::PointCloud {
    let points: Vec<[f32; 3]> = seg.object.points.iter().map(|p| [p.x as f32, p.y as f32, p.z as f32]).collect();
    let normals: Vec<[f32; 3]> = seg
        .object
        .normals
        .as_ref()
        .map(|ns| ns.iter().map(|n| [n.x as f32, n.y as f32, n.z as f32]).collect())
        .unwrap_or_default();
    lcmtypes::PointCloud {
        utime,
        frame: "world".into(),
        source: "segment".into(),
        num_points: points.len() as i32,
        points,
        num_normals: normals.len() as i32,
        normals,
    }
}

/// The status of one pair: stage SEGMENT, SUCCESS with the timings (s) of
/// [`STAGE_NAMES`], or FAILURE with the reason (and the time to the clouds).
pub fn status_msg(utime: i64, result: Result<&Segmentation, &str>, to_cloud_s: f64) -> lcmtypes::EpisodeStatus {
    let (outcome, reason, seconds) = match result {
        Ok(seg) => {
            let m = &seg.ms;
            let ms = [m.merge, m.voxel, m.outliers, m.ground, m.cluster, m.normals, m.total];
            let mut s = vec![to_cloud_s];
            s.extend(ms.iter().map(|x| x * 1e-3));
            (lcmtypes::EpisodeStatus::OUTCOME_SUCCESS, String::new(), s)
        }
        Err(reason) => (lcmtypes::EpisodeStatus::OUTCOME_FAILURE, reason.to_string(), vec![to_cloud_s]),
    };
    let names: Vec<String> = STAGE_NAMES[..seconds.len()].iter().map(|s| s.to_string()).collect();
    lcmtypes::EpisodeStatus {
        utime,
        episode_id: format!("segment@{utime}"),
        stage: lcmtypes::EpisodeStatus::STAGE_SEGMENT,
        outcome,
        reason,
        num_timings: seconds.len() as i32,
        stage_names: names,
        stage_seconds: seconds,
        ..Default::default()
    }
}

/// `chairlift-perception run`.
#[derive(Debug, clap::Args)]
#[command(about = "Serve on LCM: pair both cameras' depth frames, segment the chair, publish its cloud and a status with the timings")]
pub struct RunArgs {
    /// LCM URL (default: $LCM_DEFAULT_URL, else udpm://239.255.76.67:7667?ttl=0; udpm must say ttl=0)
    #[arg(long)]
    pub lcm_url: Option<String>,
    /// Prefix of every channel name (default: $CHAIRLIFT_CHANNEL_PREFIX, else none)
    #[arg(long)]
    pub channel_prefix: Option<String>,
    /// Two frames are a pair when their utimes differ by at most this, ms
    #[arg(long, default_value_t = 50.0)]
    pub pair_tolerance_ms: f64,
    /// Stop after this many pairs (0 = serve until SIGINT/SIGTERM)
    #[arg(long, default_value_t = 0)]
    pub pairs: u64,
    #[command(flatten)]
    pub params: crate::segmentation::command::ParamArgs,
    /// Print a JSON summary (counters) on stdout at the end
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &RunArgs) -> anyhow::Result<()> {
    use anyhow::Context;
    if !(args.pair_tolerance_ms >= 0.0 && args.pair_tolerance_ms.is_finite()) {
        anyhow::bail!("--pair-tolerance-ms {}: must be a finite number >= 0", args.pair_tolerance_ms);
    }
    let params = args.params.params()?;
    let prefix = channels::resolve_prefix(args.channel_prefix.as_deref())?;
    let mut lcm = Lcm::from_url_or_env(args.lcm_url.as_deref(), lcmtypes::transport::UrlPolicy::LocalOnly)
        .context("opening the LCM bus")?;
    install_shutdown_handler().context("installing the SIGINT/SIGTERM handler")?;
    let config = NodeConfig { prefix, params, pair_tolerance_us: (args.pair_tolerance_ms * 1e3).round() as i64 };
    let mut node = PerceptionNode::new(&mut lcm, config).context("subscribing to the depth channels")?;
    eprintln!("{PROCESS_NAME}: serving on {} (channels {:?})", lcm.url(), node.depth_channels);
    while !shutdown_requested() && (args.pairs == 0 || node.stats.pairs < args.pairs) {
        node.step(&mut lcm, Duration::from_millis(100)).context("serving")?;
        for o in node.take_outcomes() {
            match o {
                PairOutcome::Segmented { utime, points, status } => eprintln!(
                    "{PROCESS_NAME}: pair at {utime}: {points} object points in {:.1} ms",
                    (status.stage_seconds[0] + status.stage_seconds.last().copied().unwrap_or(0.0)) * 1e3
                ),
                PairOutcome::Failed { .. } => {} // logged by the node
            }
        }
    }
    let s = &node.stats;
    if args.json {
        println!(
            "{}",
            serde_json::json!({"frames": s.frames, "pairs": s.pairs, "failures": s.failures, "bad_messages": s.bad_messages})
        );
    }
    eprintln!("{PROCESS_NAME}: stopped after {} pairs ({} failed, {} bad messages)", s.pairs, s.failures, s.bad_messages);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::depth::design_cameras;

    fn blank(camera: usize, utime: i64) -> lcmtypes::DepthFrame {
        let info = &design_cameras()[camera];
        let frame = DepthFrame { width: 640, height: 480, depth_mm: vec![0; 640 * 480] };
        crate::depth::frame_to_msg(&frame, info, camera as i32, utime).unwrap()
    }

    fn node() -> (Lcm, PerceptionNode) {
        let mut lcm = Lcm::new("memq://").unwrap();
        let config = NodeConfig { prefix: "UNIT_".into(), params: SegmentParams::default(), pair_tolerance_us: 10_000 };
        let node = PerceptionNode::new(&mut lcm, config).unwrap();
        (lcm, node)
    }

    /// Frames pair only within the tolerance; a newer frame replaces an older one
    /// of the same camera; a pair is used once. (Blank frames: each pair is a
    /// segmentation failure, reported as data.)
    #[test]
    fn frames_pair_by_utime_within_the_tolerance() {
        let (_lcm, mut node) = node();
        node.on_depth(0, &blank(0, 1_000_000)).unwrap();
        node.on_depth(1, &blank(1, 1_020_000)).unwrap(); // 20 ms apart: no pair
        assert_eq!(node.stats().pairs, 0);
        node.on_depth(0, &blank(0, 1_025_000)).unwrap(); // replaces cam0, 5 ms from cam1
        assert_eq!(node.stats().pairs, 1);
        let out = node.take_outcomes();
        let [PairOutcome::Failed { utime, status }] = &out[..] else { panic!("{out:?}") };
        assert_eq!(*utime, 1_025_000);
        assert_eq!(status.outcome, lcmtypes::EpisodeStatus::OUTCOME_FAILURE);
        assert!(status.reason.contains("empty"), "{}", status.reason);
        // used once: the next cam1 frame alone does not pair again
        node.on_depth(1, &blank(1, 1_025_000)).unwrap();
        assert_eq!(node.stats().pairs, 1);
        assert_eq!(node.stats().frames, 4);
        assert_eq!(node.stats().failures, 1);
    }

    #[test]
    fn a_frame_that_is_not_a_frame_is_counted_and_logged() {
        let (_lcm, mut node) = node();
        let mut m = blank(0, 1);
        m.depth_mm.pop(); // height rows promised, one missing
        node.on_depth(0, &m).unwrap();
        assert_eq!(node.stats().bad_messages, 1);
        assert!(node.last_error().unwrap().contains("UNIT_CHAIRLIFT_DEPTH_CAM0"), "{:?}", node.last_error());
        assert_eq!(node.stats().frames, 0);
    }

    #[test]
    fn heartbeats_are_spaced_by_the_period() {
        let lcm = Lcm::new("memq://").unwrap();
        let mut hb = Heartbeat::new("x", "");
        let p = lcm.publisher();
        assert!(hb.tick(&p, 10, "s").unwrap());
        assert!(!hb.tick(&p, 10 + HEARTBEAT_PERIOD_US - 1, "s").unwrap());
        assert!(hb.tick(&p, 10 + HEARTBEAT_PERIOD_US, "s").unwrap());
        assert_eq!(hb.sent(), 2);
    }
}
