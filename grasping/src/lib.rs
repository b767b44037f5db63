//! Offline grasp database and online grasp detection for dual-arm chair grasping.

pub mod analysis;
