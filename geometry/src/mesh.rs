//! Triangle meshes.

use nalgebra::Point3;

/// An indexed triangle mesh in metres, world frame unless said otherwise.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TriMesh {
    pub vertices: Vec<Point3<f64>>,
    pub triangles: Vec<[u32; 3]>,
}
