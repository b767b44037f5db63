//! Point clouds, with optional per-point normals.

use nalgebra::{Point3, Vector3};

/// A point cloud; `normals`, when present, has one unit vector per point.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PointCloud {
    pub points: Vec<Point3<f64>>,
    pub normals: Option<Vec<Vector3<f64>>>,
}

impl PointCloud {
    pub fn new(points: Vec<Point3<f64>>) -> PointCloud {
        PointCloud { points, normals: None }
    }

    pub fn len(&self) -> usize {
        self.points.len()
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Axis-aligned bounding box (min, max); the origin twice when empty.
    pub fn aabb(&self) -> (Point3<f64>, Point3<f64>) {
        crate::mesh::aabb_of(&self.points)
    }
}
