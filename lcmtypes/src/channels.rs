//! Channel names of chairlift (the table is in `lcmtypes/README.md`).
//!
//! Every process puts one prefix in front of every channel it publishes or
//! subscribes, so two chairlift instances can share a bus: `--channel-prefix P`
//! on the command line wins over the environment variable
//! `CHAIRLIFT_CHANNEL_PREFIX`; without either the prefix is empty.

/// Environment variable holding the channel prefix.
pub const PREFIX_ENV: &str = "CHAIRLIFT_CHANNEL_PREFIX";

/// `depth_frame_t` of camera 0 / camera 1 (simulator or camera driver → perception).
pub const DEPTH_CAM0: &str = "CHAIRLIFT_DEPTH_CAM0";
pub const DEPTH_CAM1: &str = "CHAIRLIFT_DEPTH_CAM1";
/// `point_cloud_t`: both cameras merged in W (perception, for viewers).
pub const CLOUD_MERGED: &str = "CHAIRLIFT_CLOUD_MERGED";
/// `point_cloud_t`: the segmented chair cluster in W (perception → grasping).
pub const CLOUD_CHAIR: &str = "CHAIRLIFT_CLOUD_CHAIR";
/// `dual_grasp_set_t`: ranked dual-arm grasps (grasping → control).
pub const GRASPS: &str = "CHAIRLIFT_GRASPS";
/// `dual_grasp_t`: the grasp control executes (control → monitors).
pub const GRASP_SELECTED: &str = "CHAIRLIFT_GRASP_SELECTED";
/// `joint_state_t` of arm a / b (robot or simulator → control).
pub const JOINT_STATE_A: &str = "CHAIRLIFT_JOINT_STATE_A";
pub const JOINT_STATE_B: &str = "CHAIRLIFT_JOINT_STATE_B";
/// `joint_setpoint_t` of arm a / b, fixed rate (control → robot or simulator).
pub const JOINT_SETPOINT_A: &str = "CHAIRLIFT_JOINT_SETPOINT_A";
pub const JOINT_SETPOINT_B: &str = "CHAIRLIFT_JOINT_SETPOINT_B";
/// `gripper_command_t` of arm a / b (control → gripper or simulator).
pub const GRIPPER_COMMAND_A: &str = "CHAIRLIFT_GRIPPER_COMMAND_A";
pub const GRIPPER_COMMAND_B: &str = "CHAIRLIFT_GRIPPER_COMMAND_B";
/// `gripper_state_t` of arm a / b (gripper or simulator → control).
pub const GRIPPER_STATE_A: &str = "CHAIRLIFT_GRIPPER_STATE_A";
pub const GRIPPER_STATE_B: &str = "CHAIRLIFT_GRIPPER_STATE_B";
/// `episode_status_t` (simulator / episode runner → everyone).
pub const EPISODE_STATUS: &str = "CHAIRLIFT_EPISODE_STATUS";
/// `heartbeat_t` of every process, about 1 Hz.
pub const HEARTBEAT: &str = "CHAIRLIFT_HEARTBEAT";

/// Every channel name with its message type, as in the README table.
pub const ALL: &[(&str, &str)] = &[
    (DEPTH_CAM0, "chairlift.depth_frame_t"),
    (DEPTH_CAM1, "chairlift.depth_frame_t"),
    (CLOUD_MERGED, "chairlift.point_cloud_t"),
    (CLOUD_CHAIR, "chairlift.point_cloud_t"),
    (GRASPS, "chairlift.dual_grasp_set_t"),
    (GRASP_SELECTED, "chairlift.dual_grasp_t"),
    (JOINT_STATE_A, "chairlift.joint_state_t"),
    (JOINT_STATE_B, "chairlift.joint_state_t"),
    (JOINT_SETPOINT_A, "chairlift.joint_setpoint_t"),
    (JOINT_SETPOINT_B, "chairlift.joint_setpoint_t"),
    (GRIPPER_COMMAND_A, "chairlift.gripper_command_t"),
    (GRIPPER_COMMAND_B, "chairlift.gripper_command_t"),
    (GRIPPER_STATE_A, "chairlift.gripper_state_t"),
    (GRIPPER_STATE_B, "chairlift.gripper_state_t"),
    (EPISODE_STATUS, "chairlift.episode_status_t"),
    (HEARTBEAT, "chairlift.heartbeat_t"),
];

