//! Collision checks with parry: the gripper's boxes against the chair mesh
//! (BVH-accelerated triangle mesh) and two grippers against each other.
//!
//! The mesh is treated as a surface: a box that intersects no triangle counts
//! as free, even if it were wholly inside a closed part. Algorithm 1 places the
//! pads outside the surface and the palm and fingers are larger than the chair
//! parts' thickness, so such a box would also cut the surface elsewhere.

use nalgebra::Isometry3;
use parry3d_f64::math::Point;
use parry3d_f64::query;
use parry3d_f64::shape::TriMesh as ParryMesh;

use crate::gripper::{GripperParams, GripperPart};

/// The chair mesh could not be turned into a collision mesh.
#[derive(Debug, thiserror::Error)]
pub enum CollisionError {
    #[error("mesh has no triangles")]
    Empty,
    #[error("mesh triangle {0} refers to a missing vertex")]
    BadIndex(usize),
    #[error("collision mesh: {0}")]
    Parry(String),
}

/// The template chair as a collision object (world frame).
pub struct ChairCollider {
    pub mesh: ParryMesh,
}

impl ChairCollider {
    pub fn new(mesh: &geometry::TriMesh) -> Result<Self, CollisionError> {
        if mesh.triangles.is_empty() {
            return Err(CollisionError::Empty);
        }
        let nv = mesh.vertices.len() as u32;
        if let Some(i) = mesh.triangles.iter().position(|t| t.iter().any(|&v| v >= nv)) {
            return Err(CollisionError::BadIndex(i));
        }
        let vertices: Vec<Point<f64>> = mesh.vertices.iter().map(|p| Point::new(p.x, p.y, p.z)).collect();
        let mesh = ParryMesh::new(vertices, mesh.triangles.clone()).map_err(|e| CollisionError::Parry(format!("{e:?}")))?;
        Ok(ChairCollider { mesh })
    }

    /// Does the gripper at `X_WG`, pads' inner faces at +`y_pos` / -`y_neg`, touch the mesh?
    pub fn gripper_collides(&self, X_WG: &Isometry3<f64>, gripper: &GripperParams, y_pos: f64, y_neg: f64) -> bool {
        let id = Isometry3::identity();
        gripper.boxes(y_pos, y_neg).iter().any(|(_, X_GB, cuboid)| {
            // Unsupported cannot happen for cuboid vs trimesh; count it as a collision to be safe.
            query::intersection_test(&(X_WG * X_GB), cuboid, &id, &self.mesh).unwrap_or(true)
        })
    }
}

/// Do two grippers (each closed on its contacts) intersect each other?
pub fn grippers_collide(
    gripper: &GripperParams,
    X_WA: &Isometry3<f64>,
    closed_a: [f64; 2],
    X_WB: &Isometry3<f64>,
    closed_b: [f64; 2],
) -> bool {
    // bounding-sphere rejection first: the gripper fits in a sphere of this radius around its TCP
    let reach = (gripper.tcp_offset.powi(2) + gripper.palm_half_y.max(gripper.max_opening / 2.0 + gripper.pad_thickness + gripper.finger_thickness).powi(2) + gripper.palm_half_x.powi(2)).sqrt();
    if (X_WA.translation.vector - X_WB.translation.vector).norm() > 2.0 * reach {
        return false;
    }
    let a = gripper.boxes(closed_a[0], closed_a[1]);
    let b = gripper.boxes(closed_b[0], closed_b[1]);
    a.iter().any(|(_, X_GA, ca)| {
        b.iter().any(|(_, X_GB, cb)| query::intersection_test(&(X_WA * X_GA), ca, &(X_WB * X_GB), cb).unwrap_or(true))
    })
}

/// True for the parts that are allowed to touch the object.
pub fn is_pad(part: GripperPart) -> bool {
    matches!(part, GripperPart::Pad(_))
}
