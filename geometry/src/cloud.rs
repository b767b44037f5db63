//! Point clouds, with optional per-point normals.

use nalgebra::{Point3, Vector3};

/// A point cloud; `normals`, when present, has one unit vector per point.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PointCloud {
    pub points: Vec<Point3<f64>>,
    pub normals: Option<Vec<Vector3<f64>>>,
}
