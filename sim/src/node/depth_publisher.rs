//! Depth publisher: renders both cameras of the scene ([`crate::camera`]) once
//! per frame, each frame with fresh noise (frame k uses the noise seed
//! [`frame_seed`]`(seed, k)`, a ChaCha8 stream of the run's seed, so a run is
//! reproducible and frame k equals `chairlift-sim render --seed frame_seed(seed, k)`),
//! and publishes them as `depth_frame_t` ([`perception::depth::frame_to_msg`]),
//! both stamped with the same `utime`. A `heartbeat_t` about once a second.
//!
//! [`DepthPublisher::step`] is driven with the current time; it publishes what is
//! due and says when the next frame is due, so tests drive it without sleeping.

#![allow(non_snake_case)] // frame names: X_WC (DESIGN.md §1)

use lcmtypes::channels;
use lcmtypes::transport::{BusError, Publisher};
use nalgebra::Isometry3;
use perception::depth::{frame_to_msg, CameraInfo, DepthError};
use perception::node::Heartbeat;
use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::camera::{render_depth, KinectModel};
use crate::scene::{default_camera_poses, Scene};

/// Process name in heartbeats.
pub const PROCESS_NAME: &str = "chairlift-sim";

/// Settings of the publisher.
#[derive(Debug, Clone)]
pub struct DepthPublisherConfig {
    pub prefix: String,
    /// Frames per second (> 0).
    pub rate_hz: f64,
    /// Frames to publish, 0 = no limit.
    pub frames: u64,
    /// Seed of the noise stream.
    pub seed: u64,
    pub model: KinectModel,
}

#[derive(Debug, thiserror::Error)]
pub enum DepthPublisherError {
    #[error("rate {0} Hz: must be a finite number > 0")]
    BadRate(f64),
    #[error(transparent)]
    Bus(#[from] BusError),
    #[error(transparent)]
    Depth(#[from] DepthError),
}

/// What one [`DepthPublisher::step`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StepReport {
    /// Index of the frame published in this step, if one was due.
    pub frame: Option<u64>,
    pub heartbeat: bool,
    /// When the next frame is due (utime, µs); `None` once all frames are sent.
    pub next_due: Option<i64>,
}

/// Noise seed of frame `index` of a run with `seed`.
pub fn frame_seed(seed: u64, index: u64) -> u64 {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index);
    rng.next_u64()
}

pub struct DepthPublisher {
    scene: Scene,
    config: DepthPublisherConfig,
    poses: Vec<Isometry3<f64>>,
    infos: Vec<CameraInfo>,
    publisher: Publisher,
    depth_channels: [String; 2],
    heartbeat: Heartbeat,
    period_us: i64,
    next_due: Option<i64>,
    sent: u64,
}

impl DepthPublisher {
    /// The two cameras of DESIGN.md §1 looking at `scene`.
    pub fn new(scene: Scene, config: DepthPublisherConfig, publisher: Publisher) -> Result<Self, DepthPublisherError> {
        if !(config.rate_hz.is_finite() && config.rate_hz > 0.0) {
            return Err(DepthPublisherError::BadRate(config.rate_hz));
        }
        let poses = default_camera_poses();
        let m = &config.model;
        let infos =
            poses.iter().enumerate().map(|(i, X_WC)| CameraInfo::new(&format!("cam{i}"), m.intrinsics, m.min_depth, m.max_depth, X_WC)).collect();
        Ok(DepthPublisher {
            depth_channels: [channels::channel(&config.prefix, channels::DEPTH_CAM0), channels::channel(&config.prefix, channels::DEPTH_CAM1)],
            heartbeat: Heartbeat::new(PROCESS_NAME, &config.prefix),
            period_us: ((1e6 / config.rate_hz).round() as i64).max(1),
            scene,
            config,
            poses,
            infos,
            publisher,
            next_due: None,
            sent: 0,
        })
    }

    /// Frames published so far.
    pub fn frames_sent(&self) -> u64 {
        self.sent
    }

    /// Heartbeats published so far.
    pub fn heartbeats_sent(&self) -> i64 {
        self.heartbeat.sent()
    }

    /// Whether the frame limit is reached.
    pub fn done(&self) -> bool {
        self.config.frames != 0 && self.sent >= self.config.frames
    }

    /// The cameras as published (names cam0, cam1).
    pub fn cameras(&self) -> &[CameraInfo] {
        &self.infos
    }

    /// At time `now` (utime, µs): publishes the next frame pair if due (the first
    /// call always publishes), and the heartbeat if due. Frames keep a steady
    /// rate; if rendering falls more than a period behind, the schedule restarts
    /// from now instead of bursting.
    pub fn step(&mut self, now: i64) -> Result<StepReport, DepthPublisherError> {
        let mut frame = None;
        if !self.done() && self.next_due.is_none_or(|due| now >= due) {
            let index = self.sent;
            self.publish_frame(index, now)?;
            self.sent += 1;
            let due = self.next_due.unwrap_or(now) + self.period_us;
            self.next_due = Some(if due <= now { now + self.period_us } else { due });
            frame = Some(index);
        }
        let state = if self.done() { format!("done: {} frames", self.sent) } else { format!("publishing: {} frames", self.sent) };
        let heartbeat = self.heartbeat.tick(&self.publisher, now, &state)?;
        Ok(StepReport { frame, heartbeat, next_due: if self.done() { None } else { self.next_due } })
    }

    fn publish_frame(&self, index: u64, utime: i64) -> Result<(), DepthPublisherError> {
        let seed = frame_seed(self.config.seed, index);
        for (i, (X_WC, info)) in self.poses.iter().zip(&self.infos).enumerate() {
            let depth = render_depth(&self.scene, &self.config.model, X_WC, seed, i as u32);
            let msg = frame_to_msg(&depth, info, i as i32, utime)?;
            self.publisher.publish(&self.depth_channels[i], &msg)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use geometry::TriMesh;
    use nalgebra::Point3;

    fn tetra() -> Scene {
        let v = vec![Point3::new(0.0, 0.0, 0.0), Point3::new(0.1, 0.0, 0.0), Point3::new(0.0, 0.1, 0.0), Point3::new(0.0, 0.0, 0.1)];
        Scene::new(&TriMesh { vertices: v, triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]] }).unwrap()
    }

    fn config(rate_hz: f64) -> DepthPublisherConfig {
        DepthPublisherConfig { prefix: String::new(), rate_hz, frames: 1, seed: 0, model: KinectModel::default() }
    }

    #[test]
    fn frame_seeds_are_reproducible_and_differ_per_frame_and_run() {
        assert_eq!(frame_seed(4, 9), frame_seed(4, 9));
        let seeds: std::collections::BTreeSet<u64> = (0..100).map(|k| frame_seed(4, k)).collect();
        assert_eq!(seeds.len(), 100);
        assert_ne!(frame_seed(4, 0), frame_seed(5, 0));
    }

    #[test]
    fn a_rate_that_is_not_positive_is_refused() {
        let lcm = lcmtypes::transport::Lcm::new("memq://").unwrap();
        for bad in [0.0, -2.0, f64::NAN, f64::INFINITY] {
            let e = DepthPublisher::new(tetra(), config(bad), lcm.publisher()).err().expect("refused");
            assert!(matches!(e, DepthPublisherError::BadRate(_)), "{e}");
        }
        let p = DepthPublisher::new(tetra(), config(30.0), lcm.publisher()).unwrap();
        assert_eq!(p.period_us, 33_333);
        assert_eq!(p.cameras().len(), 2);
        assert!(!p.done());
    }
}
