//! Robustness of a transferred grasp to the registration's error.
//!
//! Measured on the first benchmark runs: a transferred grasp whose contacts sit
//! at a pad's edge closes on the reconstruction but misses the true chair by a
//! few millimetres (the pads close on air; the paper's "CPD cannot follow fine
//! local shape"). So before planning, each gripper of a dual grasp is closed
//! again on the reconstruction with its TCP shifted by ±`shift` along the pad's
//! two in-plane axes (TCP x and z): a grasp that still closes with both pads in
//! all four shifted poses tolerates a registration error of that size. The
//! detection ranks robust grasps before the others (after reachability), so the
//! planner — in the episode runner and in the controller process alike — tries
//! them first.
#![allow(non_snake_case)]

use crate::gripper::GripperParams;
use crate::hypothesis::{close_fingers, ChairCollider};
use crate::synthesis::DualGrasp;
use nalgebra::{Isometry3, Translation3, Vector3};

/// Whether both grippers of `g` still close on `collider` with their TCPs shifted by
/// ±`shift` (m) along TCP x and along TCP z.
pub fn tolerates_shift(collider: &ChairCollider, gripper: &GripperParams, g: &DualGrasp, shift: f64) -> bool {
    g.arms.iter().all(|a| {
        [Vector3::x(), -Vector3::x(), Vector3::z(), -Vector3::z()].iter().all(|d| {
            let X_WG = a.X_WG * Isometry3::from_parts(Translation3::from(d * shift), nalgebra::UnitQuaternion::identity());
            close_fingers(collider, gripper, &X_WG).is_ok()
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::Contact;
    use crate::synthesis::ArmGrasp;
    use geometry::TriMesh;
    use nalgebra::Point3;

    fn box_mesh(lo: Point3<f64>, hi: Point3<f64>) -> TriMesh {
        let v: Vec<Point3<f64>> = (0..8)
            .map(|i| Point3::new(if i & 1 == 0 { lo.x } else { hi.x }, if i & 2 == 0 { lo.y } else { hi.y }, if i & 4 == 0 { lo.z } else { hi.z }))
            .collect();
        let t = vec![[0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6], [0, 1, 4], [1, 5, 4], [2, 6, 3], [3, 6, 7], [0, 4, 2], [2, 4, 6], [1, 3, 5], [3, 7, 5]];
        TriMesh { vertices: v, triangles: t }
    }

    fn grasp_at(X_WG: Isometry3<f64>) -> DualGrasp {
        let c = Contact { p: Point3::origin(), n: Vector3::z() };
        let arm = ArmGrasp { X_WG, contacts: [c, c], closed_y: [0.0, 0.0] };
        DualGrasp { q: 1.0, v1: 0.0, epsilon: 0.0, arms: [arm.clone(), arm] }
    }

    /// A 4 cm bar along x, 4 cm thick in y, long in z: a gripper closing along y
    /// around its middle tolerates a 1 cm shift; one whose pads just catch the
    /// bar's end (pads overlap it by 3 mm) does not.
    #[test]
    fn a_grasp_at_a_parts_end_is_not_robust_and_one_in_the_middle_is() {
        let bar = box_mesh(Point3::new(-0.02, -0.02, -0.3), Point3::new(0.02, 0.02, 0.3));
        let gripper = GripperParams::robotiq_2f140();
        // TCP z (approach) along world +x, closing along world y, TCP x = y × z = world -z
        let R = nalgebra::UnitQuaternion::from_basis_unchecked(&[-Vector3::z(), Vector3::y(), Vector3::x()]);
        let middle = grasp_at(Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.0), R));
        let end = grasp_at(Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.3 + 0.012), R));
        let collider = ChairCollider::new(&bar).unwrap();
        assert!(tolerates_shift(&collider, &gripper, &middle, 0.01));
        assert!(!tolerates_shift(&collider, &gripper, &end, 0.01));
        assert!(tolerates_shift(&collider, &gripper, &end, 0.0), "unshifted, the pads still catch the end");
    }
}