/// The channel `name` as seen on the bus with `prefix` (`prefix + name`).
pub fn channel(prefix: &str, name: &str) -> String {
    let mut s = String::with_capacity(prefix.len() + name.len());
    s.push_str(prefix);
    s.push_str(name);
    s
}

/// Per-arm channel: `arm_channel(JOINT_STATE_A, "b")` is `JOINT_STATE_B`'s name.
/// `base` must be one of the `_A` names; returns `None` for another arm or name.
pub fn arm_channel(base: &str, arm: &str) -> Option<String> {
    let stem = base.strip_suffix("_A")?;
    match arm {
        "a" => Some(format!("{stem}_A")),
        "b" => Some(format!("{stem}_B")),
        _ => None,
    }
}

/// A prefix that cannot be used.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("channel prefix {prefix:?} (from {source_name}) is not usable: {problem}")]
pub struct PrefixError {
    pub prefix: String,
    pub source_name: &'static str,
    pub problem: &'static str,
}

/// Check a prefix: printable ASCII without whitespace, at most 64 bytes (LCM
/// channel names are at most 63 characters in lcm-logger files' practice, and
/// lcm-spy shows them as one word).
pub fn validate_prefix(prefix: &str, source_name: &'static str) -> Result<(), PrefixError> {
    let err = |problem| Err(PrefixError { prefix: prefix.to_string(), source_name, problem });
    if prefix.len() > 64 {
        return err("longer than 64 bytes");
    }
    if !prefix.bytes().all(|b| b.is_ascii_graphic()) {
        return err("only printable ASCII without spaces is allowed");
    }
    Ok(())
}

/// The prefix to use: `cli` (from `--channel-prefix`) if given, else the
/// environment variable `CHAIRLIFT_CHANNEL_PREFIX`, else empty.
pub fn resolve_prefix(cli: Option<&str>) -> Result<String, PrefixError> {
    if let Some(p) = cli {
        validate_prefix(p, "--channel-prefix")?;
        return Ok(p.to_string());
    }
    match std::env::var(PREFIX_ENV) {
        Ok(p) => {
            validate_prefix(&p, PREFIX_ENV)?;
            Ok(p)
        }
        Err(std::env::VarError::NotPresent) => Ok(String::new()),
        Err(std::env::VarError::NotUnicode(_)) => Err(PrefixError {
            prefix: String::new(),
            source_name: PREFIX_ENV,
            problem: "not valid Unicode",
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prefix_is_prepended() {
        assert_eq!(channel("lab2/", HEARTBEAT), "lab2/CHAIRLIFT_HEARTBEAT");
        assert_eq!(channel("", GRASPS), GRASPS);
    }

    #[test]
    fn arm_channels_pair_up() {
        assert_eq!(arm_channel(JOINT_STATE_A, "b").as_deref(), Some(JOINT_STATE_B));
        assert_eq!(arm_channel(GRIPPER_COMMAND_A, "a").as_deref(), Some(GRIPPER_COMMAND_A));
        assert_eq!(arm_channel(GRIPPER_COMMAND_A, "c"), None);
        assert_eq!(arm_channel(HEARTBEAT, "a"), None);
    }

    #[test]
    fn cli_prefix_wins_and_bad_prefix_is_refused() {
        assert_eq!(resolve_prefix(Some("X_")).unwrap(), "X_");
        let e = resolve_prefix(Some("has space")).unwrap_err();
        assert!(e.to_string().contains("--channel-prefix"), "{e}");
    }

    #[test]
    fn channel_names_are_unique() {
        for (i, (a, _)) in ALL.iter().enumerate() {
            assert!(ALL[i + 1..].iter().all(|(b, _)| a != b), "{a} twice");
        }
    }
}
