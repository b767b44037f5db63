//! The simulator's processes on the LCM bus: thin translation layers over the
//! pure simulation code (DESIGN.md §4). The simulator publishes only what real
//! hardware would.
//!
//! - [`depth_publisher`]: both Kinect cameras' depth frames (`depth_frame_t` on
//!   `CHAIRLIFT_DEPTH_CAM0/1`) at a steady rate, and a heartbeat.

pub mod depth_publisher;

pub use depth_publisher::{frame_seed, DepthPublisher, DepthPublisherConfig, StepReport};
