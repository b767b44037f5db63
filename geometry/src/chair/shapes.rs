//! Closed, outward-wound meshes, volumes and inertias of the part shapes.

use super::{PartShape, CYLINDER_SEGMENTS};
use crate::TriMesh;
use nalgebra::{Isometry3, Matrix3, Point3, Translation3, UnitQuaternion, Vector3};
use std::f64::consts::PI;

impl PartShape {
    /// The closed surface in the part frame, triangles wound counter-clockwise seen
    /// from outside.
    pub fn local_mesh(&self) -> TriMesh {
        match *self {
            PartShape::Cuboid { half_extents: h } => cuboid_mesh(h.x, h.y, h.z),
            PartShape::Cylinder { radius, half_height } => {
                cylinder_mesh(radius, half_height, CYLINDER_SEGMENTS)
            }
        }
    }

    /// Volume of the exact solid (m³).
    pub fn volume(&self) -> f64 {
        match *self {
            PartShape::Cuboid { half_extents: h } => 8.0 * h.x * h.y * h.z,
            PartShape::Cylinder { radius, half_height } => PI * radius * radius * 2.0 * half_height,
        }
    }

    /// Inertia tensor per unit mass about the part's centre, in the part frame.
    pub fn unit_inertia(&self) -> Matrix3<f64> {
        match *self {
            PartShape::Cuboid { half_extents: h } => {
                let (a, b, c) = (2.0 * h.x, 2.0 * h.y, 2.0 * h.z);
                Matrix3::from_diagonal(&nalgebra::Vector3::new(
                    (b * b + c * c) / 12.0,
                    (a * a + c * c) / 12.0,
                    (a * a + b * b) / 12.0,
                ))
            }
            PartShape::Cylinder { radius: r, half_height } => {
                let l = 2.0 * half_height;
                let side = (3.0 * r * r + l * l) / 12.0;
                Matrix3::from_diagonal(&nalgebra::Vector3::new(side, side, r * r / 2.0))
            }
        }
    }
}

pub(crate) fn cuboid_mesh(hx: f64, hy: f64, hz: f64) -> TriMesh {
    let vertices = (0..8)
        .map(|i| {
            Point3::new(
                if i & 1 == 0 { -hx } else { hx },
                if i & 2 == 0 { -hy } else { hy },
                if i & 4 == 0 { -hz } else { hz },
            )
        })
        .collect();
    // Each face as a quad, counter-clockwise seen from outside.
    let quads: [[u32; 4]; 6] = [
        [0, 2, 3, 1], // -z
        [4, 5, 7, 6], // +z
        [0, 1, 5, 4], // -y
        [2, 6, 7, 3], // +y
        [0, 4, 6, 2], // -x
        [1, 3, 7, 5], // +x
    ];
    let triangles = quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    TriMesh { vertices, triangles }
}

/// A closed, outward-wound cylinder of `radius` with `sides` sides whose axis runs
/// from `a` to `b` (markers in pictures, e.g. a grasp's approach axis).
pub fn cylinder_between(a: Point3<f64>, b: Point3<f64>, radius: f64, sides: usize) -> TriMesh {
    let axis = b - a;
    let rotation = UnitQuaternion::rotation_between(&Vector3::z(), &axis)
        .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI));
    let X_WC = Isometry3::from_parts(Translation3::from(nalgebra::center(&a, &b).coords), rotation);
    cylinder_mesh(radius, axis.norm() / 2.0, sides).transformed(&X_WC)
}

pub(crate) fn cylinder_mesh(r: f64, hh: f64, n: usize) -> TriMesh {
    let mut vertices = Vec::with_capacity(2 * n + 2);
    for z in [-hh, hh] {
        for i in 0..n {
            let a = 2.0 * PI * i as f64 / n as f64;
            vertices.push(Point3::new(r * a.cos(), r * a.sin(), z));
        }
    }
    let bottom = (2 * n) as u32;
    let top = bottom + 1;
    vertices.push(Point3::new(0.0, 0.0, -hh));
    vertices.push(Point3::new(0.0, 0.0, hh));
    let n32 = n as u32;
    let mut triangles = Vec::with_capacity(4 * n);
    for i in 0..n32 {
        let j = (i + 1) % n32;
        triangles.push([i, j, n32 + j]);
        triangles.push([i, n32 + j, n32 + i]);
        triangles.push([bottom, j, i]);
        triangles.push([top, n32 + i, n32 + j]);
    }
    TriMesh { vertices, triangles }
}

#[cfg(test)]
mod cylinder_between_tests {
    use super::*;

    #[test]
    fn oblique_cylinder_spans_its_endpoints_with_the_prism_volume() {
        let (a, b) = (Point3::new(0.1, -0.2, 0.3), Point3::new(-0.5, 0.4, 1.0));
        let m = cylinder_between(a, b, 0.05, 16);
        let axis = (b - a).normalize();
        let len = (b - a).norm();
        for p in &m.vertices {
            let t = (p - a).dot(&axis);
            let radial = ((p - a) - axis * t).norm();
            assert!(t.abs() < 1e-12 || (t - len).abs() < 1e-12, "vertex off the end caps: t = {t}");
            assert!(radial < 1e-12 || (radial - 0.05).abs() < 1e-12, "vertex off the rim: {radial}");
        }
        // 16-gon prism, outward wound: positive signed volume n/2 r² sin(2π/n) · len.
        let expected = 8.0 * 0.05f64.powi(2) * (2.0 * PI / 16.0).sin() * len;
        assert!((m.signed_volume() - expected).abs() < 1e-12, "{} vs {expected}", m.signed_volume());
    }
}
