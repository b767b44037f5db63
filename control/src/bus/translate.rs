//! Message ↔ library conversions (pure).

use crate::cell::ArmId;
use crate::kinematics::Joints;
use crate::reach::grasp_json::ArmGrasp;
use lcmtypes::{GripperCommand, JointSetpoint, JointState};
use nalgebra::Isometry3;
use stream_core::{Event, Setpoint, StreamState};

/// Pad closing speed (m/s) and force (N) of the close command: mid-range of the
/// 2F-140 (DESIGN.md §2).
pub const CLOSE_SPEED: f64 = 0.1;
pub const CLOSE_FORCE: f64 = 100.0;

/// `grasp_t` → TCP pose and named arm, validated like the JSON form.
pub fn grasp_pose(g: &lcmtypes::Grasp) -> Result<(Isometry3<f64>, Option<ArmId>), String> {
    let arm = match g.arm.as_str() {
        "" => None,
        s => Some(s.parse::<ArmId>()?),
    };
    let a = ArmGrasp { arm, position: g.position, rotation: g.rotation, contacts: vec![] };
    Ok((a.pose()?, arm))
}

/// TCP poses of both grasps and the arms they name.
pub type DualPoses = ([Isometry3<f64>; 2], [Option<ArmId>; 2]);

/// Both grasps of a `dual_grasp_t`.
pub fn dual_grasp_poses(d: &lcmtypes::DualGrasp) -> Result<DualPoses, String> {
    let (x0, a0) = grasp_pose(&d.arms[0]).map_err(|e| format!("grasp 0: {e}"))?;
    let (x1, a1) = grasp_pose(&d.arms[1]).map_err(|e| format!("grasp 1: {e}"))?;
    Ok(([x0, x1], [a0, a1]))
}

/// The expected openings of a `dual_grasp_t`'s two grasps (its order): the
/// distance of each grasp's two contacts along its closing axis
/// ([`crate::attempt::expected_width`]); NaN for a grasp without two contacts
/// or with a bad pose (the width check is then skipped).
pub fn expected_widths(d: &lcmtypes::DualGrasp) -> [f64; 2] {
    [0, 1].map(|i| {
        let g = &d.arms[i];
        match (grasp_pose(g), g.contacts.get(..2)) {
            (Ok((x, _)), Some([a, b])) => crate::attempt::expected_width(&x, &[a.position.into(), b.position.into()]),
            _ => f64::NAN,
        }
    })
}

/// Validated joint state of an arm.
pub fn joint_state(m: &JointState) -> Result<(ArmId, Joints), String> {
    let arm: ArmId = m.arm.parse()?;
    if m.position.iter().any(|v| !v.is_finite()) {
        return Err(format!("joint_state_t of arm {}: non-finite position", m.arm));
    }
    Ok((arm, m.position))
}

/// The two per-arm setpoint messages of one 12-joint setpoint. Holding after a
/// stop (watchdog, abort) is sent as MODE_HOLD, everything else as MODE_TRACK.
pub fn setpoint_messages(sp: &Setpoint<12>, utime: i64, period: f64) -> [JointSetpoint; 2] {
    let mode = match sp.state {
        StreamState::Holding(_) => JointSetpoint::MODE_HOLD,
        _ => JointSetpoint::MODE_TRACK,
    };
    let one = |arm: ArmId, o: usize| JointSetpoint {
        utime,
        arm: arm.name().to_string(),
        sequence: sp.seq as i64,
        time: sp.t,
        period,
        mode,
        position: std::array::from_fn(|i| sp.q[o + i]),
        velocity: std::array::from_fn(|i| sp.qd[o + i]),
        acceleration: std::array::from_fn(|i| sp.qdd[o + i]),
    };
    [one(ArmId::A, 0), one(ArmId::B, 6)]
}

/// Gripper commands for a stream event (bit 0 = arm a, bit 1 = arm b).
pub fn gripper_messages(ev: Event, utime: i64) -> Vec<GripperCommand> {
    let (mask, action) = match ev {
        Event::None => return vec![],
        Event::GripperClose(m) => (m, GripperCommand::ACTION_CLOSE),
        Event::GripperOpen(m) => (m, GripperCommand::ACTION_OPEN),
    };
    ArmId::BOTH
        .iter()
        .enumerate()
        .filter(|(i, _)| mask & (1 << i) != 0)
        .map(|(_, arm)| GripperCommand { utime, arm: arm.name().to_string(), action, width: 0.0, speed: CLOSE_SPEED, force: CLOSE_FORCE })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn setpoints_split_by_arm_and_mode() {
        let mut sp = Setpoint { seq: 7, t: 0.014, q: [0.0; 12], qd: [0.0; 12], qdd: [0.0; 12], segment: 1, event: Event::None, state: StreamState::Running };
        for i in 0..12 {
            sp.q[i] = i as f64;
        }
        let [a, b] = setpoint_messages(&sp, 5, 0.002);
        assert_eq!((a.arm.as_str(), b.arm.as_str()), ("a", "b"));
        assert_eq!(a.position, [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]);
        assert_eq!(b.position, [6.0, 7.0, 8.0, 9.0, 10.0, 11.0]);
        assert_eq!((a.sequence, a.mode), (7, JointSetpoint::MODE_TRACK));
        sp.state = StreamState::Holding(stream_core::StopReason::Watchdog);
        assert_eq!(setpoint_messages(&sp, 5, 0.002)[1].mode, JointSetpoint::MODE_HOLD);
        let g = gripper_messages(Event::GripperClose(0b11), 9);
        assert_eq!(g.len(), 2);
        assert!(g.iter().all(|c| c.action == GripperCommand::ACTION_CLOSE));
        assert!(gripper_messages(Event::None, 9).is_empty());
    }

    #[test]
    fn bad_messages_are_named_errors() {
        let mut js = JointState { arm: "c".into(), ..Default::default() };
        assert!(joint_state(&js).unwrap_err().contains("\"c\""));
        js.arm = "a".into();
        js.position[2] = f64::NAN;
        assert!(joint_state(&js).unwrap_err().contains("non-finite"));
        let g = lcmtypes::Grasp { arm: "".into(), rotation: [[2.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], ..Default::default() };
        assert!(grasp_pose(&g).unwrap_err().contains("not a proper rotation"));
    }
}
