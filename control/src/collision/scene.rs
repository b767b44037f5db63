//! Obstacles of the cell and the collision check of arm configurations.

use super::arm_model::ArmModel;
use crate::kinematics::Joints;
use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::query;
use parry3d_f64::shape::{HalfSpace, TriMesh as ParryTriMesh};

/// What an arm hit.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Obstacle {
    Chair,
    Floor,
    OtherArm { link: String },
}

/// A collision: which link of the arm hit what.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Collision {
    pub link: String,
    pub with: Obstacle,
}

#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("chair mesh: {0}")]
    BadMesh(String),
}

/// The chair as a parry triangle mesh (world frame).
pub struct ChairObstacle {
    pub mesh: ParryTriMesh,
}

impl ChairObstacle {
    pub fn from_mesh(m: &geometry::TriMesh) -> Result<ChairObstacle, SceneError> {
        if m.vertices.is_empty() || m.triangles.is_empty() {
            return Err(SceneError::BadMesh("empty mesh".into()));
        }
        if m.vertices.iter().any(|p| !p.coords.iter().all(|v| v.is_finite())) {
            return Err(SceneError::BadMesh("non-finite vertex".into()));
        }
        let n = m.vertices.len() as u32;
        if let Some(t) = m.triangles.iter().find(|t| t.iter().any(|i| *i >= n)) {
            return Err(SceneError::BadMesh(format!("triangle {t:?} indexes past {n} vertices")));
        }
        let mesh = ParryTriMesh::new(m.vertices.clone(), m.triangles.clone()).map_err(|e| SceneError::BadMesh(format!("{e:?}")))?;
        Ok(ChairObstacle { mesh })
    }
}

/// The cell: both arm models, the floor (z = 0) and optionally the chair.
pub struct Scene {
    pub arms: [ArmModel; 2],
    pub chair: Option<ChairObstacle>,
    floor: HalfSpace,
}

impl Scene {
    pub fn new(arms: [ArmModel; 2], chair: Option<ChairObstacle>) -> Scene {
        Scene { arms, chair, floor: HalfSpace::new(Vector3::z_axis()) }
    }

    /// The UR10 cell of DESIGN.md §1.
    pub fn ur10_cell(chair: Option<ChairObstacle>) -> Scene {
        use crate::cell::ArmId;
        let a = ArmModel::ur10(ArmId::A).expect("bundled URDF parses (tested)");
        let b = ArmModel::ur10(ArmId::B).expect("bundled URDF parses (tested)");
        Scene::new([a, b], chair)
    }

    pub fn arm(&self, i: usize) -> &ArmModel {
        &self.arms[i]
    }

    /// First collision of arm `i` at `q` with the chair or the floor.
    pub fn check_static(&self, i: usize, q: &Joints) -> Option<Collision> {
        let arm = &self.arms[i];
        let poses = arm.posed(q);
        let floor_pose = Isometry3::identity();
        for (s, x) in arm.solids.iter().zip(&poses) {
            if !s.touches_floor && query::intersection_test(&floor_pose, &self.floor, x, s.shape.as_ref()).unwrap_or(true) {
                return Some(Collision { link: s.link.clone(), with: Obstacle::Floor });
            }
        }
        if let Some(ch) = &self.chair {
            let id = Isometry3::identity();
            for (s, x) in arm.solids.iter().zip(&poses) {
                if query::intersection_test(&id, &ch.mesh, x, s.shape.as_ref()).unwrap_or(true) {
                    return Some(Collision { link: s.link.clone(), with: Obstacle::Chair });
                }
            }
        }
        None
    }

    /// First collision between arm 0 at `q0` and arm 1 at `q1` (reported from arm 0's side).
    pub fn check_arms(&self, q0: &Joints, q1: &Joints) -> Option<Collision> {
        let (a, b) = (&self.arms[0], &self.arms[1]);
        let (pa, pb) = (a.posed(q0), b.posed(q1));
        // Cheap reject: bounding spheres of solids.
        for (sa, xa) in a.solids.iter().zip(&pa) {
            let ra = sa.shape.compute_local_bounding_sphere().radius;
            let ca: Point3<f64> = xa * sa.shape.compute_local_bounding_sphere().center;
            for (sb, xb) in b.solids.iter().zip(&pb) {
                let bs = sb.shape.compute_local_bounding_sphere();
                let cb: Point3<f64> = xb * bs.center;
                if (ca - cb).norm() > ra + bs.radius {
                    continue;
                }
                if query::intersection_test(xa, sa.shape.as_ref(), xb, sb.shape.as_ref()).unwrap_or(true) {
                    return Some(Collision { link: sa.link.clone(), with: Obstacle::OtherArm { link: sb.link.clone() } });
                }
            }
        }
        None
    }
}
