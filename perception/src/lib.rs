//! Depth-camera point-cloud segmentation and non-rigid registration (CPD).
pub mod registration;
