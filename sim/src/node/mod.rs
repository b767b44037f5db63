//! The simulator's processes on the LCM bus: thin translation layers over the
//! pure simulation code (DESIGN.md §4). The simulator publishes only what real
//! hardware would.
//!
//! - [`depth_publisher`]: both Kinect cameras' depth frames (`depth_frame_t` on
//!   `CHAIRLIFT_DEPTH_CAM0/1`) at a steady rate, and a heartbeat.
//! - [`robot`]: both arms and grippers ([`crate::physics::cell::RobotCell`]) like
//!   real hardware: setpoints and gripper commands in, joint and gripper states
//!   out, in lockstep with the setpoint stream.
//! - [`episode_monitor`]: the pure state machine that follows an episode from
//!   what is seen on the bus (stage order, timeouts, failure reasons).

pub mod depth_publisher;
pub mod episode_monitor;
pub mod monitor_bus;
pub mod robot;

pub use depth_publisher::{frame_seed, DepthPublisher, DepthPublisherConfig, StepReport};
pub use episode_monitor::{EpisodeMonitor, MonitorConfig, MonitorEvent, Stage, StageChange};
pub use robot::{RobotEvent, RobotNode, RobotNodeConfig, RobotNodeError, RobotObservation, RobotStats};
