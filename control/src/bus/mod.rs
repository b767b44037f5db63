//! The LCM side of `chairlift-control run`: a thin layer that decodes messages,
//! calls the pure planner and the stream core, and encodes messages.
//!
//! * [`translate`]: pure message ↔ library conversions (tested without a bus).
//! * [`process`]: the fixed-rate loop on an `lcmtypes::Lcm` instance.
//!
//! Channels (lcmtypes::channels, with the channel prefix): in `GRASPS`
//! (dual_grasp_set_t, ranked), `JOINT_STATE_A/B` (watchdog feed and plan start),
//! `EPISODE_STATUS` (outcome ABORTED = abort); out `GRASP_SELECTED`,
//! `JOINT_SETPOINT_A/B` (fixed rate), `GRIPPER_COMMAND_A/B` (on events).

pub mod process;
pub mod translate;
