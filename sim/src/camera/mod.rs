//! Simulated depth cameras (Kinect v1 class) by ray casting against the scene.
//!
//! - [`kinect`]: the sensor model — intrinsics, depth range, axial noise growing
//!   with the square of depth, no returns at grazing incidence, mm quantisation.
//! - [`render`]: one depth frame per camera, rows in parallel (rayon), seeded per
//!   (seed, camera, row) so the result does not depend on the thread count.
//!
//! Frames and pixel conventions are those of `perception::depth` (optical frame
//! x right, y down, z forward; depth along z in mm, 0 = no return), so the
//! perception side turns a frame into a world-frame cloud with
//! `perception::depth::depth_to_cloud`.

#![allow(non_snake_case)] // frame names: X_WC, p_W (DESIGN.md §1)

pub mod command;
pub mod kinect;
pub mod preview;
pub mod render;

pub use kinect::KinectModel;
pub use render::{render_depth, render_scene, RenderedCamera};
