//! Simulated depth cameras, Bullet physics of the lift, episodes and the benchmark.
pub mod camera;
pub mod episode;
pub mod node;
pub mod physics;
pub mod scene;
