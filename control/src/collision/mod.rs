//! Whole-arm collision checking with parry.
//!
//! * [`arm_model`]: an arm's collision solids (from the URDF) posed in the world.
//! * [`scene`]: the obstacles of the cell — the chair mesh, the floor, the other
//!   arm — and the check of one arm configuration (or two) against them.

pub mod arm_model;
pub mod scene;

pub use arm_model::ArmModel;
pub use scene::{ChairObstacle, Collision, Obstacle, Scene};
