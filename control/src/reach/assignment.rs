//! Each grasp to the nearest arm, one grasp per arm.
//!
//! Decision: the assignment minimising the summed base-to-TCP distance. When the
//! two grasps have different nearest arms this *is* "each to its nearest arm"; when
//! both are nearest to the same arm it is the fair tie-break. Arms named in the
//! grasp JSON are honoured.

use crate::cell::{p_WB, ArmId};
use nalgebra::Point3;

/// The arm for grasp 0 and grasp 1.
pub fn assign_arms(p: [Point3<f64>; 2], named: [Option<ArmId>; 2]) -> [ArmId; 2] {
    match named {
        [Some(a), _] => return [a, a.other()],
        [None, Some(b)] => return [b.other(), b],
        _ => {}
    }
    let d = |i: usize, arm: ArmId| (p[i] - p_WB(arm)).norm();
    if d(0, ArmId::A) + d(1, ArmId::B) <= d(0, ArmId::B) + d(1, ArmId::A) {
        [ArmId::A, ArmId::B]
    } else {
        [ArmId::B, ArmId::A]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_arm_and_tie_break() {
        let near_a = Point3::new(0.3, 0.3, 0.5);
        let near_b = Point3::new(-0.3, -0.3, 0.5);
        assert_eq!(assign_arms([near_a, near_b], [None, None]), [ArmId::A, ArmId::B]);
        assert_eq!(assign_arms([near_b, near_a], [None, None]), [ArmId::B, ArmId::A]);
        // Both nearer to a: the one much nearer goes to a.
        let slightly = Point3::new(0.05, 0.05, 0.5);
        assert_eq!(assign_arms([slightly, near_a], [None, None]), [ArmId::B, ArmId::A]);
        assert_eq!(assign_arms([near_a, near_b], [Some(ArmId::B), None]), [ArmId::B, ArmId::A]);
    }
}
