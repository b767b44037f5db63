//! Shared geometry of chairlift.
//!
//! The five process crates all start from the same things: triangle meshes
//! (read from the files people have, or generated as procedural chairs), oriented
//! point clouds sampled from them, and voxel grids. They live here, below every
//! process crate, so that `grasping` (which builds databases from `--chair K:S`)
//! and `sim` (which renders and simulates the same chairs) share one definition
//! without a dependency cycle.

pub mod cloud;
pub mod mesh;

pub use cloud::PointCloud;
pub use mesh::TriMesh;
