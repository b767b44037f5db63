//! Fixtures shared by the control integration tests: a box chair and side grasps.
#![allow(dead_code)]

use geometry::TriMesh;
use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// Closed box surface (12 triangles) centred at c.
pub fn push_box(m: &mut TriMesh, c: Point3<f64>, h: Vector3<f64>) {
    let base = m.vertices.len() as u32;
    for i in 0..8 {
        let s = |b: usize| if i & b != 0 { 1.0 } else { -1.0 };
        m.vertices.push(Point3::new(c.x + s(1) * h.x, c.y + s(2) * h.y, c.z + s(4) * h.z));
    }
    let f = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
    for q in f {
        m.triangles.push([base + q[0], base + q[1], base + q[2]]);
        m.triangles.push([base + q[0], base + q[2], base + q[3]]);
    }
}

/// Box chair: 0.44 m square seat plate 0.03 thick at 0.45 m, four 0.04 m legs 5 cm in from
/// the corners, backrest plate at -x up to 0.9 m.
pub fn box_chair() -> TriMesh {
    let mut m = TriMesh::default();
    push_box(&mut m, Point3::new(0.0, 0.0, 0.435), Vector3::new(0.22, 0.22, 0.015));
    for (x, y) in [(0.15, 0.15), (0.15, -0.15), (-0.15, 0.15), (-0.15, -0.15)] {
        push_box(&mut m, Point3::new(x, y, 0.21), Vector3::new(0.02, 0.02, 0.21));
    }
    push_box(&mut m, Point3::new(-0.2, 0.0, 0.675), Vector3::new(0.015, 0.2, 0.225));
    m
}

/// TCP at `p`, approaching along `approach` (horizontal), closing vertically.
pub fn side_grasp(p: Point3<f64>, approach: Vector3<f64>) -> Isometry3<f64> {
    let z = approach.normalize();
    let y = Vector3::z();
    let x = y.cross(&z);
    let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    Isometry3::from_parts(Translation3::from(p.coords), UnitQuaternion::from_rotation_matrix(&r))
}

