//! The work cell of DESIGN.md §1: two UR10 arms on the floor diagonal, each base's
//! x axis pointing at the world origin, TCP 0.20 m out along the flange z with the
//! flange's orientation (TCP z = flange z = approach, TCP y = flange y = closing).

use crate::kinematics::{ik_analytic::solve_ik, IkResult, Joints, UR10, UR10_LIMITS};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

/// Offset of the TCP along the flange z (m).
pub const TCP_OFFSET: f64 = 0.20;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ArmId {
    A,
    B,
}

impl ArmId {
    pub const BOTH: [ArmId; 2] = [ArmId::A, ArmId::B];
    pub fn other(self) -> ArmId {
        match self {
            ArmId::A => ArmId::B,
            ArmId::B => ArmId::A,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            ArmId::A => "a",
            ArmId::B => "b",
        }
    }
}

impl std::str::FromStr for ArmId {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "a" | "A" => Ok(ArmId::A),
            "b" | "B" => Ok(ArmId::B),
            _ => Err(format!("arm must be \"a\" or \"b\", got {s:?}")),
        }
    }
}

/// `X_WB`: the arm's base (DH frame 0) in the world.
pub fn X_WB(arm: ArmId) -> Isometry3<f64> {
    let (p, yaw) = match arm {
        ArmId::A => (Vector3::new(1.0, 1.0, 0.0), 225f64.to_radians()),
        ArmId::B => (Vector3::new(-1.0, -1.0, 0.0), 45f64.to_radians()),
    };
    Isometry3::from_parts(Translation3::from(p), UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw))
}

/// `p_WB`: the base origin in the world.
pub fn p_WB(arm: ArmId) -> Point3<f64> {
    Point3::from(X_WB(arm).translation.vector)
}

/// `X_FT`: the TCP in the flange.
pub fn X_FT() -> Isometry3<f64> {
    Isometry3::translation(0.0, 0.0, TCP_OFFSET)
}

/// `X_WT`: the TCP in the world at joint angles `q`.
pub fn fk_tcp_world(arm: ArmId, q: &Joints) -> Isometry3<f64> {
    X_WB(arm) * UR10.fk(q) * X_FT()
}

/// Analytic IK (all solutions within the UR10 limits) for a TCP pose in the world.
pub fn ik_tcp_world(arm: ArmId, X_WT: &Isometry3<f64>) -> IkResult {
    let X_BF = X_WB(arm).inverse() * X_WT * X_FT().inverse();
    solve_ik(&UR10, &X_BF, &UR10_LIMITS)
}

/// The ready ("home") configuration every plan starts from: the TCP 0.55 m in front
/// of the base at 0.75 m height, approach axis horizontal toward the chair, closing
/// axis vertical; of the IK solutions the one with the elbow highest above the
/// floor (elbow up, the arm folded over its base, clear of the chair).
pub fn home(arm: ArmId) -> Joints {
    let r = nalgebra::Matrix3::from_columns(&[Vector3::y(), Vector3::z(), Vector3::x()]);
    let X_BT = Isometry3::from_parts(Translation3::new(0.55, 0.0, 0.75), UnitQuaternion::from_matrix(&r));
    let X_WT = X_WB(arm) * X_BT;
    let res = ik_tcp_world(arm, &X_WT);
    let elbow_z = |q: &Joints| UR10.fk_frames(q)[1][(2, 3)];
    let mut best = res.solutions[0];
    for q in &res.solutions {
        if elbow_z(q) > elbow_z(&best) + 1e-9 {
            best = *q;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::dh::pose_error;

    #[test]
    fn base_x_axes_point_at_the_origin() {
        for arm in ArmId::BOTH {
            let x = X_WB(arm);
            let to_origin = -x.translation.vector.normalize();
            assert!((x.rotation * Vector3::x() - to_origin).norm() < 1e-12);
        }
    }

    #[test]
    fn home_is_elbow_up_in_front_of_the_base() {
        for arm in ArmId::BOTH {
            let q = home(arm);
            let elbow = UR10.fk_frames(&q)[1];
            assert!(elbow[(2, 3)] > 0.6, "elbow up: {q:?}");
            let t = fk_tcp_world(arm, &q);
            // TCP toward the chair: closer to the origin than the base.
            let v = t.translation.vector;
            assert!((v.xy().norm() - (2f64.sqrt() - 0.55)).abs() < 1e-9 && (v.z - 0.75).abs() < 1e-9, "{t}");
        }
    }

    #[test]
    fn world_ik_round_trip_for_a_grasp_above_the_seat() {
        // Top-down TCP 0.7 m from the origin toward each arm at z = 0.5: z approach
        // down, y closing along world x. (The chair centre itself is 1.41 m from each
        // base, beyond a top-down reach.)
        let r = nalgebra::Matrix3::from_columns(&[Vector3::new(0.0, 1.0, 0.0), Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 0.0, -1.0)]);
        let rot = UnitQuaternion::from_matrix(&r);
        for arm in ArmId::BOTH {
            let p = p_WB(arm).coords.normalize() * 0.7;
            let x = Isometry3::from_parts(Translation3::new(p.x, p.y, 0.5), rot);
            let res = ik_tcp_world(arm, &x);
            assert!(res.status.has_solutions(), "{arm:?} {:?}", res.status);
            for q in &res.solutions {
                let (dp, da) = pose_error(&fk_tcp_world(arm, q), &x);
                assert!(dp < 1e-9 && da < 1e-9);
            }
        }
    }
}
